/*
** cube.h -- a mesh scan-converted into one view, a face of a cube map or
** the camera (cube_*): the loop the shadow faces (shd.c), the
** environment maps (zem.c), the light pass (lp.c) and the camera's
** visibility pass (rnd.c) share.
**
** A cube's faces (rast_cube_face views) reject a triangle whose three
** vertices share an outcode bit of the face (rast_tri's own test); each
** vertex's outcodes in all six faces are computed once a cube
** (cube_oc) and a scan into face f looks them up (RAST_OC_OUT) before it
** calls rast_tri, which would otherwise clip and reject the triangle.
*/
#ifndef CUBE_H
#define CUBE_H

#include "tess.h"
#include "rast.h"

/* Outcodes (rast_cube_oc) of every vertex of m in the six faces of a
** cube, in a new table of m->nverts + 1 entries (plat_free it); NULL
** when out of memory. */
zb_u32 *cube_oc(const rast_view face[6], const tess_mesh *m);

/* Which triangles a scan takes: nonzero for triangle i, t = &m->tris[i];
** ctx is the scan's (the span function's). */
typedef int (*cube_take_fn)(const void *ctx, const tess_tri *t);

/* Scan-converts into view v, in mesh order, every triangle i of m that
** take accepts (NULL: every one) and the outcode table oc (cube_oc of the
** cube whose face f v is; NULL: no look-up) does not put outside face f:
** rast_tri(v, ..., t->n, t->d, cull && (t->flags & TT_CULL), fn, i, ctx).
** Stops before the next triangle once *stop is nonzero (stop NULL:
** never).  Returns the number of triangles given to rast_tri. */
unsigned long cube_scan(rast_view *v, const zb_u32 *oc, int f,
                        const tess_mesh *m, int cull, cube_take_fn take,
                        rast_span_fn fn, void *ctx, const int *stop);

/* max(r, v3_len(p - c)) over the vertices p of the triangles [t0, t1)
** of m whose reflector is refl (CUBE_ANY: every triangle).  seen (NULL:
** none) holds a bit a vertex of m: a vertex whose bit is set is not
** measured again, and the bits of those measured are set (cube_unsee
** clears the bytes of triangles [t0, t1)'s vertices). */
#define CUBE_ANY (-2)
fx cube_radius(const tess_mesh *m, int t0, int t1, int refl, v3 c, fx r,
               unsigned char *seen);
void cube_unsee(const tess_mesh *m, int t0, int t1, unsigned char *seen);

/* The runs of m (tess_grp: m->grp, m->ngrp, m->rgrp), each primitive's
** triangles (consecutive in the mesh) split where the reflector
** changes.  0 when out of memory. */
int cube_groups(tess_mesh *m);

/* The slopes of face view v's pixels and one texel more: a point of
** camera-space x < -sl[0] z, x > sl[1] z, y < -sl[2] z or y > sl[3] z
** (z > 0) projects a texel or more beyond the left, right, top or
** bottom edge. */
void cube_slopes(const rast_view *v, fx sl[4]);
/* Is the sphere (c, r) wholly outside face view v (a cube face: v->face
** >= 0; sl its cube_slopes): behind its near plane or beyond one of its
** slopes?  Then rast_tri emits no span for any triangle in it (clipped
** at the near plane or not, a triangle inside the sphere projects a
** texel or more outside the pixels, and spans cover pixel centres
** only), so skipping it is exact.  0 when unsure (a view not a cube
** face, r or a coordinate 2^10 or more). */
int cube_sphere_out(const rast_view *v, const fx sl[4], v3 c, fx r);

/* Does the sphere (c, r), wholly in front of face view v's near plane,
** cover no pixel centre (its projection's extent in x or in y between
** two centres, with 1/16 texel and the rounding to spare)?  Then no triangle in it gets a
** span.  0 when unsure. */
int cube_sphere_dark(const rast_view *v, v3 c, fx r);

/* cube_scan (cull 0) over runs: reflector refl's runs (refl >= 0),
** every run (refl -1), or every run but reflector r's (refl
** CUBE_ALL_BUT(r)), in mesh order, each run skipped whole when its
** sphere lies outside view v's pixels, face f of a cube, or between its
** pixel centres (cube_sphere_out, cube_sphere_dark); so the
** same spans reach fn in the same order as cube_scan's.  oc: NULL or a
** cube_oc table (as cube_scan's).  A mesh without runs (m->grp NULL):
** cube_scan itself. */
#define CUBE_ALL_BUT(r) (-2 - (r))
unsigned long cube_scan_runs(rast_view *v, const zb_u32 *oc, int f,
                             const tess_mesh *m, int refl, cube_take_fn take,
                             rast_span_fn fn, void *ctx, const int *stop);

#endif
