/*
** fx.h -- fixed-point arithmetic, the number core of zbem (fx_* in fx.c).
**
** Formats (every integer that is not plain is one of these):
**   fx     16.16  signed, range [-32768, 32768 - 2^-16], step 2^-16.
**   fx30    2.30  signed, range [-2, 2), for unit-vector products.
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

/* fx_mul64: 64-bit signed product of two 32-bit integers as hi:lo (two's
** complement); fx_s32: unsigned -> signed without implementation-defined
** behaviour.  Both inline on FX_INLINE builds (below). */

fx fx_div_exact(fx a, fx b);    /* fx_div and fx_muldiv, any operands (the */
zb_i32 fx_muldiv_exact(zb_i32 a, zb_i32 b, zb_i32 c);   /* inline ones' slow path) */
fx fx_sqrt(fx a);               /* floor(sqrt(a)) in 16.16; a<0: 0 + flag */
fx fx_recip(fx a);              /* fx_div(FX_ONE, a)                       */
/* trunc(a*b / (c 2^12)), clamped to +-2^30 without counting: projected
** 28.4 screen offsets of points far outside the view. */
zb_i32 fx_proj(zb_i32 a, zb_i32 b, zb_i32 c);
fx fx_dot3_exact(fx a0, fx b0, fx a1, fx b1, fx a2, fx b2); /* any operands */
zb_u32 fx_isqrt64(zb_u32 hi, zb_u32 lo);  /* floor(sqrt(hi:lo)), hi < 2^30 */
zb_i32 fx_mulshift_exact(zb_i32 a, zb_i32 b, int s); /* floor(a*b/2^s), 0<=s<=62, sat. */
zb_i32 fx_floordiv(zb_i32 a, zb_i32 b); /* floor(a/b), b != 0 */
zb_i32 fx_round(fx a);          /* nearest integer, halves up             */
zb_i32 fx_sar(zb_i32 a, int s); /* floor(a / 2^s), 0 <= s <= 31           */
fx fx_sat(int neg);             /* counts one overflow: FX_MIN if neg, else FX_MAX */

/* The hot ones: floor(a*b/2^16), a+b, a-b, |a| (all saturating), floor(a),
** the 64-bit product and its shifts, the 64-bit-middle quotients, the
** three-term dot product and the bit length.  FX_INLINE (x86 GCC and
** clang with ZB_USE_ASM): defined here,
** inlined where they are used (the 486 pays ~10 instructions a call for
** what is one IMUL or ADD); otherwise ordinary functions in fx.c (the
** portable C).  test/test_fix proves both give the same bits. */
#if ZB_USE_ASM && defined(__GNUC__) && (defined(__i386__) || defined(__x86_64__))
#define FX_INLINE 1
#else
#define FX_INLINE 0
#endif

#if FX_INLINE
static __inline__ fx fx_mul(fx a, fx b)
{
  zb_i32 r, hi;
  /* IMUL, SHRD: r is bits 16..47 of the product; it is the floor when
  ** the high word is in [-2^15, 2^15) */
  __asm__("imull %3\n\tshrdl $16, %%edx, %%eax"
          : "=a"(r), "=d"(hi) : "a"(a), "rm"(b) : "cc");
  if (hi < -0x8000L || hi > 0x7FFFL) return fx_sat(hi < 0);
  return r;
}

static __inline__ void fx_mul64(zb_i32 a, zb_i32 b, zb_u32 *hi, zb_u32 *lo)
{
  zb_u32 h, l;
  __asm__("imull %3" : "=a"(l), "=d"(h) : "a"(a), "rm"(b) : "cc");
  *hi = h;
  *lo = l;
}

static __inline__ zb_i32 fx_s32(zb_u32 u)
{
  u &= 0xFFFFFFFFUL;
  return u <= 0x7FFFFFFFUL ? (zb_i32)u : -(zb_i32)(~u & 0xFFFFFFFFUL) - 1;
}

/* ** floor(a*b / 2^s), saturating: IMUL, SHRD and SAR by s for 0 < s < 32
** (it fits iff the bits above are the sign of the result), else exact. */
static __inline__ zb_i32 fx_mulshift(zb_i32 a, zb_i32 b, int s)
{
  zb_i32 r, hi;
  if (s <= 0 || s >= 32) return fx_mulshift_exact(a, b, s);
  __asm__("imull %3\n\tshrdl %%cl, %%edx, %%eax\n\tsarl %%cl, %%edx"
          : "=a"(r), "=d"(hi) : "a"(a), "rm"(b), "c"(s) : "cc");
  if (hi != (r < 0 ? -1 : 0)) return fx_sat(hi < 0);
  return r;
}

/* ADD / SUB and the overflow flag (SETO): signed overflow exactly, the
** saturated side that of b (add) or of -b (sub). */
static __inline__ fx fx_add(fx a, fx b)
{
  fx r;
  unsigned char o;
  __asm__("addl %3, %0\n\tseto %1" : "=r"(r), "=q"(o) : "0"(a), "rm"(b) : "cc");
  if (o) return fx_sat(b < 0);
  return r;
}

static __inline__ fx fx_sub(fx a, fx b)
{
  fx r;
  unsigned char o;
  __asm__("subl %3, %0\n\tseto %1" : "=r"(r), "=q"(o) : "0"(a), "rm"(b) : "cc");
  if (o) return fx_sat(b > 0);
  return r;
}

static __inline__ fx fx_abs(fx a)
{
  if (a == FX_MIN) return fx_sat(0);
  return a < 0 ? -a : a;
}

/* ** trunc(a*b/c) with a 64-bit middle, saturating: MUL and DIV of the
** magnitudes when the quotient surely fits (high word below |c|/2, so
** DIV cannot fault and |q| < 2^31), else the exact path. */
static __inline__ zb_i32 fx_muldiv(zb_i32 a, zb_i32 b, zb_i32 c)
{
  zb_u32 ua = FX_MAG(a);
  zb_u32 ub = FX_MAG(b);
  zb_u32 uc = FX_MAG(c), hi, lo, q, r;
  __asm__("mull %3" : "=a"(lo), "=d"(hi) : "a"(ua), "rm"(ub) : "cc");
  if (hi >= (uc >> 1)) return fx_muldiv_exact(a, b, c);
  __asm__("divl %4" : "=a"(q), "=d"(r) : "a"(lo), "d"(hi), "rm"(uc) : "cc");
  return ((a < 0) != (b < 0)) != (c < 0) ? -(zb_i32)q : (zb_i32)q;
}

/* ** fx_muldiv(a, FX_ONE, b) with the multiply as a shift (measured: the
** shared form costs 0.7% more instructions on paper.nff); 0/0 is 0. */
static __inline__ fx fx_div(fx a, fx b)           /* trunc(a 2^16 / b) */
{
  zb_u32 ua = FX_MAG(a);
  zb_u32 ub = FX_MAG(b), q, r;
  if ((ua >> 16) >= (ub >> 1)) return fx_div_exact(a, b);   /* also b = 0 */
  __asm__("divl %4" : "=a"(q), "=d"(r) : "a"((ua << 16) & 0xFFFFFFFFUL),
          "d"(ua >> 16), "rm"(ub) : "cc");
  return (a < 0) != (b < 0) ? -(zb_i32)q : (zb_i32)q;
}

/* ** floor(sum / 2^16) of the three 64-bit products: IMUL each, summed
** with ADD/ADC; a signed overflow of the 64-bit sum (OF) sends it to the
** exact 96-bit path, as does a result that does not fit. */
static __inline__ fx fx_dot3(fx a0, fx b0, fx a1, fx b1, fx a2, fx b2)
{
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
  hi = ((hi << 16) | (lo >> 16)) & 0xFFFFFFFFUL;
  return hi <= 0x7FFFFFFFUL ? (fx)hi : -(fx)(~hi & 0xFFFFFFFFUL) - 1;
}

/* ** bit length: BSR (the index of the highest set bit) plus one */
static __inline__ int fx_bitlen(zb_u32 u)
{
  zb_u32 r;
  if (u == 0) return 0;
  __asm__("bsrl %1, %0" : "=r"(r) : "rm"(u) : "cc");
  return (int)r + 1;
}

static __inline__ zb_i32 fx_floor(fx a)
{
  if (a >= 0) return (zb_i32)((zb_u32)a >> FX_SHIFT);
  return -(zb_i32)(((zb_u32)(-(a + 1))) >> FX_SHIFT) - 1;
}
#else
int fx_bitlen(zb_u32 u);        /* bit length of u, 0 for 0               */
void fx_mul64(zb_i32 a, zb_i32 b, zb_u32 *hi, zb_u32 *lo);
zb_i32 fx_s32(zb_u32 u);
zb_i32 fx_mulshift(zb_i32 a, zb_i32 b, int s); /* floor(a*b/2^s), 0<=s<=62, sat. */
fx fx_dot3(fx a0, fx b0, fx a1, fx b1, fx a2, fx b2); /* exact floor(sum/2^16) */
fx fx_div(fx a, fx b);          /* trunc(a*2^16/b), saturating; b=0: by sign */
zb_i32 fx_muldiv(zb_i32 a, zb_i32 b, zb_i32 c); /* trunc(a*b/c), 64-bit middle, sat. */
fx fx_mul(fx a, fx b);          /* floor(a*b/2^16), saturating           */
fx fx_add(fx a, fx b);          /* saturating a+b                         */
fx fx_sub(fx a, fx b);          /* saturating a-b                         */
fx fx_abs(fx a);                /* |a|, FX_MIN saturates                  */
zb_i32 fx_floor(fx a);          /* floor(a) as an integer                 */
#endif

/* Trigonometry on binary angles: a full turn is 65536 (so wrap is a mask). */
fx fx_sin(zb_u32 ang);
fx fx_cos(zb_u32 ang);
zb_u32 fx_deg2ang(fx deg);      /* degrees (16.16) -> binary angle        */
fx fx_tan(zb_u32 ang);          /* saturates near 90 degrees              */

#endif
