# zbem -- Makefile.  GNU make.  See README.txt.  The targets (make help
# prints these lines):
#   make                  build ./zbem (gcc by default; CC=clang, CC=tcc work too)
#   make test             every test (the list: test/tests.mk); closes with "N passed, N failed"
#   make test-ubsan       test_fix and test_fmt under UBSan (make test runs them too)
#   make test-dos         DOSTEST.COM and ZBEM.COM in DOSBox (make test runs it when dosbox is installed)
#   make determinism      the whole determinism matrix: compilers, -O levels, -m32, s390x (minutes)
#   make fuzz-long        libFuzzer on the scene reader for FUZZ_SECONDS (default 1800) seconds
#   make gen-long         GEN_LONG (default 10^6) generated scenes under the sanitizers (two processes)
#   make asan             build/asan/zbem: zbem under ASan + UBSan
#   make run              render the default scene to paper.png
#   make golden           regenerate test/golden/ from scenes/
#   make gallery          regenerate doc/gallery/, a PNG of each scene (README's Gallery)
#   make ref              the double-precision reference zref, ltrace and zbem-cmp (test/ref.mk)
#   make accuracy         accuracy-time table of scenes/*.nff against zref (bench/results/)
#   make bench            accuracy-time table, 486DLC figures, flat mirrors, SPD scenes (bench/results/; minutes)
#   make bench-accuracy   the accuracy-time part of make bench
#   make bench-dlc        the 486DLC part of make bench (DOSBox, cycle model)
#   make bench-planar     flat mirrors exact against by their map: error, instructions, memory
#   make bench-spd        SPD scenes against issue 16's goals: peak, time, 486DLC at N = 8500
#   make build/zbem_i386  the i386 build that bench/icount.sh counts instructions of
#   make dos              ZBEM.COM for a 386/486 DOS machine (src/dos/dos.mk)
#   make dostest          build/dos/DOSTEST.COM, the DOS platform layer's self-test
#   make lib              build/libzbem.a: the engine and the hosted platform layer
#   make print-engine     list the engine's sources
#   make clean            remove build/, ./zbem, ZBEM.COM and rendered images
#   make dos-clean        remove the DOS builds only
#   make help             this list

CC      ?= cc
OPT     ?= -O2
CSTD     = -std=c89 -pedantic-errors
WARN     = -Wall -Wextra -Wshadow -Wundef -Wwrite-strings -Wmissing-prototypes \
           -Wstrict-prototypes -Wold-style-definition -Wdeclaration-after-statement
DEPFLAGS = -MMD -MP
ifeq ($(CC),tcc)
WARN     = -Wall
CSTD     =
DEPFLAGS =
endif
CFLAGS  ?=
ALL_CFLAGS = $(CSTD) $(WARN) $(OPT) -Iinclude $(CFLAGS)
B       ?= build

# The engine: every file here is C89, includes no stdio.h and uses no float.
ENGINE_SRC = src/fx.c src/vec.c src/fmt.c src/dec.c src/knob.c src/scn.c src/seg.c src/pch.c src/tess.c src/srf.c src/rast.c src/cube.c \
             src/shd.c src/zem.c src/gat.c src/rcv.c src/lp.c src/pm.c src/vis.c src/mem.c src/shade.c src/mir.c src/rnd.c src/tgt.c src/pal.c src/img.c
HOSTED_SRC = src/plat_std.c
MAIN_SRC   = src/main.c

ENGINE_OBJ = $(ENGINE_SRC:src/%.c=$(B)/%.o)
HOSTED_OBJ = $(HOSTED_SRC:src/%.c=$(B)/%.o)
MAIN_OBJ   = $(MAIN_SRC:src/%.c=$(B)/%.o)

# Flags of the test and bench tools (C99 and libm allowed).  The test
# list, TEST_PROGS and TEST_SCRIPTS, is test/tests.mk.
TCFLAGS  = -std=c99 -O2 -Wall -Wextra -Iinclude -Itest $(CFLAGS)

.PHONY: all test run golden bench clean print-engine help lib

all: zbem

zbem: $(ENGINE_OBJ) $(HOSTED_OBJ) $(MAIN_OBJ)
	$(CC) $(OPT) -o $@ $^ $(LDFLAGS)

$(B)/%.o: src/%.c
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) $(DEPFLAGS) -c -o $@ $<

# The engine library: the engine and the hosted platform layer.  Every C
# test links it (test/tests.mk).
$(B)/libzbem.a: $(ENGINE_OBJ) $(HOSTED_OBJ)
	rm -f $@; ar rcs $@ $^
lib: $(B)/libzbem.a

# Its variants, each built the same way into its own directory:
# $(call ZB_VARIANT,DIR,CC,FLAGS) compiles every source of src/ that is
# asked for into $(B)/DIR/ with CC and FLAGS, and makes $(B)/DIR/libzbem.a
# of ENGINE_SRC and HOSTED_SRC (a program links $(B)/DIR/main.o with it).
define ZB_VARIANT
$(B)/$(1)/%.o: src/%.c
	@mkdir -p $$(dir $$@)
	$(2) $(3) $(if $(filter tcc,$(2)),,-MMD -MP) -c -o $$@ $$<
$(B)/$(1)/libzbem.a: $(ENGINE_SRC:src/%.c=$(B)/$(1)/%.o) $(HOSTED_SRC:src/%.c=$(B)/$(1)/%.o)
	rm -f $$@; ar rcs $$@ $$^
-include $(wildcard $(B)/$(1)/*.d)
endef
# The sanitizers are gcc's or clang's: CC=tcc falls back to gcc for them.
SAN_CC      = $(if $(filter tcc,$(CC)),gcc,$(CC))
# portable: the C of every fx.h/vec.h hot function, no x86 path
# (ZB_USE_ASM=0); test_fix_c proves both give the same bits.
$(eval $(call ZB_VARIANT,portable,$(CC),$(ALL_CFLAGS) -DZB_USE_ASM=0))
# ubsan: C89, every undefined behaviour fatal (test-ubsan).
UBSAN_FLAGS = -O1 -g -fsanitize=undefined -fno-sanitize-recover=all -DZB_USE_ASM=0
$(eval $(call ZB_VARIANT,ubsan,$(SAN_CC),-std=c89 -pedantic-errors -Iinclude $(UBSAN_FLAGS)))
# asan: C89, ASan + UBSan, every report fatal, the portable core so that
# UBSan sees its C, the ZB_CHECK invariants on (build/asan/zbem and
# build/fuzz/gen_scene, test/hard.mk).
HARD_SAN    = -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
ASAN_FLAGS  = -O1 -g $(HARD_SAN) -DZB_USE_ASM=0 -DZB_CHECKS=1
$(eval $(call ZB_VARIANT,asan,$(SAN_CC),$(CSTD) $(WARN) $(ASAN_FLAGS) -Iinclude))
# fuzz: clang's libFuzzer instrumentation, ASan + UBSan (test/hard.mk).
FUZZ_CC    ?= clang
FUZZ_FLAGS  = -g -O1 -fsanitize=address,undefined -fno-sanitize-recover=all -DZB_USE_ASM=0 -DZB_CHECKS=1
$(eval $(call ZB_VARIANT,fuzz,$(FUZZ_CC),-fsanitize=fuzzer-no-link $(FUZZ_FLAGS) -Iinclude))

# The engine as one translation unit: every file of ENGINE_SRC #included
# in order (SQLite's amalgamation), so the compiler inlines across
# modules.  The DOS build and its i386 stand-in (bench) compile this.
ONE_SRC = $(B)/zbem_one.c
# ... at -O3 with room to inline the hot passes' helpers into their loops
# (paper.nff: 4% fewer instructions than plain -O3, 20 KB more code).
# large-function-insns: the light pass's steps (lp.c beam_*, each called
# once) all inline into lp_span, whose growth limit gcc takes from its
# largest part (6 x beam_footprint's ~415 insns), floored at this param
# (gcc's default 2700); at 2700 the steps use it up and capmul, v3_cross
# and fx_dot3 stay calls (dish.nff +2.6% instructions, paper +1.1%).
# 6000 inlines them (what more allows changes nothing; 25 KB more code).
ONE_OPT = -O3 --param max-inline-insns-single=1000 --param inline-unit-growth=300 \
          --param large-function-growth=500 --param large-function-insns=6000
# The 486 code of both: the 386 instruction set, and gcc's k6 cost tables,
# chosen by measurement (paper.nff, the timed region): of -mtune=i486,
# i386, pentium, pentiumpro, k6, athlon, core2, intel and generic, k6 runs
# the fewest instructions (DOSBox's measure: 6.3% fewer than i486's, whose
# tables load memory operands into registers first and spell out
# multiplications by constants as LEAs and shifts) and still fewer
# modelled 486DLC clocks (2.0% fewer; bench/dlc486/model.py).
ONE_ARCH = -march=i386 -mtune=k6
$(ONE_SRC): Makefile
	@mkdir -p $(dir $@)
	@{ echo "/* generated by the Makefile: the engine as one translation unit */"; \
	   for f in $(ENGINE_SRC); do echo "#include \"$$f\""; done; } > $@

# The fragments: special builds and their targets (test/ref.mk, hard.mk,
# bench.mk; src/dos/dos.mk), then the test list, which names their programs.
include $(filter-out test/tests.mk,$(wildcard test/*.mk))
include $(wildcard src/dos/*.mk)
include test/tests.mk

help:
	@sed -n 's/^#   make/  make/p' Makefile

print-engine:
	@echo $(ENGINE_SRC)

run: zbem
	./zbem -o paper.png scenes/paper.nff

clean:
	rm -rf $(B) zbem *.png *.pcx *.bmp *.ppm *.pfm

-include $(wildcard $(B)/*.d)
