/*
** test_fix.c -- fx.c and vec.c against independent 64-bit references (and,
** on x86 with GCC, against the hardware's IMUL/SHRD and IDIV).
**   test_fix [seed [count]]   (defaults: seed 0x2545F4914F6CDD1D, 1000000)
** Every case prints "name... ok" or "name... FAILED: expected X got Y" (the
** first mismatch of a group, with its inputs) and the run closes with
** "N passed, N failed".  Every check also compares the change of the
** sticky fx_overflows counter with the one the reference predicts.
*/
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fx.h"
#include "vec.h"
#include "tgroup.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ------------------------------------------------------------ harness */

/* One check of a 32-bit result and the overflow count it added. */
static void g_chk(grp *g, const char *call, int64_t e, int eov, int64_t r,
                  unsigned long dov)
{
  g->checks++;
  if (e != r || (unsigned long)eov != dov)
    g_fail(g, "%s: expected %" PRId64 " (overflows +%d) got %" PRId64
           " (overflows +%lu)", call, e, eov, r, dov);
}

#define RUN(expr, r, d) do { unsigned long b0_ = fx_overflows; \
  (r) = (expr); (d) = fx_overflows - b0_; } while (0)

/* ------------------------------------------------------------ random */

static uint64_t rng;

static uint64_t xorshift(void)          /* xorshift64* (Vigna) */
{
  rng ^= rng >> 12;
  rng ^= rng << 25;
  rng ^= rng >> 27;
  return rng * 0x2545F4914F6CDD1DULL;
}

static const int32_t edge[] = {
  0, 1, -1, 2, -2, 3, -3, 65535, -65535, 65536, -65536, 65537, -65537,
  32768, -32768, 32767, 98304, -98304, 131072, -131072,
  INT32_MAX, INT32_MIN, INT32_MAX - 1, INT32_MIN + 1, INT32_MAX - 65536,
  INT32_MIN + 65536, 0x7FFF0000, -0x7FFF0000, 0x40000000, -0x40000000,
  46340, -46340, 46341, 181 << 16, -(181 << 16), 182 << 16, (181 << 16) + 1,
  11863283, -11863283, 11863284, -11863284, 11863282, 0x00800000, -0x00800000,
  0x0000FFFF, 0x00010001, 0x12345678, -0x12345678, 0x55555555, -0x55555555,
  360, -360, 180, -180, 359, 23592960, -23592960, 23592959, 23592961
};
#define NEDGE ((int)(sizeof edge / sizeof edge[0]))

/* A test value: log-uniform magnitude (so products and quotients land on
** both sides of the overflow boundary), near powers of two, full range, or
** an edge value. */
static int32_t rval(void)
{
  uint64_t r = xorshift();
  uint32_t u = (uint32_t)(r >> 32);
  switch (r & 7) {
  case 0: case 1: case 2: {
    int sh = (int)((r >> 3) & 31);
    uint32_t m = u >> sh;
    return (r >> 8) & 1 ? -(int32_t)(m >> 1) : (int32_t)(m >> 1);
  }
  case 3: {
    int k = (int)((r >> 3) % 31);
    int32_t d = (int32_t)((r >> 8) % 7) - 3;
    int32_t v = (int32_t)(1L << k) + d;
    return (r >> 16) & 1 ? -v : v;
  }
  case 4: case 5:
    return (int32_t)u;
  default:
    return edge[(r >> 3) % NEDGE];
  }
}

/* ------------------------------------------------------------ references */

/* floor(p / 2^s) of a signed 64-bit value, without >> of a negative. */
static int64_t floor_pow2(int64_t p, int s)
{
  if (p >= 0) return p >> s;
  return -(((-(p + 1)) >> s)) - 1;
}

/* floor(a / b), b > 0 or b < 0, with C99's truncating / fixed up. */
static int64_t floor_div(int64_t a, int64_t b)
{
  int64_t q = a / b, r = a % b;
  if (r != 0 && ((r < 0) != (b < 0))) q--;
  return q;
}

static int64_t sat32(int64_t v, int *ov)
{
  *ov = 0;
  if (v > INT32_MAX) { *ov = 1; return INT32_MAX; }
  if (v < INT32_MIN) { *ov = 1; return INT32_MIN; }
  return v;
}

static int64_t ref_mulshift(int32_t a, int32_t b, int s, int *ov)
{
  return sat32(floor_pow2((int64_t)a * b, s), ov);
}

static int64_t ref_div(int32_t a, int32_t b, int *ov)
{
  if (b == 0) { *ov = 1; return a == 0 ? 0 : a < 0 ? INT32_MIN : INT32_MAX; }
  return sat32((int64_t)a * 65536 / b, ov);
}

static int64_t ref_muldiv(int32_t a, int32_t b, int32_t c, int *ov)
{
  if (c == 0) { *ov = 1; return 0; }   /* value unchecked: only saturation */
  return sat32((int64_t)a * b / c, ov);
}

static uint64_t isqrt64(uint64_t x)
{
  uint64_t r = (uint64_t)sqrt((double)x);
  while (r > 0 && r * r > x) r--;
  while ((r + 1) * (r + 1) <= x) r++;
  return r;
}

static int64_t ref_sqrt(int32_t a, int *ov)
{
  *ov = a < 0;
  if (a <= 0) return 0;
  return (int64_t)isqrt64((uint64_t)a << 16);
}

static int64_t ref_floordiv(int32_t a, int32_t b, int *ov)
{
  if (b == 0) { *ov = 1; return a < 0 ? INT32_MIN : INT32_MAX; }
  return sat32(floor_div(a, b), ov);
}

static int64_t ref_round(int32_t a)
{
  return floor_pow2((int64_t)a + 32768, 16);
}

static int64_t ref_deg2ang(int32_t d)
{
  /* round(d / 360) halves up, i.e. floor((2d + 360) / 720), mod 2^16 */
  int64_t a = floor_div(2 * (int64_t)d + 360, 720);
  return a & 0xFFFF;
}

/* ------------------------------------------------------------ x86 */

#if defined(__GNUC__) && (defined(__i386__) || defined(__x86_64__))
#define HAVE_X86 1
static int32_t hw_mul(int32_t a, int32_t b)
{
  int32_t r;
  __asm__("imull %2\n\tshrdl $16, %%edx, %%eax"
          : "=a"(r) : "0"(a), "rm"(b) : "edx", "cc");
  return r;
}

static int32_t hw_div(int32_t a, int32_t b)
{
  int64_t n = (int64_t)a * 65536;
  uint32_t lo = (uint32_t)n;
  uint32_t hi = (uint32_t)((uint64_t)n >> 32);
  int32_t q, r;
  __asm__("idivl %4" : "=a"(q), "=d"(r) : "0"(lo), "1"(hi), "rm"(b) : "cc");
  (void)r;
  return q;
}
#endif

/* ------------------------------------------------------------ fx tests */

typedef struct bin {
  grp mul, div, add, sub, muldiv, mulshift, floordiv, hwmul, hwdiv;
  long hwmul_n, hwdiv_n;
} bin;

static void chk_muldiv(grp *g, int32_t a, int32_t b, int32_t c)
{
  char call[96];
  int64_t e, r;
  int ov;
  unsigned long d;
  sprintf(call, "fx_muldiv(%" PRId32 ", %" PRId32 ", %" PRId32 ")", a, b, c);
  e = ref_muldiv(a, b, c, &ov);
  RUN(fx_muldiv(a, b, c), r, d);
  if (c == 0) {                     /* by sign: only ask for saturation */
    g->checks++;
    if ((r != INT32_MAX && r != INT32_MIN) || d != 1)
      g_fail(g, "%s: expected saturation got %" PRId64, call, r);
  } else {
    g_chk(g, call, e, ov, r, d);
  }
}

static void chk_pair(bin *t, int32_t a, int32_t b, int s, int32_t c)
{
  char call[96];
  int64_t e, r;
  int ov;
  unsigned long d;

  sprintf(call, "fx_mul(%" PRId32 ", %" PRId32 ")", a, b);
  e = ref_mulshift(a, b, 16, &ov);
  RUN(fx_mul(a, b), r, d);
  g_chk(&t->mul, call, e, ov, r, d);
#ifdef HAVE_X86
  if (!ov) {
    t->hwmul_n++;
    sprintf(call, "IMUL/SHRD(%" PRId32 ", %" PRId32 ")", a, b);
    g_chk(&t->hwmul, call, hw_mul(a, b), 0, r, 0);
  }
#endif

  sprintf(call, "fx_div(%" PRId32 ", %" PRId32 ")", a, b);
  e = ref_div(a, b, &ov);
  RUN(fx_div(a, b), r, d);
  g_chk(&t->div, call, e, ov, r, d);
#ifdef HAVE_X86
  if (b != 0 && !ov) {              /* quotient fits: IDIV does not fault */
    t->hwdiv_n++;
    sprintf(call, "IDIV(%" PRId32 "<<16, %" PRId32 ")", a, b);
    g_chk(&t->hwdiv, call, hw_div(a, b), 0, r, 0);
  }
#endif

  sprintf(call, "fx_add(%" PRId32 ", %" PRId32 ")", a, b);
  e = sat32((int64_t)a + b, &ov);
  RUN(fx_add(a, b), r, d);
  g_chk(&t->add, call, e, ov, r, d);

  sprintf(call, "fx_sub(%" PRId32 ", %" PRId32 ")", a, b);
  e = sat32((int64_t)a - b, &ov);
  RUN(fx_sub(a, b), r, d);
  g_chk(&t->sub, call, e, ov, r, d);

  sprintf(call, "fx_mulshift(%" PRId32 ", %" PRId32 ", %d)", a, b, s);
  e = ref_mulshift(a, b, s, &ov);
  RUN(fx_mulshift(a, b, s), r, d);
  g_chk(&t->mulshift, call, e, ov, r, d);

  chk_muldiv(&t->muldiv, a, b, c);

  if (b != 0) {
    sprintf(call, "fx_floordiv(%" PRId32 ", %" PRId32 ")", a, b);
    e = ref_floordiv(a, b, &ov);
    RUN(fx_floordiv(a, b), r, d);
    g_chk(&t->floordiv, call, e, ov, r, d);
  }
}

static void test_binary(long count)
{
  bin t;
  int i, j;
  long n;
  memset(&t, 0, sizeof t);
  g_begin(&t.mul, "fx_mul exact floor of 64-bit product");
  g_begin(&t.div, "fx_div truncation");
  g_begin(&t.add, "fx_add saturation");
  g_begin(&t.sub, "fx_sub saturation");
  g_begin(&t.muldiv, "fx_muldiv");
  g_begin(&t.mulshift, "fx_mulshift");
  g_begin(&t.floordiv, "fx_floordiv");
  g_begin(&t.hwmul, "fx_mul == IMUL+SHRD 16");
  g_begin(&t.hwdiv, "fx_div == IDIV of a<<16");
  for (i = 0; i < NEDGE; i++)
    for (j = 0; j < NEDGE; j++)
      chk_pair(&t, edge[i], edge[j], (i + j) % 63, edge[(i * 7 + j) % NEDGE]);
  for (i = 0; i < NEDGE; i++)            /* muldiv: every edge triple */
    for (j = 0; j < NEDGE; j++) {
      int k;
      for (k = 0; k < NEDGE; k++) chk_muldiv(&t.muldiv, edge[i], edge[j], edge[k]);
    }
  for (n = 0; n < count; n++) {
    int32_t a = rval(), b = rval(), c = rval();
    chk_pair(&t, a, b, (int)(xorshift() % 63), c);
  }
  g_end(&t.mul); g_end(&t.div); g_end(&t.add); g_end(&t.sub);
  g_end(&t.muldiv); g_end(&t.mulshift); g_end(&t.floordiv);
#ifdef HAVE_X86
  /* a guard that the hardware comparison really ran on many inputs */
  if (t.hwmul_n < count / 10) g_fail(&t.hwmul, "only %ld non-overflowing inputs", t.hwmul_n);
  if (t.hwdiv_n < count / 10) g_fail(&t.hwdiv, "only %ld non-faulting inputs", t.hwdiv_n);
  g_end(&t.hwmul); g_end(&t.hwdiv);
#else
  printf("(no x86 GCC: IMUL/IDIV comparison skipped)\n");
#endif
}

static void chk_unary(grp *gs, int32_t a, int s)
{
  char call[64];
  int64_t e, r;
  int ov;
  unsigned long d;

  sprintf(call, "fx_sqrt(%" PRId32 ")", a);
  e = ref_sqrt(a, &ov);
  RUN(fx_sqrt(a), r, d);
  g_chk(&gs[0], call, e, ov, r, d);

  sprintf(call, "fx_sar(%" PRId32 ", %d)", a, s);
  RUN(fx_sar(a, s), r, d);
  g_chk(&gs[1], call, floor_pow2(a, s), 0, r, d);

  sprintf(call, "fx_s32(%" PRIu32 ")", (uint32_t)a);
  {
    uint32_t u = (uint32_t)a;
    e = u >= 0x80000000u ? (int64_t)u - 4294967296LL : (int64_t)u;
    RUN(fx_s32(u), r, d);
    g_chk(&gs[2], call, e, 0, r, d);
  }

  sprintf(call, "fx_floor(%" PRId32 ")", a);
  RUN(fx_floor(a), r, d);
  g_chk(&gs[3], call, floor_pow2(a, 16), 0, r, d);

  sprintf(call, "fx_round(%" PRId32 ")", a);
  RUN(fx_round(a), r, d);
  g_chk(&gs[3], call, ref_round(a), 0, r, d);

  sprintf(call, "fx_abs(%" PRId32 ")", a);
  e = sat32(a < 0 ? -(int64_t)a : a, &ov);
  RUN(fx_abs(a), r, d);
  g_chk(&gs[4], call, e, ov, r, d);

  sprintf(call, "fx_recip(%" PRId32 ")", a);
  e = ref_div(65536, a, &ov);
  RUN(fx_recip(a), r, d);
  g_chk(&gs[4], call, e, ov, r, d);

  sprintf(call, "fx_deg2ang(%" PRId32 ")", a);
  RUN((int64_t)fx_deg2ang(a), r, d);
  g_chk(&gs[5], call, ref_deg2ang(a), 0, r, d);
}

static void test_unary(long count)
{
  grp gs[6];
  int i, s;
  long n;
  g_begin(&gs[0], "fx_sqrt floor of exact root");
  g_begin(&gs[1], "fx_sar floor shift");
  g_begin(&gs[2], "fx_s32 two's complement");
  g_begin(&gs[3], "fx_floor / fx_round");
  g_begin(&gs[4], "fx_abs / fx_recip");
  g_begin(&gs[5], "fx_deg2ang rounding and wrap");
  for (i = 0; i < NEDGE; i++)
    for (s = 0; s < 32; s++) chk_unary(gs, edge[i], s);
  for (s = 0; s < 32; s++) {                   /* every power of two */
    chk_unary(gs, (int32_t)((uint32_t)1 << s), s);
    chk_unary(gs, (int32_t)((uint32_t)0 - ((uint32_t)1 << s)), s);
  }
  for (i = 0; i < 70000; i++) chk_unary(gs, i, i & 31);  /* small, dense */
  for (n = 0; n < count; n++) chk_unary(gs, rval(), (int)(xorshift() & 31));
  for (i = 0; i < 6; i++) g_end(&gs[i]);
}

static void test_trig(void)
{
  grp es, ec, sy, ex, pc, tn;
  double maxs = 0, maxc = 0, maxt = 0;
  uint32_t a;
  g_begin(&es, "fx_sin error < 2^-16 vs libm, all 65536 angles");
  g_begin(&ec, "fx_cos error < 2^-16 vs libm, all 65536 angles");
  g_begin(&sy, "fx_sin/fx_cos symmetries and wrap");
  g_begin(&ex, "fx_sin/fx_cos exact at quadrants");
  g_begin(&pc, "sin^2 + cos^2 within 1.5 units of 1");
  g_begin(&tn, "fx_tan within 4 units for |angle| <= 45 deg");
  for (a = 0; a < 65536; a++) {
    double th = 2 * M_PI * a / 65536.0;
    fx s = fx_sin(a), c = fx_cos(a);
    double es_ = fabs(s - sin(th) * 65536), ec_ = fabs(c - cos(th) * 65536);
    char call[64];
    if (es_ > maxs) maxs = es_;
    if (ec_ > maxc) maxc = ec_;
    es.checks++; ec.checks++;
    if (es_ >= 1) g_fail(&es, "fx_sin(%u): expected %.3f got %d", a, sin(th) * 65536, s);
    if (ec_ >= 1) g_fail(&ec, "fx_cos(%u): expected %.3f got %d", a, cos(th) * 65536, c);
    sprintf(call, "-fx_sin(-%u)", a);
    g_chk(&sy, call, s, 0, -fx_sin((65536 - a) & 0xFFFF), 0);
    sprintf(call, "-fx_sin(%u+32768)", a);
    g_chk(&sy, call, s, 0, -fx_sin(a + 32768), 0);
    sprintf(call, "fx_sin(32768-%u)", a);
    g_chk(&sy, call, s, 0, fx_sin((32768 - a) & 0xFFFF), 0);
    sprintf(call, "fx_cos(-%u)", a);
    g_chk(&sy, call, c, 0, fx_cos((65536 - a) & 0xFFFF), 0);
    sprintf(call, "fx_sin(%u+16384) vs cos", a);
    g_chk(&sy, call, c, 0, fx_sin(a + 16384), 0);
    sprintf(call, "fx_sin(%u + 0x12340000)", a);
    g_chk(&sy, call, s, 0, fx_sin(a + 0x12340000UL), 0);
    pc.checks++;
    {
      double n = sqrt((double)s * s + (double)c * c);
      if (fabs(n - 65536) > 1.5) g_fail(&pc, "angle %u: expected 65536 got %.3f", a, n);
    }
    if (a <= 8192 || a >= 65536 - 8192) {
      double t = tan(th) * 65536, d;
      fx r = fx_tan(a);
      tn.checks++;
      d = fabs(r - t);
      if (d > maxt) maxt = d;
      if (d > 4) g_fail(&tn, "fx_tan(%u): expected %.3f got %d", a, t, r);
    }
  }
  g_chk(&ex, "fx_sin(0)", 0, 0, fx_sin(0), 0);
  g_chk(&ex, "fx_sin(16384)", 65536, 0, fx_sin(16384), 0);
  g_chk(&ex, "fx_sin(32768)", 0, 0, fx_sin(32768), 0);
  g_chk(&ex, "fx_sin(49152)", -65536, 0, fx_sin(49152), 0);
  g_chk(&ex, "fx_cos(0)", 65536, 0, fx_cos(0), 0);
  g_chk(&ex, "fx_cos(32768)", -65536, 0, fx_cos(32768), 0);
  g_end(&es); g_end(&ec); g_end(&sy); g_end(&ex); g_end(&pc); g_end(&tn);
  printf("  max |error|: sin %.4f, cos %.4f units of 2^-16; tan %.3f\n",
         maxs, maxc, maxt);
}

/* fx_bitlen (BSR inline on x86, the byte table otherwise): every power
** of two and its neighbours, and random values, against a shift loop. */
static void test_bitlen(long count)
{
  grp g;
  long n;
  int k;
  g_begin(&g, "fx_bitlen");
  g_chk(&g, "fx_bitlen(0)", 0, 0, fx_bitlen(0), 0);
  for (k = 0; k < 32; k++) {
    uint32_t p = (uint32_t)1 << k;
    g_chk(&g, "fx_bitlen(2^k)", k + 1, 0, fx_bitlen(p), 0);
    g_chk(&g, "fx_bitlen(2^k - 1)", k, 0, fx_bitlen(p - 1), 0);
    if (k > 0) g_chk(&g, "fx_bitlen(2^k + 1)", k + 1, 0, fx_bitlen(p + 1), 0);
  }
  g_chk(&g, "fx_bitlen(2^32 - 1)", 32, 0, fx_bitlen(0xFFFFFFFFU), 0);
  for (n = 0; n < count; n++) {
    uint32_t u = (uint32_t)(xorshift() >> (xorshift() & 31));
    int e = 0;
    while (e < 32 && (u >> e) != 0) e++;
    g_chk(&g, "fx_bitlen(random)", e, 0, fx_bitlen(u), 0);
  }
  g_end(&g);
}

/* fx_isqrt64: the exact floor of the 62-bit root (the start table's
** bound and Newton's descent from above), at perfect squares and their
** neighbours, the ends of its range and random values. */
static void chk_isqrt64(grp *g, uint64_t x)
{
  char call[64];
  sprintf(call, "fx_isqrt64(0x%" PRIX64 ")", x);
  g_chk(g, call, (int64_t)isqrt64(x), 0,
        (int64_t)fx_isqrt64((zb_u32)(x >> 32), (zb_u32)(x & 0xFFFFFFFFU)), 0);
}

static void test_isqrt64(long count)
{
  grp g;
  long n;
  int k;
  g_begin(&g, "fx_isqrt64 floor of exact root");
  for (k = 0; k < 62; k++) {
    uint64_t p = (uint64_t)1 << k, r = isqrt64(p);
    chk_isqrt64(&g, p);
    chk_isqrt64(&g, p - 1);
    chk_isqrt64(&g, p + 1);
    chk_isqrt64(&g, r * r);
    if (r > 0) chk_isqrt64(&g, r * r - 1);
  }
  chk_isqrt64(&g, ((uint64_t)1 << 62) - 1);
  for (n = 0; n < count; n++) {
    uint64_t x = (xorshift() >> 2) >> (xorshift() & 63);
    uint64_t r = isqrt64(x);
    chk_isqrt64(&g, x);
    if (r > 0 && r * r - 1 < ((uint64_t)1 << 62)) chk_isqrt64(&g, r * r - 1);
  }
  g_end(&g);
}

/* The sticky counter: only saturations add, one each; fx_clear resets. */
static void test_sticky(void)
{
  grp g;
  fx r;
  g_begin(&g, "fx_overflows sticky counter");
  fx_clear();
  g_chk(&g, "after fx_clear", 0, 0, (int64_t)fx_overflows, 0);
  r = fx_mul(FX_MAX, FX_MAX);
  g_chk(&g, "fx_mul(MAX, MAX)", FX_MAX, 0, r, 0);
  g_chk(&g, "count after 1 saturation", 1, 0, (int64_t)fx_overflows, 0);
  r = fx_mul(FX_ONE, FX_ONE);
  g_chk(&g, "fx_mul(1, 1)", FX_ONE, 0, r, 0);
  g_chk(&g, "count stays after a good op", 1, 0, (int64_t)fx_overflows, 0);
  r = fx_mul(FX_MIN, FX_MAX);
  g_chk(&g, "fx_mul(MIN, MAX)", FX_MIN, 0, r, 0);
  r = fx_add(FX_MAX, 1);
  g_chk(&g, "fx_add(MAX, 1)", FX_MAX, 0, r, 0);
  r = fx_sub(FX_MIN, 1);
  g_chk(&g, "fx_sub(MIN, 1)", FX_MIN, 0, r, 0);
  r = fx_div(FX_ONE, 0);
  g_chk(&g, "fx_div(1, 0)", FX_MAX, 0, r, 0);
  r = fx_div(-FX_ONE, 0);
  g_chk(&g, "fx_div(-1, 0)", FX_MIN, 0, r, 0);
  r = fx_div(0, 0);
  g_chk(&g, "fx_div(0, 0)", 0, 0, r, 0);
  r = fx_sqrt(-1);
  g_chk(&g, "fx_sqrt(-1)", 0, 0, r, 0);
  r = fx_abs(FX_MIN);
  g_chk(&g, "fx_abs(MIN)", FX_MAX, 0, r, 0);
  r = fx_div(FX_MIN, -FX_ONE);
  g_chk(&g, "fx_div(MIN, -1)", FX_MAX, 0, r, 0);
  g_chk(&g, "count after 10 saturations", 10, 0, (int64_t)fx_overflows, 0);
  (void)fx_add(1, 2); (void)fx_div(1, 3); (void)fx_sqrt(5);
  g_chk(&g, "count stays", 10, 0, (int64_t)fx_overflows, 0);
  fx_clear();
  g_chk(&g, "fx_clear resets", 0, 0, (int64_t)fx_overflows, 0);
  g_end(&g);
}

/* ------------------------------------------------------------ vec tests */

/* floor((sum of p_i) / 2^16) of up to three 64-bit products without a
** 65-bit type: split each into floor part and remainder. */
static int64_t ref_sum3(const int64_t *p, int n, int *ov)
{
  int64_t q = 0, rem = 0;
  int i;
  for (i = 0; i < n; i++) {
    int64_t f = floor_pow2(p[i], 16);
    q += f;
    rem += p[i] - f * 65536;
  }
  return sat32(q + floor_pow2(rem, 16), ov);
}

static int32_t vval(int big)
{
  if (big) return rval();
  return (int32_t)(xorshift() >> 40) - (1 << 23);     /* |v| < 128 */
}

static void chk_vec(grp *gs, v3 a, v3 b, fx t, double *maxlen, double *maxunit)
{
  char call[160];
  int64_t p[3], e, r;
  int ov, i;
  unsigned long d;
  v3 c;
  fx ac[3], bc[3];
  ac[0] = a.x; ac[1] = a.y; ac[2] = a.z;
  bc[0] = b.x; bc[1] = b.y; bc[2] = b.z;

  sprintf(call, "v3_dot((%d,%d,%d), (%d,%d,%d))", a.x, a.y, a.z, b.x, b.y, b.z);
  for (i = 0; i < 3; i++) p[i] = (int64_t)ac[i] * bc[i];
  e = ref_sum3(p, 3, &ov);
  RUN(v3_dot(a, b), r, d);
  g_chk(&gs[0], call, e, ov, r, d);

  {
    unsigned long before = fx_overflows;
    int eov = 0, o;
    int64_t ex[3];
    c = v3_cross(a, b);
    for (i = 0; i < 3; i++) {
      int j = (i + 1) % 3, k = (i + 2) % 3;
      p[0] = (int64_t)ac[j] * bc[k];
      p[1] = -((int64_t)ac[k] * bc[j]);
      ex[i] = ref_sum3(p, 2, &o);
      eov += o;
    }
    sprintf(call, "v3_cross((%d,%d,%d), (%d,%d,%d)).x/y/z", a.x, a.y, a.z, b.x, b.y, b.z);
    g_chk(&gs[1], call, ex[0], eov, c.x, fx_overflows - before);
    g_chk(&gs[1], call, ex[1], 0, c.y, 0);
    g_chk(&gs[1], call, ex[2], 0, c.z, 0);
  }

  {
    unsigned long before = fx_overflows;
    int eov = 0, o;
    int64_t ex[3];
    c = v3_lerp(a, b, t);
    for (i = 0; i < 3; i++) {
      p[0] = (int64_t)ac[i] * 65536;
      p[1] = (int64_t)bc[i] * t;
      p[2] = -((int64_t)ac[i] * t);
      ex[i] = ref_sum3(p, 3, &o);
      eov += o;
    }
    sprintf(call, "v3_lerp((%d,%d,%d), (%d,%d,%d), %d)", a.x, a.y, a.z, b.x, b.y, b.z, t);
    g_chk(&gs[2], call, ex[0], eov, c.x, fx_overflows - before);
    g_chk(&gs[2], call, ex[1], 0, c.y, 0);
    g_chk(&gs[2], call, ex[2], 0, c.z, 0);
  }

  {
    uint64_t s = 0;
    double exact, got, bound;
    for (i = 0; i < 3; i++) s += (uint64_t)((int64_t)ac[i] * ac[i]);
    exact = sqrt((double)s);
    sprintf(call, "v3_len((%d,%d,%d))", a.x, a.y, a.z);
    RUN(v3_len(a), r, d);
    gs[3].checks++;
    if (s >= ((uint64_t)1 << 62)) {
      if (r != FX_MAX || d != 1)
        g_fail(&gs[3], "%s: expected saturation got %" PRId64, call, r);
    } else {
      /* floor(sqrt S) or one below while S < 2^47 (|a| < 181); after that
      ** relative 2^-22 */
      int64_t fl = (int64_t)isqrt64(s);
      got = (double)r;
      bound = s < ((uint64_t)1 << 47) ? 1 : exact * ldexp(1, -22) + 1;
      if (d != 0 || r > fl || (double)fl - got > bound)
        g_fail(&gs[3], "%s: expected %" PRId64 " (-%.1f) got %" PRId64
               " (overflows +%lu)", call, fl, bound, r, d);
      if (exact >= 65536 && (exact - got) / exact > *maxlen) *maxlen = (exact - got) / exact;
    }
    if (s == 0) {
      c = v3_unit(a);
      gs[4].checks++;
      if (c.x || c.y || c.z) g_fail(&gs[4], "v3_unit(0): expected 0 vector");
    } else {
      double len = sqrt((double)ac[0] * ac[0] + (double)ac[1] * ac[1] +
                        (double)ac[2] * ac[2]);
      fx uc[3];
      RUN(v3_unit(a), c, d);
      uc[0] = c.x; uc[1] = c.y; uc[2] = c.z;
      gs[4].checks++;
      for (i = 0; i < 3; i++) {
        double ue = ac[i] / len * 65536, err = fabs(uc[i] - ue);
        if (err > *maxunit) *maxunit = err;
        if (err > 1.01 || d != 0) {
          g_fail(&gs[4], "v3_unit((%d,%d,%d))[%d]: expected %.3f got %d "
                 "(overflows +%lu)", a.x, a.y, a.z, i, ue, uc[i], d);
          break;
        }
      }
    }
  }
}

static void test_vec(long count)
{
  grp gs[5];
  double maxlen = 0, maxunit = 0;
  long n;
  int i, j;
  g_begin(&gs[0], "v3_dot exact single rounding");
  g_begin(&gs[1], "v3_cross exact single rounding");
  g_begin(&gs[2], "v3_lerp exact single rounding");
  g_begin(&gs[3], "v3_len accuracy and saturation");
  g_begin(&gs[4], "v3_unit within 1 unit of a/|a|, tiny and huge");
  for (i = 0; i < NEDGE; i++)
    for (j = 0; j < NEDGE; j++) {
      v3 a = v3_make(edge[i], edge[j], edge[(i + j) % NEDGE]);
      v3 b = v3_make(edge[j], edge[(i * 3) % NEDGE], edge[i]);
      chk_vec(gs, a, b, edge[(i * 5 + j) % NEDGE], &maxlen, &maxunit);
    }
  for (n = 0; n < count; n++) {
    int big = (int)(xorshift() & 1);
    v3 a = v3_make(vval(big), vval(big), vval(big));
    v3 b = v3_make(vval(big), vval(big), vval(big));
    fx t = (xorshift() & 1) ? (int32_t)(xorshift() % 65537) : rval();
    chk_vec(gs, a, b, t, &maxlen, &maxunit);
  }
  for (i = 0; i < 5; i++) g_end(&gs[i]);
  printf("  max v3_len relative error (|a| >= 1) %.3g, max v3_unit error %.3f units\n",
         maxlen, maxunit);
}

/* Hand-computed cases: the answers are written from the maths, not taken
** from a run. */
static void test_vec_fixed(void)
{
  grp g;
  v3 a, u;
  unsigned long before;
  g_begin(&g, "v3 hand cases");
  a = v3_make(3 * FX_ONE, 4 * FX_ONE, 12 * FX_ONE);     /* |a| = 13 */
  g_chk(&g, "v3_len(3,4,12)", 13 * FX_ONE, 0, v3_len(a), 0);
  a = v3_make(3, 4, 12);                                /* tiny: 13 units */
  g_chk(&g, "v3_len(3u,4u,12u)", 13, 0, v3_len(a), 0);
  u = v3_unit(a);                                       /* 3/13 = 15123.69 */
  g_chk(&g, "v3_unit(3u,4u,12u).x", 15123, 0, u.x, 0);
  g_chk(&g, "v3_unit(3u,4u,12u).z", 60494, 0, u.z, 0);  /* 12/13*65536 = 60494.77 */
  u = v3_unit(v3_make(0, -1, 0));
  g_chk(&g, "v3_unit(0,-1u,0).y", -FX_ONE, 0, u.y, 0);
  u = v3_unit(v3_make(FX_MIN, 0, 0));
  g_chk(&g, "v3_unit(MIN,0,0).x", -FX_ONE, 0, u.x, 0);
  u = v3_unit(v3_make(FX_MIN, FX_MIN, FX_MIN));         /* -1/sqrt3 = -37837.23 */
  g_chk(&g, "v3_unit(MIN,MIN,MIN).y", -37837, 0, u.y, 0);
  before = fx_overflows;
  g_chk(&g, "v3_len(MIN,0,0) saturates", FX_MAX, 0, v3_len(v3_make(FX_MIN, 0, 0)), 0);
  g_chk(&g, "... and counts", (int64_t)before + 1, 0, (int64_t)fx_overflows, 0);
  a = v3_make(200 * FX_ONE, 0, 0);                      /* square overflows fx */
  g_chk(&g, "v3_len(200,0,0)", 200 * FX_ONE, 0, v3_len(a), 0);
  g_chk(&g, "v3_dot((1,2,3),(4,5,6))", 32 * FX_ONE, 0,
        v3_dot(v3_make(FX_ONE, 2 * FX_ONE, 3 * FX_ONE),
               v3_make(4 * FX_ONE, 5 * FX_ONE, 6 * FX_ONE)), 0);
  /* three products of 1/2 unit each sum to 1.5 units: floor 1, not 0 */
  g_chk(&g, "v3_dot rounds once", 1, 0,
        v3_dot(v3_make(1, 1, 1), v3_make(32768, 32768, 32768)), 0);
  /* cancellation of huge terms: MAX^2 - MAX^2 + 2^16 */
  g_chk(&g, "v3_dot cancels exactly", 1, 0,
        v3_dot(v3_make(FX_MAX, FX_MAX, 1), v3_make(FX_MAX, -FX_MAX, 65536)), 0);
  /* 3 * 2^62 passes 2^63: a 64-bit sum would wrap to negative */
  g_chk(&g, "v3_dot(MIN3, MIN3) saturates high", FX_MAX, 0,
        v3_dot(v3_make(FX_MIN, FX_MIN, FX_MIN), v3_make(FX_MIN, FX_MIN, FX_MIN)), 0);
  u = v3_cross(v3_make(FX_ONE, 0, 0), v3_make(0, FX_ONE, 0));
  g_chk(&g, "x cross y = z", FX_ONE, 0, u.z, 0);
  g_end(&g);
}

int main(int argc, char **argv)
{
  uint64_t seed = 0x2545F4914F6CDD1DULL;
  long count = 1000000;
  if (argc > 1) seed = strtoull(argv[1], NULL, 0);
  if (argc > 2) count = strtol(argv[2], NULL, 0);
  if (seed == 0) seed = 1;
  rng = seed;
  printf("test_fix: seed 0x%016" PRIX64 ", %ld random cases per group\n", seed, count);
  test_sticky();
  test_bitlen(count);
  test_isqrt64(count / 4);
  test_binary(count);
  test_unary(count);
  test_trig();
  test_vec_fixed();
  test_vec(count / 4);
  return t_finish();
}
