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
**
** A map costs its faces' builds, a scan of the mesh each, whatever the
** number of pixels it serves: balls_s3.nff's 820 small mirror spheres,
** most a few dozen pixels, paid 5.4 G i386 instructions for 570 maps'
** mirror pixels.  So a reflector whose pixels cost less traced on the
** mesh (quality mirtrace auto, the default: mir_cheaper's estimate, in
** triangle tests, from its pixel count and how much of its surroundings
** each run's bounding sphere fills) traces every pixel's reflected ray
** that way: each run's sphere tested against the ray, then the triangles
** of those it meets, the nearest hit inside its triangle (with the
** walk's barycentric slack, mir_accept's) kept -- among the triangles its
** map would hold (not its own, none facing away from all of it:
** zem_away; no sliver, which a walk may keep), so what it shows is what
** the map holds, met exactly, not through its texels.  The grid
** above still serves it (corner hits tried first).  The light pass still
** builds what faces its light needs.
*/
#ifndef MIR_H
#define MIR_H

#include "rnd.h"

/* Costs of mir.c's choice between a reflector's map and the mesh (quality
** mirtrace auto), in tests of a triangle (mir_cast_run's, about 170 i386
** instructions): a run's sphere (mir_ball) costs 1 / MIR_RUN_COST of
** one, a map MIR_MAP_COST a triangle of the mesh (balls_s3.nff: its 570
** maps' 2,440 faces cost 5.7 G instructions over 37,286 triangles). */
#define MIR_RUN_COST 4
#define MIR_MAP_COST 2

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
