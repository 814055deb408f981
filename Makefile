# zbem -- Makefile.  GNU make.  See README.txt.
#   make            build ./zbem (gcc by default; CC=clang, CC=tcc work too)
#   make test       every test; closes with "N passed, N failed"
#   make run        render the default scene to paper.pcx
#   make golden     regenerate test/golden/ from scenes/
#   make bench      accuracy-time table (bench/results/)
#   make dos        ZBEM.COM for a 386/486 DOS machine

CC      ?= cc
OPT     ?= -O2
CSTD     = -std=c89 -pedantic-errors
WARN     = -Wall -Wextra -Wshadow -Wundef -Wwrite-strings -Wmissing-prototypes \
           -Wstrict-prototypes -Wold-style-definition -Wdeclaration-after-statement
DEPFLAGS = -MMD -MP
ifeq ($(CC),tcc)
WARN     = -Wall
CSTD     =
DEPFLAGS =
endif
CFLAGS  ?=
ALL_CFLAGS = $(CSTD) $(WARN) $(OPT) -Iinclude $(CFLAGS)
B       ?= build

# The engine: every file here is C89, includes no stdio.h and uses no float.
ENGINE_SRC = src/fx.c src/vec.c src/fmt.c src/scn.c src/tess.c src/rast.c \
             src/shd.c src/zem.c src/lp.c src/rnd.c src/pal.c src/img.c
HOSTED_SRC = src/plat_std.c
MAIN_SRC   = src/main.c

ENGINE_OBJ = $(ENGINE_SRC:src/%.c=$(B)/%.o)
HOSTED_OBJ = $(HOSTED_SRC:src/%.c=$(B)/%.o)
MAIN_OBJ   = $(MAIN_SRC:src/%.c=$(B)/%.o)

# Test programs: fragments test/*.mk append to TEST_PROGS (each prints
# "N passed, N failed" last and exits non-zero on failure) and to
# TEST_SCRIPTS (shell tests with the same contract).
TEST_PROGS   =
TEST_SCRIPTS =
TCFLAGS  = -std=c99 -O2 -Wall -Wextra -Iinclude -Itest $(CFLAGS)

.PHONY: all test run golden bench clean print-engine

all: zbem

zbem: $(ENGINE_OBJ) $(HOSTED_OBJ) $(MAIN_OBJ)
	$(CC) $(OPT) -o $@ $^ $(LDFLAGS)

$(B)/%.o: src/%.c
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) $(DEPFLAGS) -c -o $@ $<

$(B)/libzbem.a: $(ENGINE_OBJ) $(HOSTED_OBJ)
	rm -f $@; ar rcs $@ $^

include $(wildcard test/*.mk)
include $(wildcard src/dos/*.mk)

test: zbem $(TEST_PROGS)
	@sh test/run.sh $(TEST_PROGS) $(TEST_SCRIPTS)

print-engine:
	@echo $(ENGINE_SRC)

run: zbem
	./zbem -o paper.pcx scenes/paper.nff

clean:
	rm -rf $(B) zbem *.pcx *.bmp *.ppm *.pfm

-include $(wildcard $(B)/*.d)
