/*
** seg.h -- how finely curved primitives are cut (seg_*): the segments
** around and along each sphere, cone, dish and cap that tess_build
** (tess.h) makes, from the surface's curvature (the angle between
** neighbouring facet normals) and its size in every view.
*/
#ifndef SEG_H
#define SEG_H

#include "scn.h"

/* A view the cut is sized for: the eye (f = the camera's focal
** length in pixels) or a light (f = the light-pass samples a unit
** subtends at distance one: shadow face size / 2 / lpstep). */
typedef struct seg_view {
  v3 eye;
  fx f;
} seg_view;

/* How finely curved primitives are cut.  n >= 3: n segments around and
** n/2 along every one (-q tess=N, uniform).  n = 0: adaptive, per
** primitive and per direction (around, along): enough segments that
** neighbouring facet normals differ by at most err degrees on a mirror
** that concentrates light (concave on its reflecting side), 6 times err
** on a convex mirror or a diffuse surface (Phong shading hides facets
** there); fewer where the facets would be smaller than a sample in
** every view (a pixel of the eye, a light-pass sample of a light: 2 of
** them for a diffuse surface, 1 for a mirror); but always enough that
** the chords stay within 1/4 sample of the surface in every view (a
** near light or eye asks for more); between 8 and 256 around, 2 and 128
** along (a cone: 1); all scaled down together by quarters while the
** curved primitives would take more than maxtris triangles. */
#define SEG_MAX 256
typedef struct seg_opts {
  int n;
  fx err;              /* degrees, 16.16, > 0                          */
  const seg_view *views;
  int nviews;
  long maxtris;
} seg_opts;

/* The segments of primitive prim under o, before the budget: around
** (*nu) and along (*nv, 1 for a cone); 0 and 0 for a polygon or patch. */
void seg_counts(const scn_scene *s, const seg_opts *o, int prim, int *nu, int *nv);
/* pp patches are curved surfaces (tess.c cuts each triangle of a curved
** patch into parts whose vertices lie on the surface its vertex normals
** describe): the parts the edge from (pa, na) to (pb, nb) of a patch is
** cut into, a function of the edge alone (not of its material), so that the
** two triangles sharing it meet at the same points (the caller orders its
** ends the same way from both).  Refining moves only the points (the
** normals are interpolated from the patch's vertices either way), but
** where the eye ray meets a chord its normal is the one of the wrong
** point of the arc: cut as seg_counts cuts a sphere, a part turns by at
** most SEG_LAX times err unless the parts would be smaller than 2 samples
** in every view, and always enough parts that each chord lies within 1/4
** sample of the arc in every view (sagitta len/2 tan(turn/4), a part's
** 1/n^2 of it) (balls_s1_tess's spheres of 48 patches: parts of about 9
** degrees, not 15, as balls_s1's spheres' 11); with no views, the turn
** bound alone; with n >= 3, 360/n degrees a part; 1 to SEG_PATCH_MAX. */
#define SEG_PATCH_MAX 16
int seg_patch_edge(const seg_opts *o, v3 pa, v3 na, v3 pb, v3 nb);
/* Every primitive's (seg[2i], seg[2i+1]) = seg_counts, and *lv the cap
** on a patch edge's parts, the budget applied to both (seg: 2 nprims
** ints). */
void seg_plan(const scn_scene *s, const seg_opts *o, int *seg, int *lv);
/* Binary angles of the normal's tilt at the rim: a dish's atan(rim/2f),
** a cap's asin(min(rim/|R|, 1)). */
zb_u32 seg_dish_tilt(const scn_prim *p);
zb_u32 seg_cap_tilt(const scn_prim *p);

#endif
