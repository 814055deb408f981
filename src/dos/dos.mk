# src/dos/dos.mk -- the DOS build (included by the top-level Makefile).
#   make dos        ZBEM.COM: the engine ($(ENGINE_SRC) $(MAIN_SRC)) with the
#                   DOS platform layer, for a 386/486 without FPU
#   make dostest    $(DOS_B)/DOSTEST.COM, the platform layer's self-test
#   make test-dos   both run headless in DOSBox; ZBEM.COM's PCX files must be
#                   bit-identical to ./zbem's (src/dos/test_dos.sh)
# Two memory models, same plat_dos.c (DOS_MODEL=...):
#   pm32 (default)  gcc -m32 code in 32-bit protected mode under a tiny DOS
#                   extender (crt0_pm.S; real mode for every DOS/BIOS/XMS
#                   call), an MZ image named .COM: the engine's code is
#                   larger than one 64 KB segment.  Image < 512 KB asserted.
#   tiny            gcc -m16 code in real (unreal) mode, one 64 KB segment
#                   (crt0.S, com.ld asserts code + data + bss + 8 KB stack
#                   fit); operand-less string instructions get addr32
#                   (addr32.sed).
# Guards (check.sh), each fails the build: any undefined symbol at all (no
# libc, no libgcc: so no float or 64-bit helper); any string instruction with
# 16-bit SI/DI addressing or any x87/MMX/SSE instruction in the disassembly
# of the final code; segment overflow (linker script ASSERTs).
# Always gcc (-m16 is a gcc feature), whatever CC is.

DOS_GCC   ?= gcc
DOS_MODEL ?= pm32
DOS_COMMON = $(ONE_ARCH) -ffreestanding -fno-pic -fno-pie \
             -fno-asynchronous-unwind-tables -fno-unwind-tables \
             -fno-stack-protector -fno-builtin -mno-sse -mno-mmx -mno-80387 \
             -mregparm=3 -mstringop-strategy=loop -fno-tree-loop-distribute-patterns
ifeq ($(DOS_MODEL),tiny)
DOS_B      = $(B)/dos16
DOS_FLAGS  = -m16 -Os $(DOS_COMMON)
DOS_FIX    = sed -f src/dos/addr32.sed
DOS_CRT    = crt0
DOS_SCRIPT = src/dos/com.ld
DOS_IMG    = objcopy -O binary -j .text -j .rodata -j .data $(1).elf $(2)
else
DOS_B      = $(B)/dos
DOS_FLAGS  = -m32 $(ONE_OPT) $(DOS_COMMON) -DZB_DOS_PM32=1
DOS_FIX    = cat
DOS_CRT    = crt0_pm
DOS_SCRIPT = src/dos/pm.ld
DOS_IMG    = objcopy -O binary -j .stub -j .text -j .rodata -j .data $(1).elf $(1).bin \
             && sh src/dos/mkmz.sh $(1).elf $(1).bin $(2)
endif
DOS_CFLAGS = $(DOS_FLAGS) -std=c89 -pedantic $(WARN) -Iinclude -DZB_DOS=1 $(DOS_EXTRA)
DOS_LDR    = ld -m elf_i386 -nostdlib -z noexecstack
DOS_LD     = $(DOS_LDR) --no-warn-rwx-segments -T $(DOS_SCRIPT)

DOS_PLAT   = $(DOS_B)/dos/$(DOS_CRT).o $(DOS_B)/dos/plat_dos.o $(DOS_B)/dos/libc.o
# tiny: file by file at -Os (size is what counts); pm32: the engine as one
# translation unit ($(ONE_SRC)) at -O3, inlined across modules (speed).
ifeq ($(DOS_MODEL),tiny)
DOS_ENGINE = $(patsubst src/%.c,$(DOS_B)/%.o,$(wildcard $(ENGINE_SRC)))
else
DOS_ENGINE = $(DOS_B)/zbem_one.o
endif
DOS_MAIN   = $(MAIN_SRC:src/%.c=$(DOS_B)/%.o)
DOS_LIB    = $(DOS_B)/libzbem_dos.a
DOS_DEPS   = $(DOS_LIB) $(DOS_SCRIPT) src/dos/check.sh src/dos/mkmz.sh

# Scenes and options of the DOSBox comparison (overridable).
# The golden scenes at the golden size (test/golden.sh): every scene, each
# a quarter of its 200x200 cost.
DOS_TEST_SCENES ?= $(wildcard scenes/*.nff)
DOS_TEST_OPTS   ?= -s 96x96
DOSBOX_CYCLES   ?= 100000
# Then two SPD scenes (issue 16: ZBEM.COM renders them with 16 MB of XMS)
# at the goal's size, under their own 8.3 names, with the XMS it finds as
# its budget; DOSBox's memsize 17 MB is 1 MB below plus 16 MB of XMS.
DOS_SPD_SCENES  ?= bench/scenes/spd/tetra_s2.nff bench/scenes/spd/jacks_s1.nff
DOS_SPD_OPTS    ?= -s 200x200
DOSBOX_MEMSIZE  ?= 17

.PHONY: dos dostest test-dos dos-clean
.PRECIOUS: $(DOS_B)/%.s $(DOS_B)/dos/%.s
dos: ZBEM.COM
dostest: $(DOS_B)/DOSTEST.COM

$(DOS_B)/%.s: src/%.c src/dos/addr32.sed
	@mkdir -p $(dir $@)
	$(DOS_GCC) $(DOS_CFLAGS) -MMD -MT $@ -MF $@.d -S -o $@.raw $<
	$(DOS_FIX) $@.raw > $@

$(DOS_B)/zbem_one.s: $(ONE_SRC) src/dos/addr32.sed
	@mkdir -p $(dir $@)
	$(DOS_GCC) $(DOS_CFLAGS) -I. -MMD -MT $@ -MF $@.d -S -o $@.raw $<
	$(DOS_FIX) $@.raw > $@

$(DOS_B)/%.o: $(DOS_B)/%.s
	as --32 -o $@ $<

$(DOS_B)/dos/%.o: src/dos/%.S
	@mkdir -p $(dir $@)
	$(DOS_GCC) -m32 -c -o $@ $<

$(DOS_LIB): $(DOS_ENGINE)
	rm -f $@; ar rcs $@ $^

# $(1): output, $(2): intermediates' base name, $(3): its objects (then the
# engine library).  The output is written only if every check passes.
define DOS_LINK
	rm -f $(1)
	$(DOS_LDR) -r -o $(2).r.o $(3) --start-group $(DOS_LIB) --end-group
	sh src/dos/check.sh undef $(2).r.o
	$(DOS_LD) -Map $(2).map -o $(2).elf $(3) $(DOS_LIB)
	sh src/dos/check.sh $(DOS_MODEL) $(2).elf
	$(call DOS_IMG,$(2),$(1))
	@echo "$(1): $$(wc -c < $(1)) bytes"
endef

ZBEM.COM: $(DOS_PLAT) $(DOS_MAIN) $(DOS_DEPS)
	$(call DOS_LINK,$@,$(DOS_B)/zbem,$(DOS_PLAT) $(DOS_MAIN))

$(DOS_B)/DOSTEST.COM: $(DOS_PLAT) $(DOS_B)/dos/dostest.o $(DOS_DEPS)
	$(call DOS_LINK,$@,$(DOS_B)/dostest,$(DOS_PLAT) $(DOS_B)/dos/dostest.o)

export DOS_TEST_SCENES DOS_TEST_OPTS DOSBOX_CYCLES DOS_B DOS_SPD_SCENES DOS_SPD_OPTS DOSBOX_MEMSIZE
test-dos: $(DOS_B)/DOSTEST.COM $(if $(wildcard $(MAIN_SRC)),ZBEM.COM zbem)
	sh src/dos/test_dos.sh

# make test runs the DOSBox test when dosbox is installed (test/tests.mk).

clean: dos-clean
dos-clean:
	rm -rf $(B)/dos $(B)/dos16 ZBEM.COM

-include $(wildcard $(DOS_B)/*.s.d $(DOS_B)/dos/*.s.d)
