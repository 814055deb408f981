# test/img.mk -- image writers and palettes: build/test_img, and a check that
# src/pal_curve.h is what bench/gen_curve.py generates.
TEST_PROGS   += $(B)/test_img
TEST_SCRIPTS += test/tables.sh

$(B)/test_img: test/test_img.c $(B)/libzbem.a
	@mkdir -p $(dir $@)
	$(CC) $(TCFLAGS) -o $@ test/test_img.c $(B)/libzbem.a -lm
