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

v3 v3_make(fx x, fx y, fx z);
v3 v3_add(v3 a, v3 b);
v3 v3_sub(v3 a, v3 b);
v3 v3_scale(v3 a, fx s);
v3 v3_neg(v3 a);
fx v3_dot(v3 a, v3 b);          /* rounded once: floor(sum of products / 2^16) */
v3 v3_cross(v3 a, v3 b);
fx v3_len(v3 a);                /* scales first: no overflow below 32768 */
v3 v3_unit(v3 a);               /* zero vector -> zero vector */
v3 v3_lerp(v3 a, v3 b, fx t);
fx v3_maxabs(v3 a);

#endif
