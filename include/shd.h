/*
** shd.h -- cube shadow buffers of point lights (shd_*).
**
** Six 90-degree faces of n x n texels around the light.  A texel holds the
** depth of the nearest surface as a 16-bit code of q = near / z (z along
** the face axis): a small float, 5-bit exponent and 11-bit mantissa, so
** that 768 KB hold a 256^2 cube at a relative depth step of 2^-11
** (code 0: nothing there).  Coding truncates towards farther depths, so a
** surface is never shadowed by its own stored depth.
** Bias: a point is in shadow when the stored surface is nearer than the
** point by more than (1 + min(tan t, 8)) * 1.5 texel footprints plus the
** code step, t the angle of incidence: enough for the depth change across
** one texel of a slanted surface, little enough that shadows stay
** attached (tested on the room scene).
*/
#ifndef SHD_H
#define SHD_H

#include "tess.h"
#include "rast.h"

typedef struct shd_cube {
  v3 pos;                    /* light position                        */
  int n;                     /* face size                             */
  fx near;                   /* near plane of the faces               */
  unsigned short *depth[6];  /* n*n codes per face; NULL: not built  */
  rast_view face[6];
  unsigned long written;     /* texel writes (statistics)             */
} shd_cube;

/* Builds the faces whose bit is set in facemask (bit f: face f).
** 0 on out of memory. */
int shd_build(shd_cube *c, const tess_mesh *m, v3 pos, int n, fx near,
              int facemask);
void shd_free(shd_cube *c);
/* 1 when P (with unit normal nrm towards the light's side, cos = n.l)
** is lit.  A point on a face that was not built counts as lit. */
int shd_lit(const shd_cube *c, v3 P, fx cosi);
/* The 16-bit depth code of q (2.30) and back (the code's lower bound). */
unsigned shd_encode(zb_i32 q);
zb_i32 shd_decode(unsigned code);

#endif
