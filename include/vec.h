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

v3 v3_cross_exact(v3 a, v3 b);  /* v3_cross for any components */

/* As fx.h's hot ones: one body each, inline where they are used. */
FX_INL v3 v3_make(fx x, fx y, fx z)
{
  v3 r;
  r.x = x; r.y = y; r.z = z;
#ifdef __TINYC__
  r.pad_ = 0;
#endif
  return r;
}

FX_INL v3 v3_add(v3 a, v3 b)
{
  return v3_make(fx_add(a.x, b.x), fx_add(a.y, b.y), fx_add(a.z, b.z));
}

FX_INL v3 v3_sub(v3 a, v3 b)
{
  return v3_make(fx_sub(a.x, b.x), fx_sub(a.y, b.y), fx_sub(a.z, b.z));
}

FX_INL v3 v3_scale(v3 a, fx s)
{
  return v3_make(fx_mul(a.x, s), fx_mul(a.y, s), fx_mul(a.z, s));
}

FX_INL v3 v3_neg(v3 a)
{
  return v3_make(fx_sub(0, a.x), fx_sub(0, a.y), fx_sub(0, a.z));
}

/* floor((ax*bx + ay*by + az*bz) / 2^16), the sum formed exactly. */
FX_INL fx v3_dot(v3 a, v3 b)
{
  return fx_dot3(a.x, b.x, a.y, b.y, a.z, b.z);
}

/* a x b, each component floor((p q - r t) / 2^16) by fx_dot3 (-t cannot
** overflow unless a component is FX_MIN: then the exact function). */
FX_INL v3 v3_cross(v3 a, v3 b)
{
  if (b.x == FX_MIN || b.y == FX_MIN || b.z == FX_MIN) return v3_cross_exact(a, b);
  return v3_make(fx_dot3(a.y, b.z, a.z, -b.y, 0, 0), fx_dot3(a.z, b.x, a.x, -b.z, 0, 0),
                 fx_dot3(a.x, b.y, a.y, -b.x, 0, 0));
}

fx v3_len(v3 a);                /* scales first: no overflow below 32768 */
/* max(r, v3_len(a)) for r >= 0, the root skipped where |a| < r is sure */
fx v3_len_max(v3 a, fx r);
v3 v3_unit(v3 a);               /* zero vector -> zero vector */
v3 v3_perp(v3 a);               /* a unit vector perpendicular to unit a   */
v3 v3_lerp(v3 a, v3 b, fx t);
fx v3_maxabs(v3 a);
void v3_grow(v3 *lo, v3 *hi, v3 p);  /* the box lo..hi grown to hold p */

#endif
