# test/hard.mk -- hard cases, sanitizers, fuzzing, nothing-lost and
# determinism tests (issue 6).  See test/hard/README.txt.
#   make test            (test/tests.mk) runs test/hard/hard.sh (hard scenes under ASan+UBSan),
#                        test/hard/lost.sh (temporary files, failed renders,
#                        every failing allocation), test/hard/det_quick.sh
#                        (gcc -O0 = -O2 = -m32, bit for bit) and
#                        test/fuzz/fuzz.sh (an 8 s libFuzzer run)
#   make determinism     the whole matrix: gcc -O0 -O2 -O3, clang, tcc,
#                        gcc -m32, s390x (big-endian, under qemu-user)
#   make fuzz-long       libFuzzer for FUZZ_SECONDS (default 1800) seconds
#   make asan            build/asan/zbem only

# The ASan + UBSan zbem: main.o and the engine library of that variant
# ($(B)/asan/libzbem.a, the Makefile: C89, every sanitizer report fatal,
# the portable fixed-point core so that UBSan sees its C; test/test_fix
# proves the asm path gives the same bits).  tcc has no sanitizers:
# CC=tcc falls back to gcc here (SAN_CC).
HARD_CC    = $(SAN_CC)
HARD_HDR   = $(wildcard include/*.h src/*.h)

$(B)/asan/zbem: $(MAIN_SRC:src/%.c=$(B)/asan/%.o) $(B)/asan/libzbem.a
	$(HARD_CC) $(ASAN_FLAGS) -o $@ $^

$(B)/pfmtool: test/hard/pfmtool.c
	@mkdir -p $(dir $@)
	$(HARD_CC) $(TCFLAGS) -o $@ test/hard/pfmtool.c -lm

.PHONY: asan determinism fuzz-long
asan: $(B)/asan/zbem

determinism:
	sh test/hard/det.sh --full

# Fuzzing: libFuzzer (clang -fsanitize=fuzzer,address,undefined).  The
# target is test/fuzz/fuzz_scene.c, linked with the fuzz variant of the
# engine library ($(B)/fuzz/libzbem.a, the Makefile: FUZZ_CC, default
# clang); its seeds test/fuzz/corpus/ and the scene directories
# (test/fuzz/fuzz.sh; new finds of fuzz-long go to $(B)/fuzz/corpus, never
# into the tree).  make test's short run builds it itself (fuzz.sh), and is
# skipped without a clang that links -fsanitize=fuzzer.
FUZZ_SECONDS ?= 1800
$(B)/fuzz/fuzz_scene: test/fuzz/fuzz_scene.c test/fuzz/render1.h $(B)/fuzz/libzbem.a $(HARD_HDR)
	@mkdir -p $(dir $@)
	$(FUZZ_CC) -fsanitize=fuzzer $(FUZZ_FLAGS) -Iinclude -o $@ test/fuzz/fuzz_scene.c $(B)/fuzz/libzbem.a

fuzz-long: $(B)/fuzz/fuzz_scene
	B=$(B) sh test/fuzz/fuzz.sh $(FUZZ_SECONDS)

# The structured scene generator (test/fuzz/gen_scene.c, issue 11): valid
# scenes from the grammar, every statement and knob, rendered in-process
# under ASan + UBSan with ZB_CHECK on: gen_scene.c linked with the asan
# variant of the engine library.  make test runs 10 s of it
# (test/fuzz/gen.sh); make gen-long runs GEN_LONG scenes on two processes.
GEN_SECONDS ?= 10
GEN_LONG    ?= 1000000
$(B)/fuzz/gen_scene: test/fuzz/gen_scene.c test/fuzz/render1.h $(B)/asan/libzbem.a $(HARD_HDR)
	@mkdir -p $(dir $@)
	$(HARD_CC) -std=c99 $(ASAN_FLAGS) -Iinclude -o $@ test/fuzz/gen_scene.c $(B)/asan/libzbem.a

.PHONY: gen-long
gen-long: $(B)/fuzz/gen_scene
	B=$(B) sh test/fuzz/gen.sh --long $(GEN_LONG)
