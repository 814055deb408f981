# src/dos/dos.mk -- the DOS build (included by the top-level Makefile).
#   make dos        ZBEM.COM: the engine ($(ENGINE_SRC) $(MAIN_SRC)) with the
#                   DOS platform layer, tiny model .COM for a 386/486 (no FPU)
#   make dostest    $(B)/dos/DOSTEST.COM, the platform layer's self-test
#   make test-dos   both run headless in DOSBox; ZBEM.COM's PCX files must be
#                   bit-identical to ./zbem's (src/dos/test_dos.sh)
# Steps: gcc -m16 -S -> sed addr32.sed (operand-less string instructions get
# addr32) -> as -> ld (com.ld: origin 100h, 64 KB segment asserted) ->
# check.sh (no undefined symbol at all, so no float or 64-bit helper; no
# 16-bit string instruction or x87/SSE code in the disassembly; segment use)
# -> objcopy -O binary.  Always gcc (-m16 is a gcc feature), whatever CC is.

DOS_GCC   ?= gcc
DOS_B      = $(B)/dos
DOS_FLAGS  = -m16 -march=i386 -mtune=i486 -ffreestanding -fno-pic -fno-pie -Os \
             -fno-asynchronous-unwind-tables -fno-unwind-tables \
             -fno-stack-protector -fno-builtin -mno-sse -mno-mmx -mno-80387 \
             -mregparm=3 -mstringop-strategy=loop -fno-tree-loop-distribute-patterns
DOS_CFLAGS = $(DOS_FLAGS) -std=c89 -pedantic $(WARN) -Iinclude -DZB_DOS=1 $(DOS_EXTRA)
DOS_LDR    = ld -m elf_i386 -nostdlib -z noexecstack
DOS_LD     = $(DOS_LDR) --no-warn-rwx-segments -T src/dos/com.ld

DOS_PLAT   = $(DOS_B)/dos/crt0.o $(DOS_B)/dos/plat_dos.o $(DOS_B)/dos/libc.o
DOS_ENGINE = $(patsubst src/%.c,$(DOS_B)/%.o,$(wildcard $(ENGINE_SRC)))
DOS_MAIN   = $(MAIN_SRC:src/%.c=$(DOS_B)/%.o)
DOS_LIB    = $(DOS_B)/libzbem_dos.a

# Scenes and options of the DOSBox comparison (overridable).
DOS_TEST_SCENES ?= $(wildcard test/golden/*.nff) $(wildcard scenes/*.nff)
DOS_TEST_OPTS   ?=
DOSBOX_CYCLES   ?= 100000

.PHONY: dos dostest test-dos
.PRECIOUS: $(DOS_B)/%.s $(DOS_B)/dos/%.s
dos: ZBEM.COM
dostest: $(DOS_B)/DOSTEST.COM

$(DOS_B)/%.s: src/%.c src/dos/addr32.sed
	@mkdir -p $(dir $@)
	$(DOS_GCC) $(DOS_CFLAGS) -MMD -MT $@ -MF $@.d -S -o $@.raw $<
	sed -f src/dos/addr32.sed $@.raw > $@

$(DOS_B)/%.o: $(DOS_B)/%.s
	as --32 -o $@ $<

$(DOS_B)/dos/crt0.o: src/dos/crt0.S
	@mkdir -p $(dir $@)
	$(DOS_GCC) -m32 -c -o $@ $<

$(DOS_LIB): $(DOS_ENGINE)
	rm -f $@; ar rcs $@ $^

# $(1): output .COM, $(2): intermediates' base name, $(3): its objects
# (then the engine library).  The .COM is written only if every check passes.
define DOS_LINK
	rm -f $(1)
	$(DOS_LDR) -r -o $(2).r.o $(3) --start-group $(DOS_LIB) --end-group
	sh src/dos/check.sh undef $(2).r.o
	$(DOS_LD) -Map $(2).map -o $(2).elf $(3) $(DOS_LIB)
	sh src/dos/check.sh image $(2).elf
	objcopy -O binary -j .text -j .rodata -j .data $(2).elf $(1)
endef

ZBEM.COM: $(DOS_PLAT) $(DOS_MAIN) $(DOS_LIB) src/dos/com.ld src/dos/check.sh
	$(call DOS_LINK,$@,$(DOS_B)/zbem,$(DOS_PLAT) $(DOS_MAIN))

$(DOS_B)/DOSTEST.COM: $(DOS_PLAT) $(DOS_B)/dos/dostest.o $(DOS_LIB) src/dos/com.ld src/dos/check.sh
	$(call DOS_LINK,$@,$(DOS_B)/dostest,$(DOS_PLAT) $(DOS_B)/dos/dostest.o)

export DOS_TEST_SCENES DOS_TEST_OPTS DOSBOX_CYCLES DOS_B
test-dos: $(DOS_B)/DOSTEST.COM $(if $(wildcard $(MAIN_SRC)),ZBEM.COM zbem)
	sh src/dos/test_dos.sh

# make test runs the DOSBox test when dosbox is installed.
ifneq ($(shell command -v dosbox 2>/dev/null),)
TEST_SCRIPTS += src/dos/test_dos.sh
test: $(DOS_B)/DOSTEST.COM $(if $(wildcard $(MAIN_SRC)),ZBEM.COM)
endif

clean: dos-clean
.PHONY: dos-clean
dos-clean:
	rm -rf $(DOS_B) ZBEM.COM

-include $(wildcard $(DOS_B)/*.s.d $(DOS_B)/dos/*.s.d)
