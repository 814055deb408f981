# test/lp.mk -- test/test_lp: the light pass's steps (incident ray,
# reflected wavefront, footprint, splat) against their closed forms.  It
# includes src/lp.c (the steps are static) and links the rest of the
# engine; it reads scenes/flat.nff and test/mirror/wall.nff.
TEST_PROGS += $(B)/test_lp
LP_TEST_OBJ = $(filter-out $(B)/lp.o,$(ENGINE_OBJ)) $(B)/plat_std.o

$(B)/test_lp: test/test_lp.c src/lp.c test/tgroup.h $(LP_TEST_OBJ) $(wildcard include/*.h)
	@mkdir -p $(B)
	$(CC) $(TCFLAGS) -o $@ test/test_lp.c $(LP_TEST_OBJ) -lm
