#!/bin/sh
# test/hard/det_quick.sh -- the quick determinism check of make test:
# gcc -O0, -O2 and -m32 give bit-identical images (test/hard/det.sh).
exec sh test/hard/det.sh --quick
