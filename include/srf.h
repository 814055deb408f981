/*
** srf.h -- mirror surfaces: which mirror triangles form one reflector
** (srf_*), issue 16 item 1.
**
** A reflector is a surface, not a primitive: the triangles of one
** primitive are one reflector, and mirror polygons and pp meshes that
** share an edge (the same two positions, to the bit), have one material
** and the same normals along it (vertex normals within SRF_COS of each
** other at both ends: the surface is smooth there, or flat) join it.  So
** a sphere tessellated into 48 pp patches is one reflector with one
** environment map, whose map leaves the whole sphere out; a crease (a
** cube's edge) or a change of material splits.  Reflectors are numbered
** in the order of their first triangle: a scene whose every mirror is one
** primitive keeps the numbering of one reflector per primitive.
**
** The shape operator of a joined surface: each pp patch's vertices hold
** the estimate of their own triangles (tess.c patch_curvature, from the
** vertex normals and positions); at each position of the surface srf_group
** averages the estimates of every vertex there, so K is continuous across
** the patches' seams (a tessellated sphere of radius R gets K = -1/R
** across its tangent plane, not a per-facet value that jumps); then the
** corners that are the same vertex to the bit share one index, so the
** surface is one mesh across its seams (shd.c's edge walks).
*/
#ifndef SRF_H
#define SRF_H

#include "tess.h"

/* cos 20 degrees: vertex normals closer than this at both ends of a
** shared edge make the edge smooth */
#define SRF_COS ((fx)61584L)

/* Sets TT_MIRROR, refl of every mirror triangle, m->nrefl, m->refl_prim
** (allocated here) and m->refl_nprims (primitives per reflector, in the
** same block); averages the shape operator over joined surfaces.  0 on
** out of memory. */
int srf_group(const scn_scene *s, tess_mesh *m);

#endif
