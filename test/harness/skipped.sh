#!/bin/sh
# test/harness/skipped.sh -- run by make test instead of the harness tests
# when OpenEXR is not installed (pkg-config --exists OpenEXR failed).
echo "harness tests SKIPPED: OpenEXR not installed (pkg-config --exists OpenEXR failed);"
echo "  install libopenexr-dev (Debian) to run test_harness and cmp.sh"
echo "0 passed, 0 failed"
