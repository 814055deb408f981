/*
** vec.h -- 3-vectors of 16.16 fx (v3_*).  Checked arithmetic (saturates
** and counts in fx_overflows).  Unit vectors are fx too (|u| = FX_ONE).
*/
#ifndef VEC_H
#define VEC_H

#include "fx.h"

typedef struct v3 {
  fx x, y, z;
#ifdef __TINYC__
  fx pad_;   /* tcc (0.9.27, x86-64) stores 16 bytes when it returns a
                12-byte struct, clobbering what lies next to it: there v3
                is 16 bytes; the pad is never read */
#endif
} v3;

fx v3_dot_exact(v3 a, v3 b);    /* v3_dot for any components (96-bit sum) */

#if FX_INLINE
/* As fx.h's hot five: inlined on x86 GCC and clang, functions elsewhere. */
static __inline__ v3 v3_make(fx x, fx y, fx z)
{
  v3 r;
  r.x = x; r.y = y; r.z = z;
  return r;
}

static __inline__ v3 v3_add(v3 a, v3 b)
{
  return v3_make(fx_add(a.x, b.x), fx_add(a.y, b.y), fx_add(a.z, b.z));
}

static __inline__ v3 v3_sub(v3 a, v3 b)
{
  return v3_make(fx_sub(a.x, b.x), fx_sub(a.y, b.y), fx_sub(a.z, b.z));
}

static __inline__ v3 v3_scale(v3 a, fx s)
{
  return v3_make(fx_mul(a.x, s), fx_mul(a.y, s), fx_mul(a.z, s));
}

static __inline__ v3 v3_neg(v3 a)
{
  return v3_make(fx_sub(0, a.x), fx_sub(0, a.y), fx_sub(0, a.z));
}

/* ** floor(sum / 2^16) of the three 64-bit products: when every component
** lies in [-2^14, 2^14) units (raw [-2^30, 2^30)), |sum| < 3 * 2^60 and
** two's complement 64-bit addition of IMUL's halves is exact; any other
** vector takes the 96-bit path. */
static __inline__ fx v3_dot(v3 a, v3 b)
{
  zb_u32 l0, l1, l2, L, H, c;
  zb_i32 h0, h1, h2;
  const zb_u32 o = 0x40000000UL;
  if ((((zb_u32)a.x + o) | ((zb_u32)a.y + o) | ((zb_u32)a.z + o) |
       ((zb_u32)b.x + o) | ((zb_u32)b.y + o) | ((zb_u32)b.z + o)) & 0x80000000UL)
    return v3_dot_exact(a, b);
  __asm__("imull %3" : "=a"(l0), "=d"(h0) : "a"(a.x), "rm"(b.x) : "cc");
  __asm__("imull %3" : "=a"(l1), "=d"(h1) : "a"(a.y), "rm"(b.y) : "cc");
  __asm__("imull %3" : "=a"(l2), "=d"(h2) : "a"(a.z), "rm"(b.z) : "cc");
  L = (l0 + l1) & 0xFFFFFFFFUL; c = L < l1;
  H = ((zb_u32)h0 + (zb_u32)h1 + c) & 0xFFFFFFFFUL;
  l0 = (L + l2) & 0xFFFFFFFFUL; c = l0 < l2;
  H = (H + (zb_u32)h2 + c) & 0xFFFFFFFFUL;
  /* fits iff H (signed) is in [-2^15, 2^15) */
  if (((H + 0x8000UL) & 0xFFFFFFFFUL) > 0xFFFFUL) return fx_sat((H & 0x80000000UL) != 0);
  H = ((H << 16) | (l0 >> 16)) & 0xFFFFFFFFUL;
  return H <= 0x7FFFFFFFUL ? (fx)H : -(fx)(~H & 0xFFFFFFFFUL) - 1;
}
#else
v3 v3_make(fx x, fx y, fx z);
v3 v3_add(v3 a, v3 b);
v3 v3_sub(v3 a, v3 b);
v3 v3_scale(v3 a, fx s);
v3 v3_neg(v3 a);
fx v3_dot(v3 a, v3 b);          /* rounded once: floor(sum of products / 2^16) */
#endif
v3 v3_cross(v3 a, v3 b);
fx v3_len(v3 a);                /* scales first: no overflow below 32768 */
v3 v3_unit(v3 a);               /* zero vector -> zero vector */
v3 v3_lerp(v3 a, v3 b, fx t);
fx v3_maxabs(v3 a);

#endif
