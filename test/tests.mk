# test/tests.mk -- the test list: every test of make test and what it needs
# built first.  Included last by the Makefile (after the fragments whose
# programs it names: ref.mk, hard.mk, bench.mk, src/dos/dos.mk).
#
# A test is a program (TEST_PROGS) or a shell script (TEST_SCRIPTS) that
# prints "N passed, N failed" last and exits non-zero on failure: the C
# tests report through test/tgroup.h, the scripts through test/tlib.sh.
# test/run.sh runs them two (TEST_JOBS) at a time, starting in the order
# below: the scripts, then the programs, each the long ones first (times
# of test/run.sh's progress lines), so that the short ones fill the other
# CPU while the long ones run.  A new test: a line here, and for a C test
# test/test_NAME.c, which the rule below builds against the engine library.

# ---- the shell tests (each needs what TEST_TOOLS builds) ----
#   test/hard/hard.sh       hard scenes under ASan + UBSan ($(B)/asan/zbem)
#   test/hard/lost.sh       nothing lost: temporary files, failed renders,
#                           every failing allocation ($(B)/asan/zbem)
#   test/hard/det_quick.sh  gcc -O0 = -O2 = -m32, bit for bit
#   test/fuzz/fuzz.sh       an 8 s libFuzzer run (builds $(B)/fuzz/fuzz_scene
#                           itself; skipped without clang's libFuzzer)
#   test/fuzz/gen.sh        10 s of generated scenes under ASan + UBSan with
#                           ZB_CHECK on, and the scenes of gen_regress.txt
#                           ($(B)/fuzz/gen_scene)
#   test/repro/repro.sh     the overflow reproducers of issue 11 under ASan +
#                           UBSan ($(B)/asan/zbem), overflow counts as ./zbem's
#   test/fs.sh              output safety, issue 11 cases A-J (G and I slow
#                           writes with strace and are skipped without it; F
#                           needs root and mount)
#   test/golden.sh          the golden images test/golden/, bit for bit
#   test/gallery.sh         doc/gallery/, a picture of each scene, is current
#                           and named in README.txt
#   test/cli.sh             what zbem says: --help, every bad option and
#                           value, warnings, the 'wrote' line, the default
#                           name, PNG = PCX (ImageMagick), progress on a
#                           terminal only (script(1))
#   test/bigpoly.sh         a 100,000-vertex polygon renders
#   test/surf.sh            a reflector is a surface (srf.c: a tessellated
#                           sphere is one reflector) and the memory budget
#                           (a tight --mem warns and renders, one nothing
#                           fits fails with exit 1); balls_s1_tess against
#                           balls_s1's zref within 1.15 times the curved's
#                           errors ($(B)/zref, $(B)/zbem-cmp)
#   test/shade.sh           the shading blocks keep thin shadow edges:
#                           shade=fast against shade=exact on
#                           test/shd/grate.nff ($(B)/pfmtool)
#   test/mem.sh             memory by need: SPD peaks at 200x200 within 8 MB
#                           (balls_s1 gears_s1 jacks_s1 tetra_s2), rings_s1
#                           planned to fit before its first attempt (no retry)
#   test/batch.sh           the maps in batches (mem.h): images bit-identical
#                           to one batch's (rings_s1, balls_s1, scenes/), the
#                           peak lower, rings_s1 within 8 MB
#   test/planar.sh          flat mirrors against zref where the map path fails
#                           (a mirror seen at grazing angles: $(B)/zref)
#   test/recv.sh            reflected light at the eye's pixels (quality
#                           recv) on the dish's disc against zref and recv=map,
#                           no gaps between the footprints' gates (dish, cap,
#                           cup, paper) ($(B)/zref, $(B)/pfmtool, $(B)/zbem-cmp)
#   test/mirgrid.sh         curved mirrors' pixels on the 4x4 grid (quality
#                           mirgrid) against each by its own map walk
#   test/mirhit.sh          what curved mirrors show has its true
#                           silhouettes: ball, cap, dish against zref's
#                           mirror mask ($(B)/zref, $(B)/zbem-cmp: OpenEXR)
#   test/mirtrace.sh        mirror pixels traced on the mesh where cheaper
#                           than the map (quality mirtrace): 96 small
#                           mirrors against zref's mirror mask and their
#                           maps', cup keeps its maps (OpenEXR as mirhit)
#   test/aa.sh              antialiasing (quality aa): aa=1 bit for bit as
#                           before, aa=2's blended edges and zref -aa 2
#                           ($(B)/zref, $(B)/pfmtool)
#   test/nofloat.sh         the engine holds no floating point
#   test/tables.sh          src/'s generated tables equal their generators'
#   test/shape.sh           function and file lengths of src/, the comment
#                           form, the build's shape (this list in one place)
#   test/docs.sh            the project documents itself: no outside paths,
#                           every scene statement in doc/SCENES.txt, the
#                           tutorial's scene renders (./zbem)
#   test/harness/cmp.sh     zbem-cmp, zref and ltrace end to end (OpenEXR;
#                           test/harness/skipped.sh says so without it)
#   test/harness/seams.sh   no dark seam pixels against zref at several
#                           sizes (issue 14 item 6; OpenEXR like cmp.sh)
#   test/harness/conv.sh    zref -conv reports its convergence honestly
#   test/preset.sh          -q preset=low|default|high|best are exactly their
#                           knobs; order; scene statement; bad names
#   src/dos/test_dos.sh     DOSTEST.COM and ZBEM.COM in DOSBox, ZBEM.COM's
#                           images bit-identical to ./zbem's (with dosbox)
HAVE_DOSBOX  := $(if $(shell command -v dosbox 2>/dev/null),1)
TEST_DOS      = $(if $(HAVE_DOSBOX),src/dos/test_dos.sh)
TEST_MIRHIT   = $(if $(filter 1,$(HAVE_EXR)),test/mirhit.sh test/mirtrace.sh)
TEST_HARNESS  = $(if $(filter 1,$(HAVE_EXR)),test/harness/cmp.sh test/harness/seams.sh test/harness/conv.sh,test/harness/skipped.sh)
TEST_SCRIPTS += test/fuzz/fuzz.sh $(TEST_DOS) test/hard/hard.sh test/fuzz/gen.sh \
                test/nofloat.sh test/hard/det_quick.sh test/repro/repro.sh \
                test/hard/lost.sh test/fs.sh test/bigpoly.sh test/planar.sh test/recv.sh test/shade.sh test/mirgrid.sh $(TEST_MIRHIT) test/aa.sh test/surf.sh test/mem.sh test/batch.sh test/preset.sh \
                $(TEST_HARNESS) test/cli.sh test/tables.sh test/golden.sh test/gallery.sh test/shape.sh \
                test/docs.sh

# ---- the C tests ----
#   test_scn        the scene reader and its decimal converter (bench/scenes/spd,
#                   test/bad/)
#   test_mirror     reflected light: flat mirror against its mirror-image
#                   light, paraboloid beam against its closed form, energy
#                   of every scene, planning counters (runs ./zbem, and
#                   $(B)/zref to prove its own checker)
#   test_img        image writers and palettes
#   test_tess       the polygon triangulation (tess_ears against quadratic
#                   ear clipping, the 100,000-vertex polygon's work), the
#                   adaptive cut, curved pp patches cut onto their sphere
#   test_lp         the light pass's steps against their closed forms (it
#                   includes src/lp.c: the steps are static)
#   test_fix        fx.c and vec.c against 64-bit references (and the x86
#                   hardware); test_fix_c the same on the portable core
#                   (ZB_USE_ASM=0): both must give the same bits
#   test_fmt        the formatter and the hosted platform layer
#   test_rast       the rasterizer's fill rule and depth
#   test_cube       the mesh's runs, and the scans that skip a run whole (no
#                   span lost, the same spans as cube_scan)
#   test_tgt        the error target's measure (tgt_diff) per region against
#                   sums in double precision
#   test_ref        the reference tracer zref against closed forms
#                   (test/ref.mk)
#   test_harness    zbem-cmp's metrics and image files (OpenEXR)
#   ubsan/test_fix, ubsan/test_fmt   test_fix and test_fmt on the ubsan
#                   variant of the engine library (every UB fatal)
TEST_PROGS += $(B)/test_mirror $(B)/ubsan/test_fix $(B)/test_fix_c $(B)/test_fix \
              $(B)/test_ref $(B)/test_tess $(B)/ubsan/test_fmt $(B)/test_fmt \
              $(B)/test_scn $(B)/test_img $(B)/test_rast $(B)/test_lp \
              $(B)/test_shd $(B)/test_cube $(B)/test_tgt
ifeq ($(HAVE_EXR),1)
TEST_PROGS += $(B)/test_harness
endif

# ---- what the tests run besides themselves ----
TEST_TOOLS = zbem $(B)/asan/zbem $(B)/fuzz/gen_scene $(B)/pfmtool $(B)/zref
ifeq ($(HAVE_EXR),1)
TEST_TOOLS += $(B)/ltrace $(B)/zbem-cmp
endif
ifeq ($(HAVE_DOSBOX),1)
TEST_TOOLS += $(DOS_B)/DOSTEST.COM $(if $(wildcard $(MAIN_SRC)),ZBEM.COM)
endif

# scripts first (the long ones start early), then the programs
test: $(TEST_TOOLS) $(TEST_PROGS)
	@sh test/run.sh $(TEST_SCRIPTS) $(TEST_PROGS)

# ---- how the C tests are built: each links one engine library ----
# test/test_NAME.c -> $(B)/test_NAME, with $(B)/libzbem.a
$(B)/test_%: test/test_%.c $(B)/libzbem.a
	@mkdir -p $(dir $@)
	$(CC) $(TCFLAGS) $(DEPFLAGS) -o $@ $< $(B)/libzbem.a -lm
# test_lp #includes src/lp.c (so libzbem.a's lp.o is never pulled in)
$(B)/test_lp: src/lp.c
# test_mirror runs ./zbem and $(B)/zref
$(B)/test_mirror: | zbem $(B)/zref

# the portable variant: test_fix.c itself built with ZB_USE_ASM=0 too
$(B)/test_fix_c: test/test_fix.c $(B)/portable/libzbem.a
	$(CC) $(TCFLAGS) $(DEPFLAGS) -DZB_USE_ASM=0 -o $@ $< $(B)/portable/libzbem.a -lm

# the ubsan variant (make test-ubsan runs just these two)
$(B)/ubsan/test_%: test/test_%.c $(B)/ubsan/libzbem.a
	$(SAN_CC) -std=c99 -Iinclude -Itest $(UBSAN_FLAGS) -MMD -MP -o $@ $< $(B)/ubsan/libzbem.a -lm

.PHONY: test-ubsan golden gallery
test-ubsan: $(B)/ubsan/test_fix $(B)/ubsan/test_fmt
	@sh test/run.sh $^

# make golden rewrites test/golden/ (test/golden.sh --update)
golden: zbem
	sh test/golden.sh --update
# make gallery rewrites doc/gallery/ (test/gallery.sh --update)
gallery: zbem
	sh test/gallery.sh --update
