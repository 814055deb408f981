# test/hard.mk -- hard cases, sanitizers, fuzzing, nothing-lost and
# determinism tests (issue 6).  See test/hard/README.txt.
#   make test            runs test/hard/hard.sh (hard scenes under ASan+UBSan),
#                        test/hard/lost.sh (temporary files, failed renders,
#                        every failing allocation), test/hard/det_quick.sh
#                        (gcc -O0 = -O2 = -m32, bit for bit) and
#                        test/fuzz/fuzz.sh (an 8 s libFuzzer run)
#   make determinism     the whole matrix: gcc -O0 -O2 -O3, clang, tcc,
#                        gcc -m32, s390x (big-endian, under qemu-user)
#   make fuzz-long       libFuzzer for FUZZ_SECONDS (default 1800) seconds
#   make asan            build/asan/zbem only

# The ASan + UBSan zbem: the engine as C89, every sanitizer report fatal.
# The portable fixed-point core (ZB_USE_ASM=0) so that UBSan sees its C;
# test/test_fix proves the asm path gives the same bits.  tcc has no
# sanitizers: CC=tcc falls back to gcc here.
HARD_CC    = $(if $(filter tcc,$(CC)),gcc,$(CC))
HARD_SAN   = -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
HARD_SRC   = $(ENGINE_SRC) $(HOSTED_SRC) $(MAIN_SRC)
HARD_HDR   = $(wildcard include/*.h src/*.h)

$(B)/asan/zbem: $(HARD_SRC) $(HARD_HDR)
	@mkdir -p $(dir $@)
	$(HARD_CC) $(CSTD) $(WARN) -O1 -g $(HARD_SAN) -DZB_USE_ASM=0 -DZB_CHECKS=1 -Iinclude -o $@ $(HARD_SRC)

$(B)/pfmtool: test/hard/pfmtool.c
	@mkdir -p $(dir $@)
	$(HARD_CC) $(TCFLAGS) -o $@ test/hard/pfmtool.c -lm

.PHONY: asan determinism fuzz-long
asan: $(B)/asan/zbem

TEST_SCRIPTS += test/hard/hard.sh test/hard/lost.sh test/hard/det_quick.sh test/fuzz/fuzz.sh
test: $(B)/asan/zbem $(B)/pfmtool $(B)/zref

determinism:
	sh test/hard/det.sh --full

# Fuzzing: libFuzzer (clang -fsanitize=fuzzer,address,undefined).  The
# target is test/fuzz/fuzz_scene.c; its seeds test/fuzz/corpus/ and the
# scene directories (test/fuzz/fuzz.sh; new finds of fuzz-long go to
# $(B)/fuzz/corpus, never into the tree).
FUZZ_CC      ?= clang
FUZZ_SECONDS ?= 1800
$(B)/fuzz/fuzz_scene: test/fuzz/fuzz_scene.c $(ENGINE_SRC) $(HOSTED_SRC) $(HARD_HDR)
	@mkdir -p $(dir $@)
	$(FUZZ_CC) -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
	  -DZB_USE_ASM=0 -DZB_CHECKS=1 -Iinclude -o $@ test/fuzz/fuzz_scene.c $(ENGINE_SRC) $(HOSTED_SRC)

fuzz-long: $(B)/fuzz/fuzz_scene
	B=$(B) sh test/fuzz/fuzz.sh $(FUZZ_SECONDS)

# The reproducers of issue 11 (test/repro/README.txt).
TEST_SCRIPTS += test/repro/repro.sh

# The structured scene generator (test/fuzz/gen_scene.c, issue 11): valid
# scenes from the grammar, every statement and knob, rendered in-process
# under ASan + UBSan with ZB_CHECK on.  make test runs GEN_SECONDS of it
# (test/fuzz/gen.sh); make gen-long runs GEN_LONG scenes on two processes.
GEN_SECONDS ?= 10
GEN_LONG    ?= 1000000
$(B)/fuzz/gen_scene: test/fuzz/gen_scene.c $(ENGINE_SRC) $(HOSTED_SRC) $(HARD_HDR)
	@mkdir -p $(dir $@)
	$(HARD_CC) -std=c99 -g -O1 $(HARD_SAN) -DZB_USE_ASM=0 -DZB_CHECKS=1 -Iinclude \
	  -o $@ test/fuzz/gen_scene.c $(ENGINE_SRC) $(HOSTED_SRC)

.PHONY: gen-long
TEST_SCRIPTS += test/fuzz/gen.sh
test: $(B)/fuzz/gen_scene
gen-long: $(B)/fuzz/gen_scene
	B=$(B) sh test/fuzz/gen.sh --long $(GEN_LONG)
