# test/rast.mk -- the rasterizer's fill-rule and depth tests.
TEST_PROGS += $(B)/test_rast
$(B)/test_rast: test/test_rast.c $(B)/fx.o $(B)/vec.o $(B)/rast.o
	$(CC) $(TCFLAGS) -o $@ $^ -lm
