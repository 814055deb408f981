# test/bench.mk -- make bench: what accuracy costs in time, and the 486DLC.
# Not part of make test (it takes minutes).  Writes bench/results/:
#   summary.txt                  bench/summary.sh: the README's figures and
#                                the accuracy goals, met or missed
#   accuracy.txt, accuracy.svg   test/harness/accuracy.sh over BENCH_SCENES:
#                                zbem's quality knobs and ltrace's photon
#                                count; median native time of BENCH_RUNS
#                                runs, i386 instructions (callgrind, when
#                                valgrind is installed), error per mask
#                                against zref, projected 486DLC-33 seconds
#   dlc486.txt                   bench/dlc486/run.sh over DLC_BENCH_SCENES
#                                (DOSBox-style, cycle model, ZBEM.COM in
#                                DOSBox, per-pass split); only a run over
#                                every scenes/*.nff at -s 200x200 writes it,
#                                a partial one $(B)/bench/dlc486-partial.txt
#   spd.txt                      bench/spd.sh over bench/scenes/spd (issue
#                                16's goals): peak memory, budget reductions,
#                                native time (noisy), i386 instructions, the
#                                486DLC-33 at N = 8500 and by the cycle model,
#                                each goal met or missed
#   make bench BENCH_SCENES=scenes/paper.nff   one scene
#   make bench-accuracy / make bench-dlc       one half
#   make bench-spd SPD_ICOUNT_MAX=0            count every SPD scene's
#                                instructions (balls_s3 too: hours under
#                                callgrind; by default scenes over 10 s
#                                native say "not measured")
#
# The i386 build: the DOS build's code generation (-march=i386, no x87, no
# SSE, loop string ops; minus -mregparm=3 and -ffreestanding, which glibc's
# ABI forbids), static, with the DOS build's own memcpy/memset
# (src/dos/libc.c: REP MOVSD/STOSD) instead of glibc's SSE ones.  Compiled
# straight from the sources into its own name: ./zbem is never touched.

# which engine was measured: the commit, and whether src/ or include/ had
# uncommitted changes
BENCH_REV ?= $(shell git rev-parse --short HEAD 2>/dev/null)$(shell git status --porcelain -- src include 2>/dev/null | grep -q . && echo ' + uncommitted changes in src/ include/')
export BENCH_REV
BENCH_SCENES     ?= $(wildcard scenes/*.nff)
DLC_BENCH_SCENES ?= $(BENCH_SCENES)
BENCH_RUNS       ?= 5
BENCH_OPTS       ?=
DLC_BENCH_OPTS   ?= -s 200x200
I386_FLAGS = -m32 $(ONE_OPT) $(ONE_ARCH) -fno-pic -fno-pie -fno-stack-protector \
             -fno-asynchronous-unwind-tables -fcf-protection=none -mno-sse -mno-mmx \
             -mno-80387 -mstringop-strategy=loop -fno-tree-loop-distribute-patterns -fno-builtin

$(B)/zbem_i386: $(ONE_SRC) $(ENGINE_SRC) $(HOSTED_SRC) $(MAIN_SRC) src/dos/libc.c $(wildcard include/*.h)
	@mkdir -p $(B)
	gcc $(I386_FLAGS) -std=c89 -Iinclude -I. -static -no-pie -o $@ \
	  $(ONE_SRC) $(HOSTED_SRC) $(MAIN_SRC) -x c -DZB_DOS_PM32=1 src/dos/libc.c

.PHONY: bench-accuracy bench-dlc bench-planar bench-spd
bench: bench-accuracy bench-dlc bench-planar bench-spd

# Issue 16's goals per SPD scene at 200x200 (bench/spd.sh says how each
# column is measured; SPD_OPTS, SPD_RUNS, SPD_ICOUNT_MAX pass through).
SPD_SCENES ?= $(sort $(wildcard bench/scenes/spd/*.nff))
bench-spd: zbem $(B)/zbem_i386
	@mkdir -p bench/results
	B=$(B) ZBEM32=$(B)/zbem_i386 sh bench/spd.sh $(SPD_SCENES) > bench/results/spd.txt.new
	mv bench/results/spd.txt.new bench/results/spd.txt
	cat bench/results/spd.txt

# Flat mirrors by both paths (issue 13): planar=exact against planar=zem,
# error per mask against zref, i386 instructions and peak memory, on the
# scenes with a flat mirror (flat.nff with every effect; the SPD gears and
# teapot without highlights, which zref does not have).
bench-planar: zbem $(B)/zref $(B)/zbem-cmp $(B)/zbem_i386
	@mkdir -p bench/results
	{ echo "engine: $(BENCH_REV)"; \
	  B=$(B) sh bench/planar.sh scenes/flat.nff; \
	  B=$(B) sh bench/planar.sh -e shadows,caustics,reflections \
	    bench/scenes/spd/gears_s1.nff bench/scenes/spd/teapot_s2.nff; } > bench/results/planar.txt.new
	mv bench/results/planar.txt.new bench/results/planar.txt
	cat bench/results/planar.txt

bench-accuracy: zbem $(B)/zref $(B)/ltrace $(B)/zbem-cmp $(B)/zbem_i386
	@mkdir -p bench/results
	sh test/harness/accuracy.sh -B $(B) -z ./zbem -Z $(B)/zbem_i386 -n $(BENCH_RUNS) \
	  $(BENCH_OPTS) $(BENCH_SCENES)
	sh bench/summary.sh bench/results

# The tracked bench/results/dlc486.txt is the table of the whole set
# (every scenes/*.nff, -s 200x200); a run over other scenes or options
# (make bench-dlc BENCH_SCENES=scenes/paper.nff) writes $(DLC_PART)
# instead and says so.
DLC_FULL = $(strip $(sort $(wildcard scenes/*.nff)) -s 200x200)
DLC_THIS = $(strip $(sort $(DLC_BENCH_SCENES)) $(DLC_BENCH_OPTS))
DLC_PART = $(B)/bench/dlc486-partial.txt
DLC_OUT  = $(if $(subst $(DLC_FULL),,$(DLC_THIS))$(subst $(DLC_THIS),,$(DLC_FULL)),$(DLC_PART),bench/results/dlc486.txt)

bench-dlc: ZBEM.COM $(B)/zbem_i386
	@mkdir -p $(dir $(DLC_OUT))
	B="$(B)" ZBEM32="$(B)/zbem_i386" ZBOPTS="$(DLC_BENCH_OPTS)" \
	  DLC_PARTIAL="$(if $(filter $(DLC_PART),$(DLC_OUT)),1)" \
	  sh bench/dlc486/run.sh $(DLC_BENCH_SCENES) > $(DLC_OUT).new
	mv $(DLC_OUT).new $(DLC_OUT)
	cat $(DLC_OUT)
	@$(if $(filter $(DLC_PART),$(DLC_OUT)),echo "bench-dlc: a partial run (not every scenes/*.nff at -s 200x200): written to $(DLC_OUT); bench/results/dlc486.txt is untouched",echo "bench-dlc: written to $(DLC_OUT)")
