# test/scn.mk -- the tests of the scene reader and its decimal converter
# (test/test_scn.c, data in test/scn/ and test/bad/).
TEST_PROGS += $(B)/test_scn

$(B)/test_scn: test/test_scn.c $(B)/scn.o $(B)/dec.o $(B)/fx.o $(B)/vec.o $(B)/fmt.o $(B)/plat_std.o
	@mkdir -p $(dir $@)
	$(CC) $(TCFLAGS) -o $@ test/test_scn.c $(B)/scn.o $(B)/dec.o $(B)/fx.o $(B)/vec.o $(B)/fmt.o $(B)/plat_std.o -lm
