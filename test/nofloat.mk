# test/nofloat.mk -- the engine holds no floating point (test/nofloat.sh).
TEST_SCRIPTS += test/nofloat.sh
