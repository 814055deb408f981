/*
** dostest.c -- self-test of the DOS platform layer, built as DOSTEST.COM
** with the same tool chain as ZBEM.COM and run in DOSBox by test-dos.
** Checks: command-line words, file write / read back / rename / remove,
** output files (plat_create, plat_commit over an existing file, onto a
** folder -- DOSDIR.PCX, made by test_dos.sh -- and plat_discard),
** 2 MB and many small XMS allocations (pattern checked across the 64 KB
** and 1 MB lines), the allocator's books and fail hook, copies above
** 64 KB (the addr32 string instructions), a monotonic clock, fx_mul /
** fx_div / fx_sqrt against values computed here by other means, the mode
** 13h display.  "DOSTEST f" divides by zero: the pm32 build must report
** the CPU exception and return to DOS.
** Prints "name... ok" lines and "N passed, N failed" (fmt.c formats).
*/
#include "plat.h"
#include "fmt.h"
#include "fx.h"

#include <stddef.h>
void *memset(void *d, int c, size_t n);
void *memcpy(void *d, const void *s, size_t n);
int plat_show(const unsigned char *idx, int w, int h,
              const unsigned char *dac);
extern unsigned long dos_base;

typedef struct tally { int pass, fail; } tally;

static void check(tally *t, const char *name, int ok, long want, long got)
{
  if (ok) {
    fmt_out("%s... ok\n", name);
    t->pass++;
  } else {
    fmt_out("%s... FAILED: expected %ld got %ld\n", name, want, got);
    t->fail++;
  }
}

/* Writes 3000 patterned bytes, reads them back, renames, removes. */
static void test_files(tally *t)
{
  static unsigned char a[3000], b[3100];
  plat_file *f;
  long i, n, bad = 0;
  for (i = 0; i < 3000; i++) a[i] = (unsigned char)((i * 7 + 3) & 255);
  f = plat_open("DOSTEST.TMP", 1);
  check(t, "file open write", f != NULL, 1, f != NULL);
  if (f == NULL) return;
  n = plat_write(f, a, 1000);
  n += plat_write(f, a + 1000, 2000);
  check(t, "file write", n == 3000, 3000, n);
  check(t, "file close", plat_close(f), 1, 0);
  check(t, "file rename", plat_rename("DOSTEST.TMP", "DOSTEST.DAT"), 1, 0);
  f = plat_open("DOSTEST.DAT", 0);
  check(t, "file open read", f != NULL, 1, f != NULL);
  if (f == NULL) return;
  n = plat_read(f, b, 10);
  n += plat_read(f, b + 10, 3090);
  check(t, "file read length", n == 3000, 3000, n);
  for (i = 0; i < 3000; i++) if (a[i] != b[i]) bad++;
  check(t, "file read data", bad == 0, 0, bad);
  n = plat_read(f, b, 10);
  check(t, "file read at end", n == 0, 0, n);
  plat_close(f);
  check(t, "file remove", plat_remove("DOSTEST.DAT"), 1, 0);
  f = plat_open("DOSTEST.DAT", 0);
  check(t, "file gone", f == NULL, 0, 1);
}

/* 1 when name holds exactly the n bytes want. */
static int holds(const char *name, const char *want, long n)
{
  char b[16];
  long k, i;
  plat_file *f = plat_open(name, 0);
  if (f == NULL) return 0;
  k = plat_read(f, b, (long)sizeof b);
  plat_close(f);
  if (k != n) return 0;
  for (i = 0; i < n; i++) if (b[i] != want[i]) return 0;
  return 1;
}

/* A pending file for name holding s; 1 if written and closed. */
static int pending(const char *name, const char *s, long n)
{
  plat_file *f = plat_create(name);
  if (f == NULL) return 0;
  plat_write(f, s, n);
  return plat_close(f);
}

/* Output files: new temporaries, put in place only by plat_commit (over
** an existing file: DOS's rename cannot replace, plat_rename goes through
** a backup name), never onto a folder; test_dos.sh checks that no
** temporary or backup file is left in the folder. */
static void test_outputs(tally *t)
{
  char bad[80];
  plat_file *f = plat_open("DOSOUT.DAT", 1);
  if (f) { plat_write(f, "old", 3); plat_close(f); }
  check(t, "output pending", pending("DOSOUT.DAT", "new!", 4), 1, 0);
  check(t, "old file as it was until the commit", holds("DOSOUT.DAT", "old", 3), 1, 0);
  check(t, "commit", plat_commit(bad, (int)sizeof bad), 1, 0);
  check(t, "commit replaced the old file", holds("DOSOUT.DAT", "new!", 4), 1, 0);
  pending("DOSOUT.DAT", "zzz", 3);
  plat_discard();
  check(t, "discard leaves the file", holds("DOSOUT.DAT", "new!", 4), 1, 0);
  check(t, "kind: file", plat_kind("DOSOUT.DAT") == PLAT_FILE, PLAT_FILE,
        plat_kind("DOSOUT.DAT"));
  check(t, "kind: missing", plat_kind("NONE.DAT") == PLAT_NONE, PLAT_NONE,
        plat_kind("NONE.DAT"));
  check(t, "kind: folder", plat_kind("DOSDIR.PCX") == PLAT_DIR, PLAT_DIR,
        plat_kind("DOSDIR.PCX"));
  check(t, "can create here", plat_can_create("X.PCX"), 1, 0);
  check(t, "cannot create in a missing folder",
        !plat_can_create("NODIR\\X.PCX"), 1, 0);
  pending("DOSOUT.DAT", "two", 3);
  check(t, "create in a missing folder fails",
        plat_create("NODIR\\X.PCX") == NULL, 1, 0);
  check(t, "then the commit writes nothing", !plat_commit(bad, (int)sizeof bad)
        && holds("DOSOUT.DAT", "new!", 4), 1, 0);
  pending("DOSDIR.PCX", "dir", 3);
  check(t, "commit onto a folder fails", !plat_commit(bad, (int)sizeof bad)
        && plat_kind("DOSDIR.PCX") == PLAT_DIR && bad[0] == 'D', 1, 0);
  plat_remove("DOSOUT.DAT");
}

/* 2 MB block: a position-dependent pattern written and verified word by
** word, then a copy across it with memcpy (REP MOVSD above 1 MB). */
static void test_memory(tally *t)
{
  unsigned long n = 2UL * 1024 * 1024, i, bad = 0, base = plat_inuse();
  unsigned long *p = (unsigned long *)plat_alloc(n);
  unsigned char *q, *small[64];
  int k;
  check(t, "alloc 2 MB", p != NULL, 1, 0);
  if (p == NULL) return;
  check(t, "block is past 1 MB (XMS)", (unsigned long)p > 0x100000UL,
        0x100000L, (long)(unsigned long)p);
  check(t, "inuse after alloc", plat_inuse() == base + n, (long)(base + n),
        (long)plat_inuse());
  for (i = 0; i < n / 4; i++) p[i] = i * 2654435761UL;
  for (i = 0; i < n / 4; i++) if (p[i] != i * 2654435761UL) bad++;
  check(t, "2 MB pattern", bad == 0, 0, (long)bad);
  memcpy(p, p + n / 8, n / 2);
  for (bad = 0, i = 0; i < n / 8; i++)
    if (p[i] != (i + n / 8) * 2654435761UL) bad++;
  check(t, "memcpy 1 MB", bad == 0, 0, (long)bad);
  memset((unsigned char *)p + 3, 0xA5, 100001UL);
  q = (unsigned char *)p;
  for (bad = 0, i = 3; i < 100004UL; i++) if (q[i] != 0xA5) bad++;
  if (q[100004UL] == 0xA5 || q[2] == 0xA5) bad++;
  check(t, "memset 100001", bad == 0, 0, (long)bad);
  plat_free(p);
  check(t, "inuse after free", plat_inuse() == base, (long)base,
        (long)plat_inuse());
  check(t, "peak", plat_peak() >= base + n, (long)(base + n),
        (long)plat_peak());
  for (k = 0; k < 64; k++) {
    small[k] = (unsigned char *)plat_alloc((unsigned long)(k * 37 + 1));
    if (small[k] != NULL) memset(small[k], k, (unsigned long)(k * 37 + 1));
  }
  for (bad = 0, k = 0; k < 64; k++) {
    int j;
    if (small[k] == NULL) { bad++; continue; }
    for (j = 0; j < k * 37 + 1; j++) if (small[k][j] != k) bad++;
  }
  check(t, "64 small blocks", bad == 0, 0, (long)bad);
  for (k = 0; k < 64; k += 2) plat_free(small[k]);
  for (k = 1; k < 64; k += 2) plat_free(small[k]);
  check(t, "all freed", plat_inuse() == base, (long)base, (long)plat_inuse());
  p = (unsigned long *)plat_alloc(n * 3);
  check(t, "6 MB after frees (merged)", p != NULL, 1, 0);
  plat_free(p);
  plat_fail_after(2);
  p = (unsigned long *)plat_alloc(10);
  q = (unsigned char *)plat_alloc(10);
  check(t, "fail_after 2", p != NULL && q == NULL, 1, 0);
  plat_free(p);
  p = (unsigned long *)plat_alloc(0xFFFFFF00UL);
  check(t, "huge alloc fails", p == NULL, 0, 1);
}

/* Fixed point on the 386: compare with products computed here from
** exact small integers (no 64-bit type needed). */
static void test_fx(tally *t)
{
  fx a = FX_INT(3) + FX_HALF, b = -FX_INT(2) - FX_HALF / 2; /* 3.5, -2.25 */
  check(t, "fx_mul 3.5*-2.25", fx_mul(a, b) == -(FX_INT(7) + FX_ONE / 8 * 7),
        -(FX_INT(7) + FX_ONE / 8 * 7), fx_mul(a, b));
  check(t, "fx_mul floor", fx_mul(-1, 1) == -1, -1, fx_mul(-1, 1));
  check(t, "fx_div 7/2", fx_div(FX_INT(7), FX_INT(2)) == FX_INT(3) + FX_HALF,
        FX_INT(3) + FX_HALF, fx_div(FX_INT(7), FX_INT(2)));
  check(t, "fx_div -1/3 trunc", fx_div(-FX_ONE, FX_INT(3)) == -21845, -21845,
        fx_div(-FX_ONE, FX_INT(3)));
  check(t, "fx_sqrt 2", fx_sqrt(FX_INT(2)) == 92681, 92681,
        fx_sqrt(FX_INT(2)));
  check(t, "fx_sqrt 100", fx_sqrt(FX_INT(100)) == FX_INT(10), FX_INT(10),
        fx_sqrt(FX_INT(100)));
  fx_clear();
  check(t, "fx_mul saturates", fx_mul(FX_MAX, FX_INT(2)) == FX_MAX
        && fx_overflows == 1, 1, (long)fx_overflows);
}

/* The clock moves forward and agrees with the BIOS tick (~55 ms). */
static void test_clock(tally *t)
{
  unsigned long t0 = plat_us(), t1, prev = t0, back = 0, n = 0;
  do {
    t1 = plat_us();
    if (t1 < prev) back++;
    prev = t1;
    n++;
  } while (t1 - t0 < 200000UL && n < 50000000UL);
  check(t, "clock monotonic", back == 0, 0, (long)back);
  check(t, "clock reaches 200 ms", t1 - t0 >= 200000UL, 200000L,
        (long)(t1 - t0));
  fmt_out("clock: %lu reads in %lu us\n", n, t1 - t0);
}

/* Mode 13h: a 100x50 pattern shown centred must be in video memory at
** (110, 75), the DAC must read back, and text mode must come back. */
static void test_vga(tally *t)
{
  static unsigned char img[50][100], dac[768];
  unsigned char *scr;
  long bad = 0, i;
  int x, y;
  for (y = 0; y < 50; y++)
    for (x = 0; x < 100; x++) img[y][x] = (unsigned char)(x * 3 + y * 7);
  for (i = 0; i < 768; i++) dac[i] = (unsigned char)((i * 5) & 63);
  check(t, "vga show", plat_show(&img[0][0], 100, 50, dac), 1, 0);
  scr = (unsigned char *)(0xA0000UL - dos_base);
  for (y = 0; y < 50; y++)
    for (x = 0; x < 100; x++)
      if (scr[(75 + y) * 320 + 110 + x] != img[y][x]) bad++;
  if (scr[75 * 320 + 109] != 0 || scr[74 * 320 + 110] != 0) bad++;
  check(t, "vga blit centred", bad == 0, 0, bad);
  __asm__ __volatile__("outb %%al, %%dx" : : "a"(0), "d"(0x3C7));
  for (bad = 0, i = 0; i < 768; i++) {
    unsigned char v;
    __asm__ __volatile__("inb %%dx, %%al" : "=a"(v) : "d"(0x3C9));
    if (v != dac[i]) bad++;
  }
  check(t, "vga dac", bad == 0, 0, bad);
  check(t, "vga back to text", plat_show(NULL, 0, 0, NULL), 1, 0);
}

int main(int argc, char **argv)
{
  tally t;
  int i;
  unsigned long t0 = plat_us();
  t.pass = t.fail = 0;
  if (argc == 2 && argv[1][0] == 'f') {     /* DOSTEST f: a CPU fault */
    volatile int zero = 0;
    fmt_out("dividing by zero\n");
    fmt_out("%d\n", argc / zero);
    return 0;
  }
  for (i = 0; i < argc; i++) fmt_out("argv[%d] = '%s'\n", i, argv[i]);
  check(&t, "argc", argc == 4, 4, argc);
  if (argc == 4) {
    check(&t, "argv quoted", argv[2][0] == 'b' && argv[2][1] == ' '
          && argv[2][2] == 'c', 1, 0);
  }
  test_files(&t);
  test_outputs(&t);
  test_memory(&t);
  test_fx(&t);
  test_clock(&t);
  test_vga(&t);
  fmt_out("err tty: %d\n", plat_err_tty());
  fmt_out("total time %lu us\n", plat_us() - t0);
  fmt_out("%d passed, %d failed\n", t.pass, t.fail);
  return t.fail != 0;
}
