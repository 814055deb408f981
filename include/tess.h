/*
** tess.h -- tessellation of the scene into triangles (tess_*).
**
** Every primitive becomes triangles whose vertices carry the analytic (or,
** for pp meshes, given) unit normal and the shape operator of the surface
** as a symmetric 3x3 world-space tensor K = sum k_i e_i e_i^T over the
** principal directions e_i (doc/DESIGN.txt section 4): k > 0 where the surface
** is concave on the side its normal points to.  Storing the tensor in
** world space lets it be interpolated across a triangle without aligning
** tangent frames; it is projected into the (t, s) frame per pixel.
** Formats: positions and normals 16.16 (normals unit); K in 16.16 (1/R).
*/
#ifndef TESS_H
#define TESS_H

#include "seg.h"

enum { TK_XX, TK_YY, TK_ZZ, TK_XY, TK_XZ, TK_YZ };

typedef struct tess_vert {
  v3 p;                /* canonical position                         */
  v3 n;                /* unit normal, towards the visible/reflecting side */
  fx k[6];             /* shape operator, TK_* order                  */
} tess_vert;

enum {                 /* tess_tri.flags */
  TT_TWOSIDED = 1,     /* visible (and reflecting) from both sides    */
  TT_SLIVER = 2,       /* too thin for barycentrics: flat attributes  */
  TT_MIRROR = 4,       /* material has ks > 0                         */
  TT_CULL = 8,         /* the camera sees only the normal side        */
  TT_FLAT = 16         /* equal vertex normals and no curvature: the  */
                       /* facet normal serves (no interpolation)      */
};

typedef struct tess_tri {
  int v[3];            /* vertex indices                              */
  int mat;             /* material index                              */
  int prim;            /* primitive index in the scene                */
  int refl;            /* reflector index, -1 if not a mirror         */
  int flags;           /* TT_*                                        */
  v3 n;                /* unit facet normal (same side as vertex normals) */
  fx d;                /* plane: n . p = d                            */
  v3 g1, g2;           /* barycentrics: b1 = (P-P0).g1, b2 = (P-P0).g2 */
} tess_tri;

/* A run of consecutive triangles [t0, t1) of one primitive and one
** reflector (refl, -1: none), and a sphere (centre c, radius r) that
** holds their vertices: a scan skips a run whose sphere lies wholly
** outside its view (cube.h).  r is FX_MAX when the run is too large for
** the test. */
typedef struct tess_grp { int t0, t1, refl; v3 c; fx r; } tess_grp;

typedef struct tess_mesh {
  tess_vert *verts; int nverts;
  tess_tri *tris;   int ntris;
  int nrefl;           /* reflectors: mirror surfaces (srf.h)         */
  int *refl_prim;      /* reflector -> its first primitive             */
  int *refl_nprims;    /* reflector -> primitives it joins (refl_prim's block) */
  int ndropped;        /* degenerate triangles dropped                */
  long nclass[SCN_CAP + 1];  /* triangles kept per primitive kind (SCN_*) */
  tess_grp *grp; int ngrp;   /* the runs, in mesh order (cube_groups)  */
  int *rgrp;           /* nrefl + 1 starts, then run indices: reflector */
                       /* r's runs are rgrp[rgrp[r] .. rgrp[r + 1])    */
} tess_mesh;

/* The surface triangle t belongs to, as a primitive number: a mirror's
** reflector (srf.h: the first primitive of a joined surface, so the 48 pp
** patches of a tessellated sphere are one surface), else t's primitive.
** The environment maps keep and look up light per surface (zem.c). */
#define TESS_SURF(m, t) ((t)->refl >= 0 ? (m)->refl_prim[(t)->refl] : (t)->prim)

/* Builds the mesh with n segments around curved primitives (n >= 3),
** or adaptively (n = 0: seg_opts with the bound ZB_DEF_TESSERR and no
** views, i.e. by curvature alone).  0 on out of memory. */
int tess_build(const scn_scene *s, int n, tess_mesh *m);
int tess_build_opts(const scn_scene *s, const seg_opts *o, tess_mesh *m);
void tess_free(tess_mesh *m);
/* Ear clipping of the polygon (X[i], Y[i]), i < n, n >= 3, whose front is
** counter-clockwise for sgn = 1 (clockwise: -1): the first ear in vertex
** order each time, a fan from the first vertex left when no ear is
** (self-intersecting input).  Writes the n - 2 triangles as index triples
** into tri (3(n - 2) ints) and returns their number, -1 on out of memory;
** *work (if work) = the grid nodes and vertices its searches visited. */
int tess_ears(const fx *X, const fx *Y, int n, int sgn, int *tri, long *work);
/* P's barycentric weights b1, b2 on t's vertices 1 and 2 (g1, g2; a
** sliver's are 1/3 each); inline: tess_interp runs once a shaded pixel. */
FX_INL void tess_bary(const tess_mesh *m, const tess_tri *t, const v3 *P,
                      fx *b1, fx *b2)
{
  v3 d;
  if (t->flags & TT_SLIVER) { *b1 = *b2 = FX_ONE / 3; return; }
  d = v3_sub(*P, m->verts[t->v[0]].p);
  *b1 = v3_dot(d, t->g1);
  *b2 = v3_dot(d, t->g2);
}
/* Interpolated unit normal and shape operator at P on triangle t
** (Phong).  curv 0: the triangle's mean tensor instead (per facet). */
void tess_interp(const tess_mesh *m, const tess_tri *t, const v3 *P, int curv,
                 v3 *n, fx k[6]);

#endif
