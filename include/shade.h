/*
** shade.h -- the shading pass (shade_*): direct light of each light and
** the maps' reflected light on every visible pixel, and the pieces of it
** the mirror pixels share (the geometry of a pixel, the direct light at a
** point, the reflected light gathered at a point).
**
** Direct light is shaded exactly at the corners of SHADE_BLK x SHADE_BLK
** pixel blocks and interpolated (bilinear) inside a block only where
** that is proven safe (shade.c: one surface and material at all corners,
** no highlight, and the shadow buffer's texels under the whole block
** giving every point of it the same verdict as shd_lit would); the
** gather is skipped in a block only where no lookup inside it can find
** light.  Elsewhere every pixel is shaded exactly.  Quality knob
** shade=exact shades every pixel exactly (the reference for the test).
*/
#ifndef SHADE_H
#define SHADE_H

#include "rnd.h"
#include "shd.h"

#define SHADE_BLK 4

/* Per-pixel geometry of the visible surface (shade_geom). */
typedef struct shade_pix {
  const tess_tri *t;
  v3 P;                 /* world position                          */
  v3 n;                 /* unit normal, turned towards the eye     */
  v3 v;                 /* unit direction to the eye (want_v)      */
} shade_pix;

/* Geometry of the surface seen at pixel (x, y) (col, row: the eye rays'
** column and row parts); the view direction only when want_v. */
void shade_geom(const rnd_ctx *r, const v3 *col, const v3 *row, int x,
                int y, shade_pix *g, int want_v);
/* Irradiance E of light L at P with unit normal n (towards the side
** being lit) on triangle tri, shadow-tested when sc is given; 0 when
** unlit.  *lp, *dp and *cp (each may be NULL) return the vector to the
** light, its length and the cosine, for highlights. */
int shade_direct(rnd_ctx *r, const scn_light *L, shd_cube *sc, const v3 *P,
                 int tri, const v3 *n, fx *E, v3 *lp, fx *dp, fx *cp);
/* Adds every lit map's reflected-light irradiance at P on triangle tri
** into E: the maps that hold light on tri's surface (r->gat, gat.h), or
** without the index every map with deposits; counted in r->st. */
void shade_gather(rnd_ctx *r, int tri, const v3 *P, fx *E);
/* On every visible pixel: the direct light of light L (sc: its shadow
** buffer, NULL: no shadows; L NULL: none) -- Lambert and, when asked, a
** Phong highlight on mirror materials -- and, when refl is set (the last
** light), the reflected light of every map.  0 on out of memory. */
int shade_pixels(rnd_ctx *r, const scn_light *L, shd_cube *sc, int refl,
                 const v3 *col, const v3 *row);

#endif
