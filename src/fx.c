/*
** fx.c -- fixed-point core (see fx.h for the formats and the contract).
** Everything is computed on unsigned magnitudes so that no line depends on
** signed overflow, on >> of a negative number or on / and % of negatives,
** all of which C89 leaves undefined or implementation-defined.
*/
#include "fx.h"

unsigned long fx_overflows = 0;

#define U32_ALL ((zb_u32)0xFFFFFFFFUL)
#define U32_TOP ((zb_u32)0x80000000UL)

void fx_clear(void)
{
  fx_overflows = 0;
}

fx fx_sat(int neg)
{
  fx_overflows++;
  return neg ? ZB_I32_MIN : ZB_I32_MAX;
}

static void neg64(zb_u32 *hi, zb_u32 *lo)
{
  *lo = (~*lo + 1) & U32_ALL;
  *hi = (~*hi + (*lo == 0 ? 1 : 0)) & U32_ALL;
}

/* hi:lo = |a b| (at most 2^62) */
static void umul64(zb_i32 a, zb_i32 b, zb_u32 *hi, zb_u32 *lo)
{
  fx_mul64(a, b, hi, lo);
  if (*hi & U32_TOP) neg64(hi, lo);
}

/* floor(P / 2^s) of the signed 64-bit P = hi:lo, saturated to 32 bits. */
zb_i32 fx_shr64(zb_u32 hi, zb_u32 lo, int s)
{
  int neg = (hi & U32_TOP) != 0;
  zb_u32 fill = neg ? U32_ALL : 0;
  zb_u32 rlo, rhi;
  if (s == 0) {
    rlo = lo; rhi = hi;
  } else if (s < 32) {
    rlo = ((lo >> s) | (hi << (32 - s))) & U32_ALL;
    rhi = ((hi >> s) | (fill << (32 - s))) & U32_ALL;
  } else {
    rlo = s == 32 ? hi : ((hi >> (s - 32)) | (fill << (64 - s))) & U32_ALL;
    rhi = fill;
  }
  if (rhi != ((rlo & U32_TOP) ? U32_ALL : 0)) return fx_sat(neg);
  return fx_s32(rlo);
}

/* Magnitude quotient of hi:lo by d (unsigned, d != 0); 0 when it does not
** fit 32 bits (*ok cleared).  DIV on FX_ASM builds (measured: the C costs
** 6% to 26% more i386 instructions, through fx_isqrt64); the C shifts and
** subtracts over the low word, the remainder below d <= 2^31 so r << 1
** never wraps. */
static zb_u32 udiv64(zb_u32 hi, zb_u32 lo, zb_u32 d, int *ok)
{
  zb_u32 r = hi, q = 0;
  int i;
  if (hi == 0) return lo / d;
  if (hi >= d) { *ok = 0; return 0; }
#if FX_ASM
  (void)i;
  __asm__("divl %4" : "=a"(q), "=d"(r) : "a"(lo), "d"(hi), "rm"(d) : "cc");
#else
  for (i = 31; i >= 0; i--) {
    r = ((r << 1) | ((lo >> i) & 1U)) & U32_ALL;
    q = (q << 1) & U32_ALL;
    if (r >= d) { r -= d; q |= 1U; }
  }
#endif
  return q;
}

static zb_i32 signq(zb_u32 q, int neg)
{
  if (neg) {
    if (q > U32_TOP) return fx_sat(1);
    return fx_s32((zb_u32)0 - q);
  }
  if (q > (zb_u32)ZB_I32_MAX) return fx_sat(0);
  return (zb_i32)q;
}

fx fx_div_exact(fx a, fx b)
{
  zb_u32 ua = FX_MAG(a), ub = FX_MAG(b), qi, r, q;
  int neg = (a < 0) != (b < 0);
  if (b == 0) {
    if (a == 0) { fx_overflows++; return 0; }
    return fx_sat(a < 0);
  }
  qi = ua / ub;
  r = ua % ub;
  if (qi > 0x8000U) return fx_sat(neg);
  q = qi << 16;
  if (ub <= 0xFFFFU) {
    q |= (r << 16) / ub;                 /* r < ub <= 0xFFFF: no wrap */
  } else {
    int ok = 1;                          /* (r:0000) / ub, r < ub: fits */
    q |= udiv64(r >> 16, (r << 16) & U32_ALL, ub, &ok);
  }
  return signq(q, neg);
}

zb_i32 fx_muldiv_exact(zb_i32 a, zb_i32 b, zb_i32 c)
{
  zb_u32 hi, lo, q;
  int ok = 1, neg = ((a < 0) != (b < 0)) != (c < 0);
  if (c == 0) return fx_sat(neg);
  umul64(a, b, &hi, &lo);
  if (a == 0 || b == 0) return 0;
  q = udiv64(hi, lo, FX_MAG(c), &ok);
  if (!ok) return fx_sat(neg);
  return signq(q, neg);
}

#include "fx_sqrt.h"

/* Start of Newton's method: an x >= sqrt(v) 2^e (v >= 1, e = 0 or 8),
** above it by at most 0.055% plus the rounding up to an integer (none for
** e = 8 and v >= 2^12; one step then leaves an error below 2e-7 of the
** root, and one more division sees the floor is reached).
** With the even shift s that brings v to t = v / 2^s in [2^10, 2^12)
** (exact when s <= 0): sqrt(v) < sqrt(t + 1) 2^(s/2) <= fx_sqrttab[t -
** 1024] 2^(s/2) / 512; times 2^e, rounded up. */
static zb_u32 isqrt_start(zb_u32 v, int e)
{
  int b = fx_bitlen(v), s, k;
  zb_u32 t, r;
  if (b > 12) { s = (b - 11) & ~1; t = v >> s; k = s / 2 + e - 9; }
  else { s = (12 - b) & ~1; t = v << s; k = e - 9 - s / 2; }
  r = fx_sqrttab[t - 1024];
  if (k >= 0) return r << k;                        /* <= 2^16 2^e */
  return (r + ((zb_u32)1 << -k) - 1) >> -k;
}

/* floor(sqrt(hi:lo)) for hi < 2^30: Newton from above (from isqrt_start,
** >= the root and <= 2^31: x >= root keeps (hi:lo)/x below 2^32, and the
** iterates fall monotonically to the floor); values below 2^31 go to
** fx_sqrt. */
zb_u32 fx_isqrt64(zb_u32 hi, zb_u32 lo)
{
  zb_u32 x, y;
  int ok = 1;
  if (hi == 0 && lo < ((zb_u32)1 << 31)) {   /* root < 2^15.5: exact below */
    zb_u32 r = (zb_u32)fx_sqrt((fx)lo);      /* sqrt(lo * 2^16) */
    return r >> 8;
  }
  /* >= the root: sqrt(hi:lo) < sqrt(hi + 1) 2^16 (hi < 2^30), and at
  ** most 2^31 */
  if (hi == 0) x = isqrt_start(lo, 0);
  else {
    x = isqrt_start(hi + 1, 0);
    x = x >= ((zb_u32)1 << 15) ? (zb_u32)1 << 31 : x << 16;
  }
  for (;;) {
    /* (x + q) / 2 without forming x + q: near the top of the range
    ** (roots from 2^31 - 1) the sum reaches 2^32 */
    zb_u32 q = udiv64(hi, lo, x, &ok);
    y = (x >> 1) + (q >> 1) + (x & q & 1U);
    if (!ok || y >= x) break;
    x = y;
  }
  return x;
}

void fx_acc_zero(fx_acc *s)
{
  s->top = 0;
  s->hi = s->lo = 0;
}

/* s += a*b (neg = 0) or s -= a*b (neg != 0).  |a*b| <= 2^62, so the
** negated product still fits 64-bit two's complement. */
void fx_acc_mul(fx_acc *s, zb_i32 a, zb_i32 b, int neg)
{
  zb_u32 hi, lo, l;
  fx_mul64(a, b, &hi, &lo);
  if (neg) neg64(&hi, &lo);
  if (hi & U32_TOP) s->top--;                /* sign extension */
  l = (s->lo + lo) & U32_ALL;
  hi = (hi + (l < lo ? 1 : 0)) & U32_ALL;    /* carry into bit 32 */
  if (hi == 0 && l < lo) s->top++;           /* hi wrapped: 0xFFFFFFFF + 1 */
  s->lo = l;
  l = (s->hi + hi) & U32_ALL;
  if (l < hi) s->top++;                      /* carry into bit 64 */
  s->hi = l;
}

/* floor(s / 2^16) saturated to 32 bits: fits iff the value is in
** [-2^47, 2^47); the result is then bits 16..47, read as two's complement. */
fx fx_acc_fx(const fx_acc *s)
{
  if (s->top == 0 ? s->hi >= 0x8000UL
                  : s->top != -1 || s->hi < (zb_u32)0xFFFF8000UL)
    return fx_sat(s->top < 0);
  return fx_s32(((s->lo >> 16) | (s->hi << 16)) & U32_ALL);
}

fx fx_dot3_exact(fx a0, fx b0, fx a1, fx b1, fx a2, fx b2)
{
  fx_acc s;
  fx_acc_zero(&s);
  fx_acc_mul(&s, a0, b0, 0);
  fx_acc_mul(&s, a1, b1, 0);
  fx_acc_mul(&s, a2, b2, 0);
  return fx_acc_fx(&s);
}

zb_i32 fx_proj(zb_i32 a, zb_i32 b, zb_i32 c)
{
  zb_u32 hi, lo, q;
  int ok = 1, neg = ((a < 0) != (b < 0)) != (c < 0);
  if (c == 0) return neg ? -(zb_i32)0x40000000L : (zb_i32)0x40000000L;
  umul64(a, b, &hi, &lo);
  lo = ((lo >> 12) | (hi << 20)) & U32_ALL;       /* (a b) >> 12, exact */
  hi >>= 12;
  q = udiv64(hi, lo, FX_MAG(c), &ok);
  if (!ok || q > 0x40000000UL) q = 0x40000000UL;  /* clamped, not counted */
  return neg ? -(zb_i32)q : (zb_i32)q;
}

int fx_orient(fx ax, fx ay, fx bx, fx by, fx cx, fx cy)
{
  zb_u32 h1, l1, h2, l2;
  fx_mul64(bx - ax, cy - ay, &h1, &l1);
  fx_mul64(by - ay, cx - ax, &h2, &l2);
  if (h1 == h2 && l1 == l2) return 0;
  if (fx_s32(h1) != fx_s32(h2)) return fx_s32(h1) > fx_s32(h2) ? 1 : -1;
  return l1 > l2 ? 1 : -1;
}

/* c^e for c in [0,1] and an integer exponent, by squaring (specular
** highlights). */
fx fx_powi(fx c, long e)
{
  fx r = FX_ONE;
  while (e > 0 && r > 0) {
    if (e & 1) r = fx_mul(r, c);
    c = fx_mul(c, c);
    e >>= 1;
  }
  return r;
}

fx fx_recip(fx a)
{
  return fx_div(FX_ONE, a);
}

zb_i32 fx_sar(zb_i32 a, int s)
{
  if (a >= 0) return a >> s;
  return -(zb_i32)(((zb_u32)(-(a + 1))) >> s) - 1;
}

zb_i32 fx_floordiv(zb_i32 a, zb_i32 b)
{
  zb_u32 ua = FX_MAG(a), ub = FX_MAG(b), q, r;
  int neg = (a < 0) != (b < 0);
  if (b == 0) return fx_sat(a < 0);
  q = ua / ub;
  r = ua % ub;
  if (neg && r != 0) q++;
  return signq(q, neg);
}

zb_i32 fx_round(fx a)
{
  if (a > FX_MAX - FX_HALF) return 32768L;
  return fx_sar(a + FX_HALF, FX_SHIFT);
}

/* floor(sqrt(a * 2^16)) of the 48-bit value N = a:0000: Newton from
** above, x0 >= sqrt(N) (isqrt_start); the iterates fall monotonically to
** the floor.  N / x < 2^32 since x >= sqrt(N). */
fx fx_sqrt(fx a)
{
  zb_u32 hi, lo, x, y;
  int ok = 1;
  if (a <= 0) {
    if (a < 0) fx_overflows++;
    return 0;
  }
  hi = ((zb_u32)a >> 16) & 0xFFFFU;
  lo = ((zb_u32)a << 16) & U32_ALL;
  x = isqrt_start((zb_u32)a, 8);                  /* sqrt(N) = 2^8 sqrt(a) */
  for (;;) {
    y = (x + udiv64(hi, lo, x, &ok)) >> 1;
    if (y >= x) break;
    x = y;
  }
  return (fx)x;
}

#include "fx_sin.h"

/* sin of a binary angle (65536 = full turn): quarter-wave table in 2.30,
** linear interpolation over 64 steps, rounded to 16.16.  Error < 2^-16. */
fx fx_sin(zb_u32 ang)
{
  zb_u32 a = ang & 0xFFFFU, q = a >> 14, i = a & 0x3FFFU;
  zb_i32 v, t0, t1;
  zb_u32 f;
  if (q & 1U) i = 0x4000U - i;
  f = i & 63U;
  i >>= 6;
  t0 = fx_sintab[i];
  t1 = i < 256 ? fx_sintab[i + 1] : t0;
  v = t0 + (zb_i32)(((zb_u32)(t1 - t0) * f) >> 6);   /* t1 >= t0: no sign */
  v = (v + (1L << 13)) >> 14;
  return q >= 2 ? -v : v;
}

fx fx_cos(zb_u32 ang)
{
  return fx_sin(ang + 0x4000U);
}

fx fx_tan(zb_u32 ang)
{
  return fx_div(fx_sin(ang), fx_cos(ang));
}

zb_u32 fx_deg2ang(fx deg)
{
  /* deg * 65536 / 360 in binary-angle units, rounded, wrapped to 16 bits */
  zb_i32 a = fx_floordiv(deg, 360);
  /* 0 <= r < 360, formed modulo 2^32: a * 360 overflows near FX_MIN */
  zb_u32 r = ((zb_u32)deg - (zb_u32)a * 360U) & U32_ALL;
  if (r >= 180) a++;
  return (zb_u32)a & 0xFFFFU;
}
