/*
** pch.h -- pp patches as curved surfaces (pch_*), issue 16: a tessellated
** mirror as accurate as the curved one it stands for.
**
** A pp patch gives points and unit normals at its vertices; its facets
** are chords of the surface those normals describe, up to an eighth of
** the radius inside it for SPD's 48-patch spheres: wrong silhouettes,
** shadows and mirror points.  tess.c cuts the triangles of a curved
** patch into parts (each edge as seg_patch_edge says, so that the two
** triangles sharing an edge meet at its points) whose vertices are
** pch_point's: the flat point p at barycentrics w of the triangle moved
** along its interpolated unit normal n (the normal tess_interp gives
** there) by
**     h = sum_k w_k h_k,   h_k = (p_k - p).(n + n_k) / (1 + n.n_k),
** the distance along n to the circle through vertex p_k that has normal
** n_k at p_k and n at the point (a chord of a circle is perpendicular to
** the mean of its end normals).  On a sphere or a cylinder whose vertices
** and normals are exact every h_k is the distance from p to the surface
** along n (a sphere: p = C + R |m| n, m = sum w_k n_k, and h_k = R (1 -
** |m|) for each k), so the points are on it and n is its normal there;
** on other smooth surfaces the error is of fourth order in the edge's
** turn.  Each vertex depends only on the vertices of nonzero weight,
** taken in pch_before order: a point of an edge is the same, to the bit,
** from either triangle (srf.c welds the seams).
*/
#ifndef PCH_H
#define PCH_H

#include "tess.h"

/* Does vertex a come before vertex b (positions, then normals)? */
int pch_before(const tess_vert *a, const tess_vert *b);
/* The point *p and unit normal *n of the curved patch's triangle (vertices
** V[v[k]]) at barycentrics w[k] / L (w[k] >= 0, summing to L >= 1). */
void pch_point(const tess_vert *V, const int *v, const int *w, int L, v3 *p, v3 *n);
/* The parts of the edge from V[a] to V[b] (seg_patch_edge with its ends in
** pch_before order), at most cap. */
int pch_parts(const tess_vert *V, const seg_opts *o, int a, int b, int cap);

#endif
