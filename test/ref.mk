# test/ref.mk -- the double-precision reference (zref), the light-tracing
# baseline (ltrace) and the OpenEXR comparison harness (zbem-cmp); C99 and
# libm, test/bench only.  See test/ref/rref.h and test/harness/zbem-cmp.c.
# Without OpenEXR (pkg-config --exists OpenEXR fails) everything still
# builds (PFM only) and the harness tests report that they were skipped.

HAVE_EXR := $(shell pkg-config --exists OpenEXR 2>/dev/null && echo 1)
ifeq ($(HAVE_EXR),1)
EXR_CFLAGS := -DHAVE_EXR $(shell pkg-config --cflags OpenEXR)
EXR_LIBS   := $(shell pkg-config --libs OpenEXR)
endif

REF_CFLAGS = $(TCFLAGS) -Itest/ref
REF_CORE   = test/ref/rtrace.c test/ref/rscene.c
REF_IMG    = test/ref/rimg.c test/harness/hexr.c
REF_HDR    = test/ref/rref.h test/ref/rimg.h test/harness/hcmp.h

$(B)/zref: test/ref/zref.c $(REF_CORE) $(REF_IMG) $(REF_HDR)
	@mkdir -p $(B)
	$(CC) $(REF_CFLAGS) $(EXR_CFLAGS) -o $@ test/ref/zref.c $(REF_CORE) $(REF_IMG) $(EXR_LIBS) -lm

$(B)/ltrace: test/ref/ltrace.c $(REF_CORE) $(REF_IMG) $(REF_HDR)
	@mkdir -p $(B)
	$(CC) $(REF_CFLAGS) $(EXR_CFLAGS) -o $@ test/ref/ltrace.c $(REF_CORE) $(REF_IMG) $(EXR_LIBS) -lm

$(B)/zbem-cmp: test/harness/zbem-cmp.c test/harness/hcmp.c $(REF_IMG) $(REF_HDR)
	@mkdir -p $(B)
	$(CC) $(REF_CFLAGS) $(EXR_CFLAGS) -o $@ test/harness/zbem-cmp.c test/harness/hcmp.c $(REF_IMG) $(EXR_LIBS) -lm

$(B)/test_ref: test/ref/test_ref.c $(REF_CORE) $(REF_HDR)
	@mkdir -p $(B)
	$(CC) $(REF_CFLAGS) -o $@ test/ref/test_ref.c $(REF_CORE) -lm

$(B)/test_harness: test/harness/test_harness.c test/harness/hcmp.c $(REF_IMG) $(REF_HDR)
	@mkdir -p $(B)
	$(CC) $(REF_CFLAGS) $(EXR_CFLAGS) -o $@ test/harness/test_harness.c test/harness/hcmp.c $(REF_IMG) $(EXR_LIBS) -lm

.PHONY: ref accuracy
ref: $(B)/zref $(B)/ltrace $(B)/zbem-cmp

# The accuracy-time table of every scene in scenes/ (bench/results/); the
# lead's 'make bench' can depend on this.  ACC_FLAGS: e.g. -Z zbem_i386.
accuracy: zbem $(B)/zref $(B)/ltrace $(B)/zbem-cmp
	sh test/harness/accuracy.sh -B $(B) -z ./zbem $(ACC_FLAGS) scenes/*.nff

TEST_PROGS += $(B)/test_ref
ifeq ($(HAVE_EXR),1)
TEST_PROGS   += $(B)/test_harness
TEST_SCRIPTS += test/harness/cmp.sh
test: $(B)/zref $(B)/ltrace $(B)/zbem-cmp
else
TEST_SCRIPTS += test/harness/skipped.sh
endif
