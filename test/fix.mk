# test/fix.mk -- tests of the fixed-point core, vectors, formatter and the
# hosted platform layer (test_fix, test_fmt), and the same tests built with
# UBSan (make test-ubsan; run by make test through test/ubsan.sh).
# The tests link the objects they need, not libzbem.a, so they build while
# other engine modules are still in progress.

FIX_OBJ  = $(B)/fx.o $(B)/vec.o $(B)/fmt.o $(B)/plat_std.o
FIX_HDR  = test/tgroup.h include/zb_conf.h include/fx.h include/vec.h include/fmt.h include/plat.h

TEST_PROGS   += $(B)/test_fix $(B)/test_fix_c $(B)/test_fmt
TEST_SCRIPTS += test/ubsan.sh

$(B)/test_fix: test/test_fix.c $(FIX_OBJ) $(FIX_HDR)
	$(CC) $(TCFLAGS) -o $@ test/test_fix.c $(FIX_OBJ) -lm

# The same tests against the portable C core (ZB_USE_ASM=0: the C of every
# fx.h/vec.h hot function and of fx.c, no x86 path): both must give the
# same bits.
$(B)/portable/%.o: src/%.c $(FIX_HDR)
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -DZB_USE_ASM=0 -c -o $@ $<

FIX_C_OBJ = $(B)/portable/fx.o $(B)/portable/vec.o $(B)/portable/fmt.o $(B)/plat_std.o
$(B)/test_fix_c: test/test_fix.c $(FIX_C_OBJ) $(FIX_HDR)
	$(CC) $(TCFLAGS) -DZB_USE_ASM=0 -o $@ test/test_fix.c $(FIX_C_OBJ) -lm

$(B)/test_fmt: test/test_fmt.c $(FIX_OBJ) $(FIX_HDR)
	$(CC) $(TCFLAGS) -o $@ test/test_fmt.c $(FIX_OBJ) -lm

# UBSan build: engine files as C89, every undefined behaviour fatal.  tcc
# has no sanitizer, so CC=tcc falls back to gcc here.
UBSAN_CC    = $(if $(filter tcc,$(CC)),gcc,$(CC))
UBSAN_FLAGS = -O1 -g -fsanitize=undefined -fno-sanitize-recover=all -DZB_USE_ASM=0
UBSAN_SRC   = src/fx.c src/vec.c src/fmt.c src/plat_std.c
UBSAN_OBJ   = $(UBSAN_SRC:src/%.c=$(B)/ubsan/%.o)

.PHONY: test-ubsan
test-ubsan: $(B)/ubsan/test_fix $(B)/ubsan/test_fmt
	$(B)/ubsan/test_fix
	$(B)/ubsan/test_fmt

$(B)/ubsan/%.o: src/%.c $(FIX_HDR)
	@mkdir -p $(dir $@)
	$(UBSAN_CC) -std=c89 -pedantic-errors -Iinclude $(UBSAN_FLAGS) -c -o $@ $<

$(B)/ubsan/test_%: test/test_%.c $(UBSAN_OBJ)
	$(UBSAN_CC) -std=c99 -Iinclude -Itest $(UBSAN_FLAGS) -o $@ $< $(UBSAN_OBJ) -lm
