/*
** rast.h -- scan conversion (rast_*).
**
** Conventions (the same for the camera, the shadow-buffer faces and the
** environment-map faces):
**   camera space: x right, y down, z forward (right-handed), eye at 0;
**   screen: pixel (i, j) covers [i, i+1) x [j, j+1), centre (i+.5, j+.5),
**   (0, 0) top-left; x_s = cx + f x / z, y_s = cy + f y / z.
**   Vertices are snapped to 28.4 subpixel units (1/16 pixel).
**   Fill rule: top-left.  A pixel belongs to a triangle when its centre is
**   strictly inside, or on a left edge, or on a horizontal top edge; so
**   triangles sharing an edge never both cover a pixel and leave no gap.
** Depth: q = near / z in 2.30 (1 at the near plane, smaller is farther).
** For a plane n.p = dc (camera space), 1/z = (n . dir) / dc with
** dir = ((x_s-cx)/f, (y_s-cy)/f, 1), linear in the screen: L(i,j) =
** L00 + i*Lx + j*Ly exactly in 6.26 integers (rounded once per triangle),
** and q = L * kdm / 2^ksh (one 32x32 multiply a pixel).
*/
#ifndef RAST_H
#define RAST_H

#include "vec.h"

typedef struct rast_view {
  v3 eye, right, down, fwd;   /* world; unit, right-handed                 */
  fx f;                       /* focal length in pixels (16.16)            */
  fx cx, cy;                  /* principal point in pixels (16.16)         */
  int w, h;                   /* pixels                                    */
  fx near;                    /* near plane distance (16.16, > 0)          */
  int face;                   /* cube face 0..5 (axis-aligned frame), -1   */
  fx ga[4];                   /* guard-band clip slopes: left right top bottom */
  unsigned long ntris;        /* statistics: triangles given,               */
  unsigned long nspans;       /*   spans emitted,                           */
  unsigned long nedgeon;      /*   triangles skipped as edge-on to the eye  */
} rast_view;

typedef struct rast_poly {    /* what a span function gets per triangle    */
  zb_i32 L00, Lx, Ly;         /* 6.26: n . dir at pixel centres            */
  zb_i32 kdm;                 /* near / dc scaled by 2^kt                  */
  int ksh;                    /* q30 = L * kdm >> ksh                      */
  int steep;                  /* dq does not fit: spans of one pixel       */
  zb_i32 dq;                  /* q step a pixel along x (rounded): spans
                                 start exact and add dq, error <= 1 unit
                                 of 2^-30 a pixel                          */
  fx dc;                      /* plane offset in camera space (16.16)      */
  int tri;                    /* the caller's triangle id                  */
  void *ctx;                  /* the caller's state                        */
} rast_poly;

/* Called once per span: pixels x0 <= x < x1 of row y, x0 < x1. */
typedef void (*rast_span_fn)(const rast_poly *p, int y, int x0, int x1);

/* A view from eye along fwd with the given down vector hint; fov: full
** vertical angle in degrees; 0 if the view cannot be set up. */
int rast_setup(rast_view *v, v3 eye, v3 fwd, v3 up, fx fovdeg, int w, int h,
               fx near);
/* One of the 6 faces of a cube map at eye: face 0..5 = +x -x +y -y +z -z,
** 90 degrees, n x n texels. */
void rast_cube_face(rast_view *v, v3 eye, int face, int n, fx near);
/* Cube face and face-camera coordinates of direction d (from the cube's
** centre): returns the face; *cam = d in that face's camera space. */
int rast_cube_dir(v3 d, v3 *cam);
/* Direction d in the camera space of cube face 'face'. */
v3 rast_face_vec(int face, v3 d);
/* Direction (face-axis component 1) from a cube face's eye through the
** point (x2/2, y2/2) of the face, in pixels: fwd + right (x2 - n)/n +
** down (y2 - n)/n.  x2 = 2i + 1 is pixel i's centre. */
v3 rast_cube_ray(const rast_view *v, int x2, int y2);
/* Texel coordinates (16.16, texel i spans [i, i+1)) on cube face view w
** of cam, a point in that face's camera space with cam.z > 0:
** cx + f x / z, cy + f y / z. */
void rast_cube_uv(const rast_view *w, v3 cam, fx *u, fx *v);
/* Camera-space coordinates of world point p. */
v3 rast_to_cam(const rast_view *v, v3 p);
/* Outcodes of world point p in the six faces of a cube (rast_cube_face
** views; face f in bits 5f..5f+4).  A triangle whose three vertices share
** a bit of face f draws nothing there: rast_tri rejects it by the same
** test.  Callers that scan every triangle into several faces look the
** codes up once per vertex instead (RAST_OC_OUT). */
zb_u32 rast_cube_oc(const rast_view face[6], v3 p);
#define RAST_OC_OUT(a, b, c, f) ((((a) & (b) & (c)) >> (5 * (f))) & 31U)
/* A vertex as rast_tri sees it in view v: its outcode and, in front of
** the near plane, its snapped screen position (28.4) and whether that
** lies in the guard band.  rast_pv_none(v, a, b, c) is 1 only when
** rast_tri(v, ...) of the triangle of those three vertices would emit
** no span (whatever its plane, cull or steepness): its vertices share an
** outcode bit, or the unclipped triangle's bounding box holds no pixel
** centre.  Callers whose triangles share vertices and are mostly smaller
** than a pixel (the environment maps' faces) set a vertex once
** and skip most triangles for a few compares. */
typedef struct rast_pv { zb_i32 X, Y; int oc, in; } rast_pv;
void rast_pv_set(const rast_view *v, v3 p, rast_pv *o);
int rast_pv_none(const rast_view *v, const rast_pv *a, const rast_pv *b,
                 const rast_pv *c);
/* Scan-converts the world triangle (a, b, c) with world plane n.p = d.
** cull: skip it when the eye is on the back side of n.  Returns the number
** of spans emitted (0 when culled or clipped away). */
int rast_tri(rast_view *v, v3 a, v3 b, v3 c, v3 n, fx d, int cull,
             rast_span_fn fn, int tri, void *ctx);
/* rast_tri of the triangle whose vertices a, b, c are pa, pb, pc
** (rast_pv_set in view v): the same spans, the projections not made
** again. */
int rast_tri_pv(rast_view *v, const rast_pv *pa, const rast_pv *pb,
                const rast_pv *pc, v3 a, v3 b, v3 c, v3 n, fx d, int cull,
                rast_span_fn fn, int tri, void *ctx);
/* The scan conversion itself: the screen triangle X, Y in 28.4 units
** (any order), spans clipped to the view. */
int rast_scan(rast_view *v, const rast_poly *p, const zb_i32 *X,
              const zb_i32 *Y, rast_span_fn fn);
/* q (2.30) of the triangle at pixel (x, y), clamped to [0, RAST_QMAX]
** without counting: a pixel centre with q outside lies beyond the
** triangle's true extent (in front of the near plane or past the plane's
** horizon) and is covered only because vertices are snapped to 1/16 pixel
** or clipped with rounding.  A span function that adds dq from there
** (pixels x0 < x < x1) stays within [-RAST_QSLACK, RAST_QMAX + RAST_QSLACK]
** (rast_tri draws a triangle whose snapped vertices lie farther out pixel
** by pixel): no wrap. */
#define RAST_QMAX ((zb_i32)1 << 30)
#define RAST_QSLACK ((zb_i32)1 << 29)
zb_i32 rast_q(const rast_poly *p, int x, int y);
/* The one idiom of a span function for "never step past the last pixel"
** (the guarantee above is for pixels x0 < x < x1 only; x0 < x1):
**   for (x = x0, q = rast_q(p, x0, y);; q += p->dq) {
**     ... pixel x (no continue) ...
**     if (++x >= x1) break;
**   }
** one compare a pixel, the loop's own (a "q += x < x1 ? dq : 0" in the
** for's step is a second: 1% to 4% more i386 instructions). */

#endif
