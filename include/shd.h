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

struct rcv_buf;

typedef struct shd_cube {
  const tess_mesh *m;        /* what casts shadows                    */
  int **adj;                 /* where m's shd_adjacency is kept (built by
                                the first walk of the exact test; its
                                owner frees it); NULL: no walks       */
  struct rcv_buf *rcv;       /* the light pass deposits into the eye's
                                pixels there too (rcv.h); NULL: not   */
  int oom;                   /* a face could not be built             */
  v3 pos;                    /* light position                        */
  int n;                     /* face size                             */
  fx near;                   /* near plane of the faces               */
  fx lim_lo, lim_hi, lim_1;  /* q z limits: nearer than P at all, by
                                the bias at tn = 8, and at tn = 1     */
  unsigned short *depth[6];  /* n*n codes per face; NULL: not built  */
  int ids_unique;            /* the mesh has at most 2^16 triangles   */
  unsigned short *tri[6];    /* n*n: the triangle each code is of, mod 2^16 */
  zb_u32 *oc;                /* per mesh vertex rast_cube_oc; NULL: not yet */
  rast_view face[6];
  unsigned long written;     /* texel writes (statistics)             */
  unsigned long exact, blocked;  /* exact tests, of them in shadow     */
} shd_cube;

/* Sets up the cube; faces are built on first use (shd_face), so a face
** that sees nothing the camera or a mirror needs costs nothing. */
void shd_init(shd_cube *c, const tess_mesh *m, v3 pos, int n, fx near);
/* Builds face f if it is not built yet; 0 on out of memory (c->oom). */
int shd_face(shd_cube *c, int f);
/* Allocates face f's codes (cleared) and triangles for a caller that
** scans it itself (pm.c) and sets dc up for shd_span; 0 on out of memory
** (c->oom). */
struct shd_depth;
int shd_face_alloc(shd_cube *c, int f, struct shd_depth *dc);
void shd_free(shd_cube *c);
/* The edge neighbours of m's triangles for the exact test's walks (the
** triangles at each vertex; each neighbour found when first asked):
** plat_free it.  NULL on out of memory. */
int *shd_adjacency(const tess_mesh *m);
/* The neighbour of triangle t across its edge e (vertices v[e], v[e + 1]:
** another triangle that has both), -1 if none; adj from shd_adjacency
** (each neighbour found when first asked, and kept there). */
int shd_neighbour(const tess_mesh *m, int *adj, int t, int e);
/* 1 when P (on triangle tri, -1: none; cos = n.l of its unit normal n
** towards the light, n NULL: the facet's) is lit by the light at c->pos,
** the segment to it ending at *end (NULL: the light).  Out of memory for
** its face: counts as lit and sets c->oom. */
int shd_lit(shd_cube *c, const v3 *P, fx cosi, int tri, const v3 *n,
            const v3 *end);
/* shd_lit's slow path, where a texel around P holds something nearer
** (external so that it is not inlined into shd_lit's fast path). */
int shd_lit_edge(shd_cube *c, int f, fx u, fx v, const v3 *P, zb_i32 z,
                 fx cosi, int tri, const v3 *n, const v3 *end, unsigned lo);
/* The exact test ignores surfaces within this of P (no acne). */
#define SHD_EPS (FX_ONE / 256)
/* Depth span of a face (rast_span_fn; ctx a shd_depth: the face's codes,
** its side, and a count of texel writes): a texel keeps the nearest code.
** pm.c's virtual lights build their faces with it too. */
typedef struct shd_depth {
  unsigned short *buf, *tri; int n; unsigned long w;
} shd_depth;
void shd_span(const rast_poly *p, int y, int x0, int x1);
/* The 16-bit depth code of q (2.30) and back (the code's lower bound). */
unsigned shd_encode(zb_i32 q);
zb_i32 shd_decode(unsigned code);

#endif
