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

REF_CFLAGS = $(TCFLAGS) -Itest/ref $(EXR_CFLAGS)
# libzref.a: the reference tracer (rtrace, rflux, rscene), its image files (rimg,
# hexr) and the comparison metrics (hcmp); each tool and test links it.
REF_OBJ    = $(B)/ref/rtrace.o $(B)/ref/rflux.o $(B)/ref/rscene.o $(B)/ref/rimg.o $(B)/ref/hexr.o $(B)/ref/hcmp.o
REF_LIB    = $(B)/ref/libzref.a
REF_LINK   = $(REF_LIB) $(EXR_LIBS) -lm

$(B)/ref/%.o: test/ref/%.c
	@mkdir -p $(dir $@)
	$(CC) $(REF_CFLAGS) $(DEPFLAGS) -c -o $@ $<
$(B)/ref/%.o: test/harness/%.c
	@mkdir -p $(dir $@)
	$(CC) $(REF_CFLAGS) $(DEPFLAGS) -c -o $@ $<
$(REF_LIB): $(REF_OBJ)
	rm -f $@; ar rcs $@ $^
-include $(wildcard $(B)/ref/*.d)

# the tools, and the two tests (test/tests.mk lists them)
$(B)/zref $(B)/ltrace: $(B)/%: test/ref/%.c $(REF_LIB)
	$(CC) $(REF_CFLAGS) $(DEPFLAGS) -o $@ $< $(REF_LINK)
$(B)/zbem-cmp $(B)/test_harness: $(B)/%: test/harness/%.c $(REF_LIB)
	$(CC) $(REF_CFLAGS) $(DEPFLAGS) -o $@ $< $(REF_LINK)
$(B)/test_ref: test/ref/test_ref.c $(REF_LIB)
	$(CC) $(REF_CFLAGS) $(DEPFLAGS) -o $@ $< $(REF_LINK)

.PHONY: ref accuracy
ref: $(B)/zref $(B)/ltrace $(B)/zbem-cmp

# The accuracy-time table of every scene in scenes/ (bench/results/); the
# lead's 'make bench' can depend on this.  ACC_FLAGS: e.g. -Z zbem_i386.
accuracy: zbem $(B)/zref $(B)/ltrace $(B)/zbem-cmp
	sh test/harness/accuracy.sh -B $(B) -z ./zbem $(ACC_FLAGS) scenes/*.nff
