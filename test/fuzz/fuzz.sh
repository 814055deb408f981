#!/bin/sh
# test/fuzz/fuzz.sh [SECONDS] -- runs the libFuzzer target fuzz_scene.c
# (the scene reader and the renderer's setup, ASan + UBSan) for SECONDS
# (default 8: make test's short run, which replays the seed corpus and
# fuzzes briefly; make fuzz-long passes more).
# Run from the top directory (B = build directory, default build).
# The seeds are read, never written: test/fuzz/corpus/ (small inputs for
# the reader's corners) and, as they are, the scenes of scenes/, test/hard/
# and bench/scenes/spd/ (no copies to drift from them).  New inputs go
# to $B/fuzz/corpus (kept between runs), findings to $B/fuzz/crash-*,
# timeout-*, oom-*, leak-* (printed below).  Limits: -timeout=10 (a hang),
# -malloc_limit_mb=512 and -rss_limit_mb=2048 (unbounded allocation).
# Without a clang that links -fsanitize=fuzzer the run is skipped.
B=${B:-build}
SECS=${1:-8}
FZ=$B/fuzz/fuzz_scene
CC_FUZZ=${FUZZ_CC:-clang}
d=$(mktemp -d "${TMPDIR:-/tmp}/fzchkXXXXXX")
printf 'int LLVMFuzzerTestOneInput(const unsigned char *d, unsigned long n) { (void)d; (void)n; return 0; }\n' >"$d/t.c"
if ! $CC_FUZZ -fsanitize=fuzzer,address,undefined -o "$d/t" "$d/t.c" >/dev/null 2>&1; then
  rm -rf "$d"
  echo "fuzz: $CC_FUZZ -fsanitize=fuzzer not available (install clang and libclang-rt-dev)... skipped"
  echo "fuzz: 0 passed, 0 failed"
  exit 0
fi
rm -rf "$d"
if ! make -s --no-print-directory B="$B" "$FZ" >"$B/fuzz-build.log" 2>&1; then
  echo "fuzz: build of $FZ... FAILED: $(tail -n 3 "$B/fuzz-build.log" | tr '\n' ' ')"
  echo "fuzz: 0 passed, 1 failed"
  exit 1
fi
mkdir -p "$B/fuzz/corpus"
"$FZ" -max_total_time="$SECS" -max_len=65536 -timeout=10 -malloc_limit_mb=512 \
  -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$B/fuzz/" \
  "$B/fuzz/corpus" test/fuzz/corpus scenes test/hard bench/scenes/spd \
  >"$B/fuzz/last.log" 2>&1
rc=$?
runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$B/fuzz/last.log")
cov=$(grep -E '^#[0-9]+' "$B/fuzz/last.log" | tail -n 1 | sed -n 's/.*cov: \([0-9]*\).*/\1/p')
if [ $rc -eq 0 ]; then
  echo "fuzz: ${SECS} s, ${runs:-?} inputs, coverage ${cov:-?}: no crash, hang, leak or unbounded allocation... ok"
  echo "fuzz: 1 passed, 0 failed"
  exit 0
fi
art=$(sed -n "s/.*Test unit written to //p" "$B/fuzz/last.log" | tail -n 1)
why=$(grep -m1 -E 'runtime error|ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|fuzz_scene:' "$B/fuzz/last.log")
echo "fuzz: ${SECS} s... FAILED: ${why:-exit $rc}; input: ${art:-none} (see $B/fuzz/last.log)"
echo "fuzz: 0 passed, 1 failed"
exit 1
