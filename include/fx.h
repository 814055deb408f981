/*
** fx.h -- fixed-point arithmetic, the number core of zbem (fx_* in fx.c).
**
** Formats (every integer that is not plain is one of these):
**   fx     16.16  signed, range [-32768, 32768 - 2^-16], step 2^-16:
**                 positions, normals, colours, irradiance, flux.
**   q       2.30  zb_i32, reciprocal depth near/z of depth buffers and maps,
**                 FX_Q_ONE at the near plane (fx_qinv below).
**   L       6.26  zb_i32, n . dir, the screen-linear numerator of 1/z of a
**                 plane (rast.h).
**   28.4          zb_i32, screen coordinates snapped to 1/16 pixel (rast.h).
**   code  16 bit  shadow-buffer depth: q as a float, 5-bit exponent and
**                 11-bit mantissa (shd.h).
** Rules: fx_mul is exactly floor(a*b / 2^16) of the full 64-bit product
** (what IMUL then SHRD 16 give on a 386); fx_div is trunc(a*2^16 / b)
** (what IDIV gives).  Results that do not fit saturate to FX_MAX/FX_MIN
** and increment the sticky counter fx_overflows, which only fx_clear
** resets.  No signed overflow, no >> of negatives, no / or % of negatives
** anywhere in fx.c: everything is computed on unsigned magnitudes.
*/
#ifndef FX_H
#define FX_H

#include "zb_conf.h"

typedef zb_i32 fx;

#define FX_SHIFT 16
#define FX_ONE   ((fx)65536L)
#define FX_HALF  ((fx)32768L)
#define FX_MAX   ((fx)ZB_I32_MAX)
#define FX_MIN   ((fx)ZB_I32_MIN)
#define FX_INT(i) ((fx)(i) * FX_ONE)       /* |i| < 32768 */

/* Sticky overflow counter: every saturation adds one.  The only mutable
** global of the engine, by design, like errno for Allegro's fixmul. */
extern unsigned long fx_overflows;
void fx_clear(void);

/* |a| as an unsigned 32-bit value, exact for every a (also ZB_I32_MIN);
** a is evaluated twice. */
#define FX_MAG(a) ((a) < 0 ? (zb_u32)0 - (zb_u32)(a) : (zb_u32)(a))

fx fx_div_exact(fx a, fx b);    /* fx_div, fx_muldiv and fx_dot3 below for */
zb_i32 fx_muldiv_exact(zb_i32 a, zb_i32 b, zb_i32 c);   /* any operands */
fx fx_sqrt(fx a);               /* floor(sqrt(a)) in 16.16; a<0: 0 + flag */
fx fx_recip(fx a);              /* fx_div(FX_ONE, a)                       */
fx fx_powi(fx c, long e);       /* c^e, c in [0,1], e >= 0, by squaring    */
/* Sign (1, 0, -1) of the 2D cross (b-a) x (c-a), exact; coordinates
** within +-2^30, so that each difference fits. */
int fx_orient(fx ax, fx ay, fx bx, fx by, fx cx, fx cy);
/* trunc(a*b / (c 2^12)), clamped to +-2^30 without counting: projected
** 28.4 screen offsets of points far outside the view. */
zb_i32 fx_proj(zb_i32 a, zb_i32 b, zb_i32 c);
fx fx_dot3_exact(fx a0, fx b0, fx a1, fx b1, fx a2, fx b2);
zb_u32 fx_isqrt64(zb_u32 hi, zb_u32 lo);  /* floor(sqrt(hi:lo)), hi < 2^30 */
zb_i32 fx_floordiv(zb_i32 a, zb_i32 b); /* floor(a/b), b != 0 */
zb_i32 fx_round(fx a);          /* nearest integer, halves up             */
zb_i32 fx_sar(zb_i32 a, int s); /* floor(a / 2^s), 0 <= s <= 31           */
fx fx_sat(int neg);             /* counts one overflow: FX_MIN if neg, else FX_MAX */

/* floor(P / 2^s) of the signed 64-bit P = hi:lo, 0 <= s <= 62, saturated */
zb_i32 fx_shr64(zb_u32 hi, zb_u32 lo, int s);
extern const unsigned char fx_bitlen8[256];     /* bit lengths of the bytes */

/* Exact sums of a few 64-bit products (dot and cross products, lerps,
** squared lengths): value = top 2^64 + hi 2^32 + lo, hi and lo unsigned;
** three products of magnitude <= 2^62 need 65 bits, top (-3..3) holds
** the bits above 64. */
typedef struct fx_acc {
  int top;            /* bits 64 and up, signed */
  zb_u32 hi, lo;      /* bits 32..63 and 0..31 */
} fx_acc;
void fx_acc_zero(fx_acc *s);
void fx_acc_mul(fx_acc *s, zb_i32 a, zb_i32 b, int neg); /* s += a*b, or -= */
fx fx_acc_fx(const fx_acc *s);  /* floor(s / 2^16), saturated             */

/* The hot ones, inline where they are used (the 486 pays ~10
** instructions a call for what is one IMUL or ADD), one body each.  With
** FX_ASM (x86 GCC and clang with ZB_USE_ASM) the body holds an x86 path
** beside its portable C: IMUL for fx_mul64, fx_mul and fx_dot3 (with
** ADD/ADC), MUL/DIV for fx_div and fx_muldiv where the quotient surely
** fits (else the exact function), ADD/SUB with SETO for fx_add and
** fx_sub, BSR for fx_bitlen; everything else is the C alone (measured:
** the C for any of these costs 1% to 4% more i386 instructions on some
** scene).  test/test_fix (FX_ASM) and test_fix_c (the C) prove both give
** the bits of a 64-bit reference. */
#if ZB_USE_ASM && defined(__GNUC__) && (defined(__i386__) || defined(__x86_64__))
#define FX_ASM 1
#else
#define FX_ASM 0
#endif
#ifdef __GNUC__
#define FX_INL static __inline__
#else
#define FX_INL static   /* C89 has no inline: a static copy per file */
#endif

/* Two's complement reinterpretation of an unsigned 32-bit value. */
FX_INL zb_i32 fx_s32(zb_u32 u)
{
  u &= 0xFFFFFFFFUL;
  if (u <= 0x7FFFFFFFUL) return (zb_i32)u;
  return -(zb_i32)(~u & 0xFFFFFFFFUL) - 1;
}

/* hi:lo = a*b, the 64-bit product in two's complement.  C: four 16x16
** partial products of the magnitudes, then the sign. */
FX_INL void fx_mul64(zb_i32 a, zb_i32 b, zb_u32 *hi, zb_u32 *lo)
{
#if FX_ASM
  zb_u32 h, l;
  __asm__("imull %3" : "=a"(l), "=d"(h) : "a"(a), "rm"(b) : "cc");
  *hi = h;
  *lo = l;
#else
  zb_u32 ua = FX_MAG(a), ub = FX_MAG(b);
  zb_u32 a0 = ua & 0xFFFFU, a1 = (ua >> 16) & 0xFFFFU;
  zb_u32 b0 = ub & 0xFFFFU, b1 = (ub >> 16) & 0xFFFFU;
  zb_u32 p00 = a0 * b0, p01 = a0 * b1, p10 = a1 * b0, p11 = a1 * b1;
  zb_u32 mid = (p01 + p10) & 0xFFFFFFFFUL;
  zb_u32 midc = mid < p01 ? 1 : 0;              /* carry out of mid */
  zb_u32 l = (p00 + (mid << 16)) & 0xFFFFFFFFUL;
  zb_u32 h = (p11 + (mid >> 16) + (midc << 16) + (l < p00 ? 1 : 0)) & 0xFFFFFFFFUL;
  if ((a < 0) != (b < 0)) {                     /* negate hi:lo */
    l = (~l + 1) & 0xFFFFFFFFUL;
    h = (~h + (l == 0 ? 1 : 0)) & 0xFFFFFFFFUL;
  }
  *hi = h;
  *lo = l;
#endif
}

/* floor(a*b / 2^s), 0 <= s <= 62, saturating: for 0 < s < 32 the
** result fits iff the high word (signed) is in [-2^(s-1), 2^(s-1)). */
FX_INL zb_i32 fx_mulshift(zb_i32 a, zb_i32 b, int s)
{
  zb_u32 hi, lo;
  fx_mul64(a, b, &hi, &lo);
  if (s > 0 && s < 32 && (((hi + ((zb_u32)1 << (s - 1))) & 0xFFFFFFFFUL) >> s) == 0)
    return fx_s32(((lo >> s) | (hi << (32 - s))) & 0xFFFFFFFFUL);
  return fx_shr64(hi, lo, s);
}

/* floor(a*b / 2^16), saturating */
FX_INL fx fx_mul(fx a, fx b)
{
#if FX_ASM
  zb_i32 r, hi;
  /* IMUL, SHRD: r is bits 16..47 of the product; it is the floor when
  ** the high word is in [-2^15, 2^15) */
  __asm__("imull %3\n\tshrdl $16, %%edx, %%eax"
          : "=a"(r), "=d"(hi) : "a"(a), "rm"(b) : "cc");
  if (hi < -0x8000L || hi > 0x7FFFL) return fx_sat(hi < 0);
  return r;
#else
  return fx_mulshift(a, b, FX_SHIFT);
#endif
}

/* trunc(a 2^16 / b), saturating; b = 0: by the sign of a (0/0 is 0).
** DIV when the quotient surely fits (high word below |b|/2), as
** fx_muldiv(a, FX_ONE, b) with the multiply a shift (measured: the
** shared form costs 0.7% more instructions on paper.nff). */
FX_INL fx fx_div(fx a, fx b)
{
#if FX_ASM
  zb_u32 ua = FX_MAG(a);
  zb_u32 ub = FX_MAG(b), q, r;
  if ((ua >> 16) < (ub >> 1)) {                       /* also b != 0 */
    __asm__("divl %4" : "=a"(q), "=d"(r) : "a"((ua << 16) & 0xFFFFFFFFUL),
            "d"(ua >> 16), "rm"(ub) : "cc");
    return (a < 0) != (b < 0) ? -(zb_i32)q : (zb_i32)q;
  }
#endif
  return fx_div_exact(a, b);
}

/* trunc(a*b/c) with a 64-bit middle, saturating: MUL and DIV of the
** magnitudes when the quotient surely fits (high word below |c|/2, so
** DIV cannot fault and |q| < 2^31). */
FX_INL zb_i32 fx_muldiv(zb_i32 a, zb_i32 b, zb_i32 c)
{
#if FX_ASM
  zb_u32 ua = FX_MAG(a);
  zb_u32 ub = FX_MAG(b);
  zb_u32 uc = FX_MAG(c), hi, lo, q, r;
  __asm__("mull %3" : "=a"(lo), "=d"(hi) : "a"(ua), "rm"(ub) : "cc");
  if (hi < (uc >> 1)) {
    __asm__("divl %4" : "=a"(q), "=d"(r) : "a"(lo), "d"(hi), "rm"(uc) : "cc");
    return ((a < 0) != (b < 0)) != (c < 0) ? -(zb_i32)q : (zb_i32)q;
  }
#endif
  return fx_muldiv_exact(a, b, c);
}

/* floor((a0 b0 + a1 b1 + a2 b2) / 2^16), the sum exact, saturated.
** IMUL each, summed with ADD/ADC; a signed overflow of the 64-bit sum
** (OF) or a result that does not fit takes the exact path. */
FX_INL fx fx_dot3(fx a0, fx b0, fx a1, fx b1, fx a2, fx b2)
{
#if FX_ASM
  zb_u32 lo, hi, t;
  zb_i32 t2;
  unsigned char ov;
  __asm__("imull %6\n\t"
          "movl %%eax, %0\n\t"
          "movl %%edx, %1\n\t"
          "movl %7, %%eax\n\t"
          "imull %8\n\t"
          "addl %%eax, %0\n\t"
          "adcl %%edx, %1\n\t"
          "seto %2\n\t"
          "movl %9, %%eax\n\t"
          "imull %10\n\t"
          "addl %%eax, %0\n\t"
          "adcl %%edx, %1\n\t"
          "jno 1f\n\t"
          "movb $1, %2\n"
          "1:"
          : "=&r"(lo), "=&r"(hi), "=&q"(ov), "=&a"(t), "=&d"(t2)
          : "3"(a0), "m"(b0), "m"(a1), "m"(b1), "m"(a2), "m"(b2)
          : "cc");
  if (ov) return fx_dot3_exact(a0, b0, a1, b1, a2, b2);
  /* fits iff hi (signed) is in [-2^15, 2^15) */
  if (((hi + 0x8000UL) & 0xFFFFFFFFUL) > 0xFFFFUL) return fx_sat((hi & 0x80000000UL) != 0);
  return fx_s32(((hi << 16) | (lo >> 16)) & 0xFFFFFFFFUL);
#else
  return fx_dot3_exact(a0, b0, a1, b1, a2, b2);
#endif
}

/* a+b and a-b, saturating to the side of b (add) or of -b (sub) */
FX_INL fx fx_add(fx a, fx b)
{
#if FX_ASM
  fx r;
  unsigned char o;
  __asm__("addl %3, %0\n\tseto %1" : "=r"(r), "=q"(o) : "0"(a), "rm"(b) : "cc");
#else
  fx r = fx_s32(((zb_u32)a + (zb_u32)b) & 0xFFFFFFFFUL);
  int o = (a < 0) == (b < 0) && (r < 0) != (a < 0);
#endif
  return o ? fx_sat(b < 0) : r;
}

FX_INL fx fx_sub(fx a, fx b)
{
#if FX_ASM
  fx r;
  unsigned char o;
  __asm__("subl %3, %0\n\tseto %1" : "=r"(r), "=q"(o) : "0"(a), "rm"(b) : "cc");
#else
  fx r = fx_s32(((zb_u32)a - (zb_u32)b) & 0xFFFFFFFFUL);
  int o = (a < 0) != (b < 0) && (r < 0) != (a < 0);
#endif
  return o ? fx_sat(b > 0) : r;
}

FX_INL fx fx_abs(fx a)          /* |a|, FX_MIN saturates */
{
  if (a == FX_MIN) return fx_sat(0);
  return a < 0 ? -a : a;
}

FX_INL int fx_bitlen(zb_u32 u)  /* bit length of u, 0 for 0 */
{
#if FX_ASM
  zb_u32 r;
  if (u == 0) return 0;
  __asm__("bsrl %1, %0" : "=r"(r) : "rm"(u) : "cc");   /* highest set bit */
  return (int)r + 1;
#else
  if (u >> 16) return u >> 24 ? 24 + fx_bitlen8[u >> 24] : 16 + fx_bitlen8[u >> 16];
  return u >> 8 ? 8 + fx_bitlen8[u >> 8] : fx_bitlen8[u];
#endif
}

/* q, the 2.30 reciprocal depth: near/z, 1 (FX_Q_ONE) at the near plane.
** fx_qinv(near, x) = trunc(near 2^30 / x) is q of a depth x, and also the
** depth of a q x: the map is its own inverse.  x = 0 saturates. */
#define FX_Q_SHIFT 30
#define FX_Q_ONE ((zb_i32)1 << FX_Q_SHIFT)
FX_INL zb_i32 fx_qinv(fx near, zb_i32 x)
{
  return fx_muldiv(near, FX_Q_ONE, x);
}

FX_INL zb_i32 fx_floor(fx a)    /* floor(a) as an integer */
{
  if (a >= 0) return (zb_i32)((zb_u32)a >> FX_SHIFT);
  return -(zb_i32)(((zb_u32)(-(a + 1))) >> FX_SHIFT) - 1;
}

/* Trigonometry on binary angles: a full turn is 65536 (so wrap is a mask). */
fx fx_sin(zb_u32 ang);
fx fx_cos(zb_u32 ang);
zb_u32 fx_deg2ang(fx deg);      /* degrees (16.16) -> binary angle        */
fx fx_tan(zb_u32 ang);          /* saturates near 90 degrees              */

#endif
