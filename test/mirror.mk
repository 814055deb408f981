# test/mirror.mk -- test/test_mirror: the reflected-light checks of issue 3
# item 7 (flat mirror against the mirror-image light, paraboloid beam
# against its closed form, energy of every scene, planning counters).  It
# runs ./zbem by path (and build/zref, when built, to prove its own
# checker on the exact image), so both are built before it.
TEST_PROGS += $(B)/test_mirror

$(B)/test_mirror: test/test_mirror.c | zbem $(B)/zref
	@mkdir -p $(B)
	$(CC) $(TCFLAGS) -o $@ test/test_mirror.c -lm
