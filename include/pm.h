/*
** pm.h -- flat mirrors, exactly (pm_*): issue 13.
**
** A planar reflector is every mirror triangle (Ks > 0) that lies in one
** plane: a polygon, a pp mesh whose facets share it, an SPD floor built
** of several polygons (all the mirror primitives in a plane are one
** reflector: the mirrored scene depends only on the plane, and each pixel
** and each window point keeps its own triangle's Ks).  It needs no
** environment map:
**   - the eye: the scene reflected in the plane is scan-converted with the
**     real camera into a depth buffer of the reflector's own pixels (its
**     screen window; pixels of other surfaces are masked out), keeping
**     only fragments farther than the mirror along the eye ray (their
**     true point lies in front of the plane).  Each pixel becomes a
**     rnd_mirror record (H the true, unreflected point), shaded exactly as
**     a point the eye sees directly (rnd.c light_mirrors, shade_mirrors).
**   - the light: light L mirrored in the plane is a point light L' of
**     intensity Ks I whose light passes only through the mirror, as
**     through a window.  P in front of the plane is lit when the segment
**     L'P meets the plane at W inside one of the reflector's triangles
**     (exact edge test), W is lit by L (L's shadow cube) and nothing lies
**     between W and P (a cube shadow buffer at L' of the scene clipped to
**     the front half-space, built face by face when a test needs it).
**     The irradiance is then Ks I cos / |P - L'|^2: A(d) = 1.
** Curved reflectors keep their environment maps (zem.c, lp.c);
** quality planar=zem sends the planar ones there too.
*/
#ifndef PM_H
#define PM_H

#include "rnd.h"
#include "shd.h"

typedef struct pm_tri2 {   /* a reflector triangle in the plane's 2D frame */
  fx u[3], v[3];           /* vertices: the plane's two kept axes          */
  fx bb[4];                /* bounds: u min, u max, v min, v max            */
  int tri;                 /* mesh triangle                                 */
} pm_tri2;

typedef struct pm_group {
  v3 n;                    /* unit plane normal                              */
  fx d;                    /* plane n . p = d                                */
  int ax;                  /* axis dropped for the 2D frame (largest |n|)    */
  int line;                /* scene line of its first primitive              */
  int nprims;              /* mirror primitives in it                        */
  int t0, nt;              /* its triangles: pm_set.t2[t0 .. t0 + nt)         */
  fx bb[4];                /* 2D bounds of them all                          */
  int x0, y0, x1, y1;      /* screen window of its pixels (x1, y1 past)       */
  /* the light in force (pm_light) */
  int on;                  /* this light reaches the mirror's front          */
  v3 Lv;                   /* the virtual light                              */
  fx a;                    /* n . Lv - d                                     */
  v3 fr[4];                /* unit normals of the window's frustum from Lv   */
  shd_cube vc;             /* shadow cube at Lv: the front half-space        */
  /* statistics */
  unsigned long pixels, misses, drawn;        /* eye: pixels, background, */
                                              /* reflected triangles drawn */
  unsigned long vfaces, vwrites, tests, lit;  /* light: virtual faces built, */
                                              /* texel writes, window tests, lit */
  unsigned long vexact, vblocked;             /* exact edge tests, in shadow */
  unsigned long us_eye, us_light;
  int oom;
} pm_group;

typedef struct pm_set {
  int ng;
  pm_group *g;
  pm_tri2 *t2;             /* every group's triangles                        */
  int *refl_group;         /* per reflector: its group, -1 curved (map path)  */
  const scn_light *L;      /* the light in force                             */
  shd_cube *sc;            /* its shadow cube, NULL: no shadows               */
  int any_on;              /* some group is on for this light                */
} pm_set;

/* Finds the planar reflectors (quality planar=exact) and marks their maps
** (zem_map.planar): no map is built for them.  r->pm stays NULL when
** there are none.  0 on out of memory. */
int pm_plan(rnd_ctx *r);
/* Mirror pixels of every planar reflector: appends their rnd_mirror
** records to r->mir (allocated for every mirror pixel).  0 on out of
** memory. */
int pm_eye(rnd_ctx *r, const v3 *col, const v3 *row);
/* Light L (sc: its shadow cube, NULL: no shadows) for the pixels shaded
** next: sets up each reflector's virtual light. */
void pm_light(rnd_ctx *r, const scn_light *L, shd_cube *sc);
/* Adds the irradiance of every virtual light of the light in force at P
** (on triangle tri; unit normal n, towards the side being lit) into E[3];
** 1 if any. */
int pm_irr(rnd_ctx *r, const v3 *P, int tri, const v3 *n, fx *E);
/* After the light's shading: frees its virtual shadow cubes.  0 if one
** could not be built (out of memory). */
int pm_light_end(rnd_ctx *r);
/* --stats: one line per planar reflector (fmt_err). */
void pm_report(const rnd_ctx *r);
void pm_free(rnd_ctx *r);

#endif
