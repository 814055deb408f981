# test/tess.mk -- the polygon triangulation's tests (test/test_tess.c:
# tess_ears against the quadratic ear clipping, the 100,000-vertex
# polygon's work) and test/bigpoly.sh (that polygon rendered by ./zbem).
TEST_PROGS   += $(B)/test_tess
TEST_SCRIPTS += test/bigpoly.sh

$(B)/test_tess: test/test_tess.c $(B)/tess.o $(B)/scn.o $(B)/dec.o $(B)/fx.o $(B)/vec.o $(B)/fmt.o $(B)/plat_std.o
	@mkdir -p $(dir $@)
	$(CC) $(TCFLAGS) -o $@ $^ -lm
