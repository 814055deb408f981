/*
** mir.h -- the mirror pixels of curved mirrors (mir_*): what the eye sees
** in them, traced through each mirror's environment map (zem.h), and
** their radiance.  Flat mirrors' pixels are pm.c's (pm_eye).
**
** The pixels are traced on a 4 x 4 grid (quality mirgrid, on by
** default): every grid corner by its map walk (zem_trace); a pixel of a
** block whose four corners' reflected rays all hit the same triangle of
** the pixel's own reflector -- or distinct triangles of one plane (the
** same n and d) -- meets that plane directly (the ray its own: from its
** own mirror point and normal), and keeps the triangle that holds the
** point: the point and distance the walk would give it, by the walk's own
** plane refinement (zem.c visit).  Other pixels walk the map, each hit
** the walk finds tested on its triangle (mir_accept: moved to the
** neighbour the point lies in, or rejected past the surface's boundary,
** so that what the mirror shows has its true silhouettes, not the map
** texels' footprints).  What the grid can miss: a surface that all four
** corners' rays pass by and an inner pixel's ray meets first (smaller
** than the block's reflected footprint); measured on every scene of
** scenes/, bench/scenes and test/hard at their sizes: none, the pictures
** are bit-identical to mirgrid=off's; cup.nff at aa=2: 2 pixels by the
** rim, (109..110, 35), rel. L1 2e-5 between the two.
*/
#ifndef MIR_H
#define MIR_H

#include "rnd.h"

/* After the visibility pass and the maps' planning: the mirror pixels
** of reflectors k0..k1 - 1 into r->mir (curved mirrors here; the flat
** ones by pm_eye, at the first call, which makes r->mir); col and row the
** eye rays' column and row vectors (pixel centres).  Called once a batch
** of maps (mem.h): each pixel is traced exactly as when every reflector
** is traced at once (the same 4 x 4 grid, over every curved mirror's
** pixels; a block's corners of another reflector never help a pixel),
** only its record's place in r->mir differs.  0 on out of memory. */
int mir_trace(rnd_ctx *r, const v3 *col, const v3 *row, int k0, int k1);
/* After every light: each mirror pixel's radiance (what it shows, lit
** directly -- r->mir[].E, from the light passes -- and by every map's
** reflected light, times the mirror's Ks) added into r->rgb. */
void mir_shade(rnd_ctx *r);

#endif
