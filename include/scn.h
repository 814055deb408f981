/*
** scn.h -- the scene: NFF plus zbem's statements (scn_* in scn.c).
**
** Loading rescales the scene into the canonical box: every length read is
** multiplied by 2^-geo_log2 (exactly, before rounding to 16.16) so that
** the largest coordinate is at most 32 units, and every radiometric
** quantity (light intensity, irradiance, radiance) is stored in units of
** 2^rad_log2 (real = internal * 2^rad_log2).  A light intensity I in W/sr
** at world scale becomes I * 2^-(2*geo_log2) * 2^-rad_log2 internally, so
** a scene scaled by s with intensities scaled by s^2 renders the same.
** rad_log2 is the finer of: the irradiance each light gives at the view's
** 'at' (pi c for NFF lights, I / D^2 for 'light'), the background and the
** ambient at most 2^SCN_E_LOG2 internal units; or every intensity at most
** 16 (which near a light is the finer); never an intensity above
** 2^SCN_I_LOG2.  The light the picture is made of then keeps 16 +
** SCN_E_LOG2 bits or more below its typical value at any scene scale (I
** <= 16 alone: 16 - log2 (D^2 / 16), 7 bits on gears_s1), and caustic
** foci and curved mirrors' deposited flux (zem.h: E zeta^2 / |n.d| an
** entry) 2^(15 - SCN_E_LOG2) of headroom (2^0 instead of 2^-2: inside_cam
** overflows at -q zem=256).
*/
#ifndef SCN_H
#define SCN_H

#include "vec.h"

#define SCN_E_LOG2 (-2)         /* rad_log2: E at 'at' at most 2^this ...  */
#define SCN_I_LOG2 14           /* ... and I never above 2^this           */

enum { SCN_SPHERE, SCN_CONE, SCN_POLY, SCN_PATCH, SCN_DISH, SCN_CAP };

enum {                          /* effect bits of 'effects' / --effects */
  SCN_FX_SHADOWS = 1, SCN_FX_CAUSTICS = 2, SCN_FX_REFLECTIONS = 4,
  SCN_FX_HIGHLIGHTS = 8, SCN_FX_ALL = 15
};

/* Shine at or above this: no Phong highlight (NFF's convention). */
#define SCN_NO_SHINE FX_INT(10000)

typedef struct scn_mat {
  fx kd[3];            /* diffuse albedo Kd*(r,g,b), 16.16 in [0,1]        */
  fx ks;               /* mirror reflectance, 16.16 in [0,1]; > 0: mirror */
  fx shine;            /* Phong exponent (16.16); >= SCN_NO_SHINE: none   */
  fx col[3];           /* the raw colour (r,g,b) of the 'f' statement      */
  int line;            /* source line of its 'f'                          */
} scn_mat;

typedef struct scn_light {
  v3 pos;              /* canonical position                              */
  fx I[3];             /* radiant intensity, internal units (see above)   */
  int line;
} scn_light;

typedef struct scn_prim {
  int kind;            /* SCN_*                                           */
  int mat;             /* index into mats                                 */
  int line;            /* source line of the statement                    */
  v3 a, b;             /* sphere: centre a; cone: base a, apex b;
                          dish, cap: vertex a, unit axis b                 */
  fx ra, rb;           /* sphere: ra radius (<0: inside); cone: radii;
                          dish: ra focal length, rb rim radius;
                          cap: ra signed sphere radius R, rb rim radius    */
  int v0, nv;          /* poly, patch: first vertex in verts[], count     */
} scn_prim;

typedef struct scn_vert {
  v3 p;                /* canonical position                              */
  v3 n;                /* unit normal (patches only; zero for polygons)   */
} scn_vert;

typedef struct scn_quality {
  int shadow;          /* shadow-buffer face size                         */
  int zem;             /* environment-map face size                       */
  int tess;            /* segments around curved primitives; 0: adaptive  */
  fx tesserr;          /* adaptive: facet normals' largest angle, degrees  */
  int curv;            /* 1: interpolated curvature, 0: per facet         */
  int palette;         /* 0: fixed ramps (colormap), 1: median cut        */
  int dither;          /* 1: ordered dithering (median-cut palette)       */
  int filter;          /* final-pass filter radius for reflected light    */
  int lpstep;          /* light pass: finest block side (lpadapt), else
                          samples every lpstep-th shadow texel             */
  int lpadapt;         /* 1: light-pass blocks refined to the beam (lp.h) */
  int planar;          /* 1: flat mirrors exact (pm.c), 0: by their map   */
  int shade;           /* 1: direct light interpolated inside 4 x 4 pixel
                          blocks where proven safe (shade.h), 0: exact at
                          every pixel                                     */
  int mirgrid;         /* 1: curved mirrors' pixels on a 4x4 grid (mir.h) */
  int mirtrace;        /* 1: a mirror's pixels traced on the mesh where
                          that is cheaper than its map (mir.h), 0: maps */
  int recv;            /* 1: reflected light of the pixels the eye sees
                          deposited at their resolution (rcv.h), 0: from
                          the maps                                        */
  int aa;              /* the eye's view at aa x aa samples a pixel, box-
                          filtered in linear radiance (1: pixel centres)  */
  fx err;              /* error target (-q err=P, tgt.h), 16.16; 0: none   */
  unsigned long mem;   /* memory budget, bytes ('memory', mem=SIZE; rnd.h); */
                       /* 0: not given                                    */
} scn_quality;

typedef struct scn_scene {
  /* view */
  v3 from, at, up;     /* canonical; up unit, not yet orthogonal to view  */
  fx angle;            /* full vertical field of view, degrees            */
  fx hither;           /* near plane, canonical                          */
  int resx, resy;      /* default image size                             */
  int angle_line, res_line;  /* source lines of 'angle', 'resolution'; 0 */
  fx bg[3];            /* background radiance, internal units             */
  fx ambient[3];       /* ambient irradiance, internal units              */
  fx exposure;         /* display multiplier (16.16)                      */
  int effects;         /* SCN_FX_* asked for                              */
  int effects_given;   /* 1 when an 'effects' statement was read          */
  scn_quality q;       /* quality defaults from 'quality'                 */
  int geo_log2;        /* canonical = world * 2^-geo_log2                 */
  int rad_log2;        /* real radiometric = internal * 2^rad_log2        */
  int ntransparent;    /* surfaces with T > 0 (treated as opaque)         */
  int t_line;          /* source line of the first of them; 0: none        */
  int q_line;          /* source line of the last 'quality'; 0: none       */
  int oom;             /* a failed load ran out of memory (not bad input) */

  scn_mat *mats;   int nmats;
  scn_light *lights; int nlights;
  scn_prim *prims; int nprims;
  scn_vert *verts; int nverts;
} scn_scene;

/* Loads a scene file.  On failure returns 0 and writes into err (size n)
** "FILE:LINE: message near 'TOKEN'".  The scene must be freed with
** scn_free even after a failure. */
int scn_load(scn_scene *s, const char *path, char *err, int n);
/* Same, from a buffer in memory (name is used in messages). */
int scn_parse(scn_scene *s, const char *name, const char *text, long len,
              char *err, int n);
void scn_free(scn_scene *s);
/* The quality knobs and effect words: knob.h. */

#endif
