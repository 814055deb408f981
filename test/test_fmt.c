/*
** test_fmt.c -- fmt.c against the C library's snprintf (integers, strings,
** widths, flags; %F against "%.*f" of the exact value v / 65536, which a
** correct printf rounds to nearest, ties to even) and the hosted platform
** layer plat_std.c (allocation books, the failure hook, files, clock).
**   test_fmt [seed [count]]
*/
#define _POSIX_C_SOURCE 200809L
#include <inttypes.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <sys/stat.h>

#include "fmt.h"
#include "fx.h"
#include "plat.h"
#include "tgroup.h"

static void g_str(grp *g, const char *what, const char *exp, int elen,
                  const char *got, int glen)
{
  g->checks++;
  if (strcmp(exp, got) != 0 || elen != glen)
    g_fail(g, "%s: expected \"%s\" (%d) got \"%s\" (%d)", what, exp, elen,
           got, glen);
}

/* Same format, same arguments, to both formatters. */
#define SAME(g, ...) do { char a_[256], b_[256]; \
  int ra_ = fmt_str(a_, (int)sizeof a_, __VA_ARGS__); \
  int rb_ = snprintf(b_, sizeof b_, __VA_ARGS__); \
  g_str(g, #__VA_ARGS__, b_, rb_, a_, ra_); } while (0)

static uint64_t rng;

static uint64_t xorshift(void)
{
  rng ^= rng >> 12;
  rng ^= rng << 25;
  rng ^= rng >> 27;
  return rng * 0x2545F4914F6CDD1DULL;
}

static void test_fixed_cases(void)
{
  grp g;
  g_begin(&g, "fmt integers, strings, flags vs snprintf");
  SAME(&g, "plain text");
  SAME(&g, "%d|%d|%d|%d", 0, -1, INT32_MAX, INT32_MIN);
  SAME(&g, "%ld|%ld|%lu", (long)INT32_MIN, (long)-42, (unsigned long)4294967295UL);
  SAME(&g, "%u|%x|%X|%lx", 4294967295U, 0xDEADBEEFU, 0xDEADBEEFU, 0x1234abcdUL);
  SAME(&g, "[%5d][%-5d][%05d][%05d]", 42, 42, 42, -42);
  SAME(&g, "[%8x][%-8x][%08X]", 255U, 255U, 255U);
  SAME(&g, "[%s][%10s][%-10s][%.3s][%c][%3c][%-3c]", "abc", "abc", "abc", "abcdef", 'x', 'y', 'z');
  SAME(&g, "[%*d][%-*d][%.*s]", 6, 7, 6, 7, 2, "hello");
  SAME(&g, "[%*d]", -6, 7);
  SAME(&g, "[%.5d][%.0d][%8.3d][%.3x]", 42, 0, -7, 10U);
  SAME(&g, "100%% [%%]");
  SAME(&g, "%i %i", 12, -12);
  SAME(&g, "[%0*u]", 9, 123U);
  g_end(&g);
}

/* %F expected value: what printf gives for the exact double v / 65536. */
static void fx_expect(char *out, size_t n, const char *flags, int width,
                      int prec, fx v)
{
  char f[32];
  if (prec < 0) prec = 4;
  if (width > 0) snprintf(f, sizeof f, "%%%s%d.%df", flags, width, prec);
  else snprintf(f, sizeof f, "%%%s.%df", flags, prec);
  snprintf(out, n, f, v / 65536.0);
}

static void chk_F(grp *g, const char *flags, int width, int prec, fx v)
{
  char f[32], exp[128], got[128], what[96];
  int r;
  if (width > 0 && prec >= 0) snprintf(f, sizeof f, "%%%s%d.%dF", flags, width, prec);
  else if (width > 0) snprintf(f, sizeof f, "%%%s%dF", flags, width);
  else if (prec >= 0) snprintf(f, sizeof f, "%%%s.%dF", flags, prec);
  else snprintf(f, sizeof f, "%%%sF", flags);
  fx_expect(exp, sizeof exp, flags, width, prec, v);
  r = fmt_str(got, (int)sizeof got, f, v);
  snprintf(what, sizeof what, "fmt_str(\"%s\", %" PRId32 ")", f, (int32_t)v);
  g_str(g, what, exp, (int)strlen(exp), got, r);
}

static void test_F(long count)
{
  grp g, h;
  static const int32_t edge[] = {
    0, 1, -1, 2, 3, 6, 7, 65535, 65536, -65536, 32768, -32768, 98304,
    -98304, 163840, INT32_MAX, INT32_MIN, INT32_MAX - 1, INT32_MIN + 1,
    6553, 6554, -6553, 3277, 655, 656, 65530, 65531, 65532, -65530,
    -65531, 0x7FFFFFF8, 429496729, 13, -13, 20480, -20480
  };
  static const char *flags[] = { "", "-", "0" };
  int i, p, w;
  long n;
  g_begin(&g, "%F / %.NF edges, all precisions 0..16, widths");
  for (i = 0; i < (int)(sizeof edge / sizeof edge[0]); i++) {
    for (p = -1; p <= 16; p++) chk_F(&g, "", 0, p, edge[i]);
    for (w = 1; w < 16; w += 7)
      for (p = 0; p < 3; p++) chk_F(&g, flags[p], w, p * 3 - 1, edge[i]);
  }
  /* every 16-bit fraction at the precisions where ties can occur */
  for (i = 0; i < 65536; i++) {
    chk_F(&g, "", 0, 1, i);
    chk_F(&g, "", 0, 3, -i);
    chk_F(&g, "", 0, -1, i + 0x50000);
  }
  g_end(&g);
  g_begin(&h, "%F random values, precisions, widths, flags");
  for (n = 0; n < count; n++) {
    uint64_t r = xorshift();
    int32_t v = (int32_t)(uint32_t)(r >> 32);
    if (r & 1) v = (int32_t)((uint32_t)v >> ((r >> 1) & 31)) * ((r & 64) ? -1 : 1);
    chk_F(&h, flags[(r >> 8) % 3], (int)((r >> 12) % 14), (int)((r >> 16) % 12) - 1, v);
  }
  g_end(&h);
}

static void test_random_ints(long count)
{
  grp g;
  static const char *flags[] = { "", "-", "0" };
  static const char *conv[] = { "d", "u", "x", "X", "ld", "lu", "lx", "i" };
  long n;
  g_begin(&g, "integer conversions, random widths/precisions vs snprintf");
  for (n = 0; n < count; n++) {
    uint64_t r = xorshift();
    char f[32], a[128], b[128];
    int c = (int)(r & 7), w = (int)((r >> 3) % 14), p = (int)((r >> 7) % 12) - 1;
    uint32_t u = (uint32_t)(r >> 32) >> ((r >> 11) & 31);
    int ra, rb;
    if (p >= 0) snprintf(f, sizeof f, "%%%s%d.%d%s", flags[(r >> 16) % 3], w, p, conv[c]);
    else snprintf(f, sizeof f, "%%%s%d%s", flags[(r >> 16) % 3], w, conv[c]);
    if (c == 0 || c == 7) {
      int v = (r >> 20) & 1 ? -(int)(u >> 1) - 1 : (int)(u >> 1);
      ra = fmt_str(a, sizeof a, f, v); rb = snprintf(b, sizeof b, f, v);
    } else if (c == 4) {
      long v = (r >> 20) & 1 ? -(long)(u >> 1) - 1 : (long)(u >> 1);
      ra = fmt_str(a, sizeof a, f, v); rb = snprintf(b, sizeof b, f, v);
    } else if (c >= 5) {
      ra = fmt_str(a, sizeof a, f, (unsigned long)u); rb = snprintf(b, sizeof b, f, (unsigned long)u);
    } else {
      ra = fmt_str(a, sizeof a, f, (unsigned)u); rb = snprintf(b, sizeof b, f, (unsigned)u);
    }
    g_str(&g, f, b, rb, a, ra);
  }
  g_end(&g);
}

static void test_truncation(void)
{
  grp g;
  char buf[16];
  int r;
  g_begin(&g, "truncation, NUL, return length, odd specs");
  memset(buf, 'Z', sizeof buf);
  r = fmt_str(buf, 5, "abc%dgh", 12345);
  g_str(&g, "n=5", "abc1", 10, buf, r);
  g_ok(&g, buf[5] == 'Z', "wrote past n");
  memset(buf, 'Z', sizeof buf);
  r = fmt_str(buf, 1, "abc");
  g_str(&g, "n=1", "", 3, buf, r);
  g_ok(&g, buf[1] == 'Z', "wrote past n=1");
  memset(buf, 'Z', sizeof buf);
  r = fmt_str(buf, 0, "abc");
  g_ok(&g, r == 3 && buf[0] == 'Z', "n=0: nothing written, length returned");
  r = fmt_str(NULL, 0, "%F", (fx)-65536);
  g_ok(&g, r == 7, "NULL buffer, n=0: length of \"-1.0000\"");
  r = fmt_str(buf, sizeof buf, "%F", FX_MIN);
  g_str(&g, "%F of FX_MIN", "-32768.0000", 11, buf, r);
  r = fmt_str(buf, sizeof buf, "%.0F|%.0F|%.0F", (fx)32768, (fx)98304, (fx)-163840);
  g_str(&g, "%.0F ties to even", "0|2|-2", 6, buf, r);
  r = fmt_str(buf, sizeof buf, "%.2F", (fx)-1);
  g_str(&g, "%.2F of -2^-16", "-0.00", 5, buf, r);
  r = fmt_str(buf, sizeof buf, "%s", (const char *)NULL);
  g_str(&g, "%s of NULL", "(null)", 6, buf, r);
  r = fmt_str(buf, sizeof buf, "a%qb%");
  g_str(&g, "unknown conversion copied", "a%qb%", 5, buf, r);
  {
    char wide[64];
    r = fmt_str(wide, sizeof wide, "%.20F", (fx)1);
    g_str(&g, "%.20F exact 2^-16", "0.00001525878906250000", 22, wide, r);
  }
  g_end(&g);
}

/* Runs fn with stdout (fd 1) or stderr (fd 2) sent to a file; returns what
** was written. */
static int capture(int fd, void (*fn)(void), char *out, int n)
{
  char name[] = "/tmp/zbem_fmtXXXXXX";
  int t = mkstemp(name), save, len;
  FILE *f;
  if (t < 0) return -1;
  fflush(stdout); fflush(stderr);
  save = dup(fd);
  dup2(t, fd);
  fn();
  fflush(stdout); fflush(stderr);
  dup2(save, fd);
  close(save);
  close(t);
  f = fopen(name, "rb");
  len = f ? (int)fread(out, 1, (size_t)n - 1, f) : -1;
  if (f) fclose(f);
  remove(name);
  if (len >= 0) out[len] = 0;
  return len;
}

static char longs[3000];
static void do_out(void) { fmt_out("out %d %F\n", -5, (fx)98304); }
static void do_err(void) { fmt_err("err %s\n", "here"); }
static void do_long(void) { fmt_out("%s", longs); }

static void test_streams(void)
{
  grp g;
  char got[4096];
  int len;
  g_begin(&g, "fmt_out / fmt_err reach plat_out / plat_err");
  len = capture(1, do_out, got, sizeof got);
  g_str(&g, "fmt_out", "out -5 1.5000\n", 14, got, len);
  len = capture(2, do_err, got, sizeof got);
  g_str(&g, "fmt_err", "err here\n", 9, got, len);
  memset(longs, 'q', sizeof longs - 1);
  len = capture(1, do_long, got, sizeof got);
  g_ok(&g, len == 1023, "a 2999-character line truncates to 1023");
  g_end(&g);
}

static void test_plat(void)
{
  grp g;
  unsigned long in0 = plat_inuse(), pk;
  char *p, *q, *r;
  char name[64], name2[64], buf[64];
  plat_file *f;
  long n;
  g_begin(&g, "plat_std: allocation books, fail hook, files, clock");
  p = plat_alloc(1000);
  q = plat_alloc(24);
  g_ok(&g, p && q, "plat_alloc returned NULL");
  g_ok(&g, ((uintptr_t)p % 8) == 0 && ((uintptr_t)q % 8) == 0, "alignment");
  g_ok(&g, plat_inuse() == in0 + 1024, "inuse after two allocations");
  pk = plat_peak();
  g_ok(&g, pk >= in0 + 1024, "peak after two allocations");
  memset(p, 1, 1000); memset(q, 2, 24);
  plat_free(p);
  g_ok(&g, plat_inuse() == in0 + 24, "inuse after a free");
  g_ok(&g, plat_peak() == pk, "peak stays after a free");
  plat_free(q);
  plat_free(NULL);
  g_ok(&g, plat_inuse() == in0, "inuse back to start");
  plat_fail_after(3);
  p = plat_alloc(10); q = plat_alloc(10); r = plat_alloc(10);
  g_ok(&g, p && q && !r, "plat_fail_after(3): third allocation fails");
  r = plat_alloc(10);
  g_ok(&g, r != NULL, "allocation works again after the forced failure");
  plat_free(p); plat_free(q); plat_free(r);
  plat_fail_after(1);
  g_ok(&g, plat_alloc(1) == NULL, "plat_fail_after(1): next fails");
  plat_fail_after(0);
  p = plat_alloc(1);
  g_ok(&g, p != NULL, "plat_fail_after(0): never");
  plat_free(p);
  g_ok(&g, plat_inuse() == in0, "no leak from the hook");
  g_ok(&g, plat_alloc(~0UL) == NULL, "absurd size fails cleanly");

  snprintf(name, sizeof name, "/tmp/zbem_plat_%ld.a", (long)getpid());
  snprintf(name2, sizeof name2, "/tmp/zbem_plat_%ld.b", (long)getpid());
  f = plat_open(name, 1);
  g_ok(&g, f != NULL, "open for writing");
  if (f) {
    g_ok(&g, plat_write(f, "hello, ", 7) == 7, "write 7");
    g_ok(&g, plat_write(f, "world", 5) == 5, "write 5");
    g_ok(&g, plat_close(f) != 0, "close after good writes");
  }
  f = plat_open(name2, 1);
  if (f) { plat_write(f, "old", 3); plat_close(f); }
  g_ok(&g, plat_rename(name, name2) != 0, "rename over an existing file");
  f = plat_open(name2, 0);
  g_ok(&g, f != NULL, "open renamed file");
  if (f) {
    n = plat_read(f, buf, sizeof buf);
    g_ok(&g, n == 12 && memcmp(buf, "hello, world", 12) == 0, "read back 12 bytes");
    g_ok(&g, plat_read(f, buf, sizeof buf) == 0, "read at end gives 0");
    plat_close(f);
  }
  g_ok(&g, plat_open(name, 0) == NULL, "old name is gone");
  {
    /* across file systems (rename(2) says EXDEV): /dev/shm to /tmp when
    ** they are two; a copy in the target's folder, renamed onto it */
    struct stat a, b;
    char shm[64];
    snprintf(shm, sizeof shm, "/dev/shm/zbem_plat_%ld", (long)getpid());
    f = stat("/dev/shm", &a) == 0 && stat("/tmp", &b) == 0 && a.st_dev != b.st_dev
        ? plat_open(shm, 1) : NULL;
    if (f) {
      plat_write(f, "moved", 5);
      plat_close(f);
      g_ok(&g, plat_rename(shm, name2) != 0, "rename across file systems");
      f = plat_open(name2, 0);
      n = f ? plat_read(f, buf, sizeof buf) : -1;
      if (f) plat_close(f);
      g_ok(&g, n == 5 && memcmp(buf, "moved", 5) == 0 && stat(shm, &a) != 0,
           "... the target holds the file, the source is gone");
    }
  }
  g_ok(&g, plat_remove(name2) != 0, "remove");
  g_ok(&g, plat_remove(name2) == 0, "remove of a missing file fails");
  f = plat_open("/dev/full", 1);
  if (f) {
    static char big[1 << 16];
    plat_write(f, big, sizeof big);
    g_ok(&g, plat_close(f) == 0, "close reports a failed write (/dev/full)");
  }
  {
    unsigned long t0 = plat_us(), t1;
    struct timespec ts;
    ts.tv_sec = 0; ts.tv_nsec = 20000000L;
    nanosleep(&ts, NULL);
    t1 = plat_us();
    g.checks++;
    if (t1 - t0 < 15000 || t1 - t0 > 2000000)
      g_fail(&g, "plat_us over a 20 ms sleep: expected ~20000 got %lu", t1 - t0);
  }
  g_ok(&g, (plat_err_tty() != 0) == (isatty(2) != 0), "plat_err_tty == isatty(2)");
  g_end(&g);
}

int main(int argc, char **argv)
{
  uint64_t seed = 0x9E3779B97F4A7C15ULL;
  long count = 200000;
  if (argc > 1) seed = strtoull(argv[1], NULL, 0);
  if (argc > 2) count = strtol(argv[2], NULL, 0);
  if (seed == 0) seed = 1;
  rng = seed;
  printf("test_fmt: seed 0x%016" PRIX64 ", %ld random cases per group\n", seed, count);
  test_fixed_cases();
  test_truncation();
  test_F(count);
  test_random_ints(count);
  test_streams();
  test_plat();
  return t_finish();
}
