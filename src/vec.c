/*
** vec.c -- 3-vectors of 16.16 fx (vec.h).  Checked: every result that does
** not fit saturates and counts in fx_overflows.  Sums of products (dot,
** cross, lerp, squared lengths) are formed exactly in fx.h's accumulator and
** rounded once (floor), so v3_dot(a, b) is floor(sum a_i*b_i / 2^16).
*/
#include "vec.h"

#define U32_ALL ((zb_u32)0xFFFFFFFFUL)
#define U32_TOP ((zb_u32)0x80000000UL)

/* One cross-product component: floor((p*q - r*t) / 2^16), exact. */
static fx cross1(fx p, fx q, fx r, fx t)
{
  fx_acc s;
  fx_acc_zero(&s);
  fx_acc_mul(&s, p, q, 0);
  fx_acc_mul(&s, r, t, 1);
  return fx_acc_fx(&s);
}

v3 v3_cross_exact(v3 a, v3 b)
{
  return v3_make(cross1(a.y, b.z, a.z, b.y),
                 cross1(a.z, b.x, a.x, b.z),
                 cross1(a.x, b.y, a.y, b.x));
}

/* a + (b - a) * t as floor((a*2^16 + b*t - a*t) / 2^16), exact: t = 0
** gives a and t = FX_ONE gives b, bit for bit, with no intermediate
** overflow even when b - a would not fit. */
static fx lerp1(fx a, fx b, fx t)
{
  fx_acc s;
  fx_acc_zero(&s);
  fx_acc_mul(&s, a, FX_ONE, 0);
  fx_acc_mul(&s, b, t, 0);
  fx_acc_mul(&s, a, t, 1);
  return fx_acc_fx(&s);
}

v3 v3_lerp(v3 a, v3 b, fx t)
{
  return v3_make(lerp1(a.x, b.x, t), lerp1(a.y, b.y, t), lerp1(a.z, b.z, t));
}

/* The largest |component| of a, unsigned (exact for FX_MIN). */
static zb_u32 maxmag(v3 a)
{
  zb_u32 m = FX_MAG(a.x);
  if (FX_MAG(a.y) > m) m = FX_MAG(a.y);
  if (FX_MAG(a.z) > m) m = FX_MAG(a.z);
  return m;
}

/* Largest |component|; a component of FX_MIN saturates (and counts). */
void v3_grow(v3 *lo, v3 *hi, v3 p)
{
  if (p.x < lo->x) lo->x = p.x;
  if (p.y < lo->y) lo->y = p.y;
  if (p.z < lo->z) lo->z = p.z;
  if (p.x > hi->x) hi->x = p.x;
  if (p.y > hi->y) hi->y = p.y;
  if (p.z > hi->z) hi->z = p.z;
}

fx v3_maxabs(v3 a)
{
  zb_u32 m = maxmag(a);
  if (m > (zb_u32)FX_MAX) {
    fx_overflows++;
    return FX_MAX;
  }
  return (fx)m;
}

/* hi:lo = the exact sum of the squares of a's components (< 3 2^62). */
static void sumsq(v3 a, zb_u32 *hi, zb_u32 *lo)
{
  fx_acc s;
  fx_acc_zero(&s);
  fx_acc_mul(&s, a.x, a.x, 0);
  fx_acc_mul(&s, a.y, a.y, 0);
  fx_acc_mul(&s, a.z, a.z, 0);
  *hi = s.hi;                                /* top is 0 */
  *lo = s.lo;
}

/* Length from the exact 64-bit sum of squares S (raw units), so no square
** can overflow: S is scaled down by the least power of four 4^k that brings
** it below 2^31, then fx_sqrt(S / 4^k) = sqrt(S / 4^k * 2^16) and the
** result is rescaled by 2^(k-8).  For k <= 8 (S < 2^47, |a| < 181) this
** is floor(sqrt(S)) or one unit below; beyond, the relative error is
** < 2^-22.
** |a| >= 32768 saturates. */
static fx len_raw(v3 a)
{
  zb_u32 hi, lo, r;
  int k = 0;
  sumsq(a, &hi, &lo);                        /* S < 3 * 2^62 */
  if (hi >= 0x40000000UL) {                  /* S >= 2^62: |a| >= 32768 */
    fx_overflows++;
    return FX_MAX;
  }
  while (hi != 0 || lo >= U32_TOP) {         /* S / 4^k >= 2^31 */
    lo = ((lo >> 2) | (hi << 30)) & U32_ALL;
    hi >>= 2;
    k++;
  }
  r = (zb_u32)fx_sqrt((fx)lo);
  if (k <= 8) return (fx)(r >> (8 - k));
  return (fx)((r << (k - 8)) & U32_ALL);     /* <= sqrt(S) < 2^31 */
}

fx v3_len(v3 a)
{
  return len_raw(a);
}

/* v3_len(a) <= sqrt(S) (len_raw), so when a bound of the squares in 32
** bits -- each |component| rounded up at 15 bits, |a| < 2^s sqrt(S') --
** shows sqrt(S) < r, the root cannot exceed r: it is skipped (nor can it
** saturate then: fx_overflows counts as before). */
fx v3_len_max(v3 a, fx r)
{
  zb_u32 x = FX_MAG(a.x), y = FX_MAG(a.y), z = FX_MAG(a.z), m = x, rs;
  int s;
  fx d;
  if (y > m) m = y;
  if (z > m) m = z;
  if (r > 0 && m <= (zb_u32)r) {
    s = fx_bitlen(m) - 15;                   /* m >> s < 2^15 */
    if (s < 0) s = 0;
    x = (x >> s) + 1; y = (y >> s) + 1; z = (z >> s) + 1;  /* <= 2^15 each */
    rs = (zb_u32)r >> s;
    if (rs >= 0x10000UL || rs * rs >= x * x + y * y + z * z) return r;
  }
  d = len_raw(a);
  return d > r ? d : r;
}

/* trunc(a 2^16 / len), a component of v3_unit's scaled vector (|a| <
** 2^29) over its length (len in [2^28, 2^30)): fx_muldiv(a, FX_ONE, len),
** whose quick path always holds here (the high word |a| >> 16 is below
** len / 2), without its product and test on FX_ASM builds. */
static fx unit_div(fx a, zb_u32 len)
{
#if FX_ASM
  zb_u32 ua = FX_MAG(a), q, r;
  __asm__("divl %4" : "=a"(q), "=d"(r) : "a"((ua << 16) & U32_ALL), "d"(ua >> 16),
          "rm"(len) : "cc");
  (void)r;
  return a < 0 ? -(fx)q : (fx)q;
#else
  return fx_muldiv(a, FX_ONE, (zb_i32)len);
#endif
}

/* Unit vector: scale a by a power of two so its largest component lies
** in [2^28, 2^29) (tiny vectors gain their bits back, huge ones cannot
** overflow), take the exact 64-bit root, divide.  Zero gives zero. */
v3 v3_unit(v3 a)
{
  zb_u32 m = maxmag(a);
  if (m == 0) return a;
  {
    /* scale the largest component into [2^28, 2^29): the exact sum of
    ** squares S is below 2^60 and its root, the length in the scaled
    ** units, lies in [2^28, 2^30), so each quotient is exact to a unit */
    int sh = 0;
    zb_u32 hi, lo, len;
    v3 b;
    sh = 29 - fx_bitlen(m);     /* m 2^sh in [2^28, 2^29) */
    if (sh >= 0)
      b = v3_make(fx_s32(((zb_u32)a.x << sh) & U32_ALL), fx_s32(((zb_u32)a.y << sh) & U32_ALL),
                  fx_s32(((zb_u32)a.z << sh) & U32_ALL));
    else
      b = v3_make(fx_sar(a.x, -sh), fx_sar(a.y, -sh), fx_sar(a.z, -sh));
    sumsq(b, &hi, &lo);
    len = fx_isqrt64(hi, lo);
    return v3_make(unit_div(b.x, len), unit_div(b.y, len), unit_div(b.z, len));
  }
}

/* unit(t x a) with t the x axis, or the y axis when a is within 60
** degrees of x: never nearly parallel to a. */
v3 v3_perp(v3 a)
{
  v3 t = v3_make(0, FX_ONE, 0);          /* (if, not ?: on structs: tcc) */
  if (fx_abs(a.x) < FX_ONE / 2) t = v3_make(FX_ONE, 0, 0);
  return v3_unit(v3_cross(t, a));
}
