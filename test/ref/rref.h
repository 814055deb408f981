/*
** rref.h -- the double-precision reference of zbem (test and bench only,
** C99 + libm; never linked into zbem).  Shared by zref (the exact answer),
** ltrace (the light-tracing baseline) and their tests.
**
**   rref_load    reads a scene: NFF + zbem statements, same meanings as
**                doc/SCENES.txt (no fixed point, no rescaling).
**   rref_hit     nearest ray hit (eye rays cull the invisible side of the
**                one-sided 's' and 'c'; light rays are blocked by both).
**   rref_caustic every specular path light -> analytic mirror -> point
**                (law of reflection, Newton from many seeds, deduped) and
**                E(P) of doc/DESIGN.txt section 4 summed over them.
**   rref_render  the image: direct light with exact shadows, ambient,
**                reflected light, mirrors by exact reflection.
**
** Conventions.  Pixel (0,0) is the top-left; (at-from) x up points right;
** 'angle' is the full vertical field of view edge to edge; pixel centres
** at +0.5.  'light' is radiant intensity I (W/sr) per channel; NFF
** 'l x y z [r g b]' has I = pi * c * D^2, D = |light - at|, c = its colour
** or 1/(2 sqrt(N)) grey for N NFF lights (so a surface at 'at' facing the
** light has radiance c * albedo).  Diffuse radiance = albedo/pi * E.
*/
#ifndef RREF_H
#define RREF_H

#include <math.h>
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

typedef struct { double x, y, z; } d3;

static inline d3 d3v(double x, double y, double z) { d3 r = {x, y, z}; return r; }
static inline d3 d3add(d3 a, d3 b) { return d3v(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline d3 d3sub(d3 a, d3 b) { return d3v(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline d3 d3mul(d3 a, double s) { return d3v(a.x * s, a.y * s, a.z * s); }
static inline d3 d3mad(d3 a, d3 b, double s) { return d3v(a.x + b.x * s, a.y + b.y * s, a.z + b.z * s); }
static inline double d3dot(d3 a, d3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline d3 d3cross(d3 a, d3 b) {
  return d3v(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static inline double d3len(d3 a) { return sqrt(d3dot(a, a)); }
static inline d3 d3unit(d3 a) { double l = d3len(a); return l > 0 ? d3mul(a, 1.0 / l) : a; }
/* A unit vector perpendicular to unit n. */
static inline d3 d3perp(d3 n) {
  d3 a = fabs(n.x) < 0.6 ? d3v(1, 0, 0) : (fabs(n.y) < 0.6 ? d3v(0, 1, 0) : d3v(0, 0, 1));
  return d3unit(d3cross(n, a));
}

enum { R_SPHERE, R_CONE, R_POLY, R_PATCH, R_DISH, R_CAP };

typedef struct {
  double kd[3];      /* diffuse albedo Kd*(r,g,b) */
  double ks;         /* mirror reflectance (grey); > 0: reflector */
} rmat;

typedef struct {
  int kind, mat, line;
  /* sphere: c, r (r < 0: inside).  cone: base c radius r0, apex p radius r1
     (both negative: inside).  dish: vertex c, axis a, focal f, rim rim.
     cap: vertex c, axis a, signed radius R, rim rim.  poly/patch: verts. */
  d3 c, p, a;
  double r, r0, r1, f, R, rim;
  int inside;        /* sphere/cone: only the inside exists for eye rays */
  int v0, nv;        /* poly, patch: first vertex, count */
  /* derived */
  d3 e1, e2;         /* frame perpendicular to the axis (cone, dish, cap) */
  double len;        /* cone: axis length */
  d3 n;              /* poly: unit plane normal (counter-clockwise front) */
  int ax;            /* poly: dominant axis of n, for the 2D inside test */
  d3 bc; double br;  /* bounding sphere */
} rprim;

typedef struct {
  d3 from, at, up;
  double angle, hither;
  int w, h;
  double bg[3], ambient[3], exposure;
  int nlights, nnff;
  d3 lpos[64];
  double lI[64][3];
  int lnff[64];                  /* 1: NFF 'l' (intensity set after load) */
  double lcol[64][3]; int lhascol[64];
  rmat *mats; int nmats;
  rprim *prims; int nprims;
  d3 *verts, *vnorm; int nverts;
  double scale;                  /* scene size, for epsilons */
} rscene;

/* 1 on success; on failure 0 and "FILE:LINE: message near 'tok'" in err. */
int rref_load(rscene *s, const char *path, char *err, int n);
void rref_free(rscene *s);

typedef struct {
  double t;
  int prim;
  d3 p, ng;          /* point, geometric normal (canonical side) */
} rhit;

/* Nearest hit of o + t d, tmin < t < tmax.  eye: 1 culls the side of a
** one-sided 's'/'c' that does not exist; skip: primitive to ignore (-1). */
int rref_hit(const rscene *s, d3 o, d3 d, double tmin, double tmax, int eye,
             int skip, rhit *h);
/* 1 when the open segment a..b is unobstructed. */
int rref_clear(const rscene *s, d3 a, d3 b);

/* Reflecting-side unit normal of mirror prim k at its point w (for a
** polygon: the side facing toward point q).  0 when w is not a reflecting
** point seen from q (back face of a dish/cap/one-sided prim). */
int rref_mnormal(const rscene *s, int k, d3 w, d3 q, d3 *n);
/* Shape operator (3x3, world, tangent) of mirror k at w, positive where
** concave towards the reflecting side. */
void rref_shape(const rscene *s, int k, d3 w, double S[3][3]);
/* Irradiance factor of one specular path L -> w -> P on mirror k (unit
** reflecting normal n), receiver normal m: rho*I/d1^2*max(0,-r.m)/|A(d)|
** with rho*I = 1. */
double rref_path_E(const rscene *s, int k, d3 L, d3 w, d3 n, d3 P, d3 m);

typedef struct {
  int nseed;         /* seeds per mirror: nseed x nseed grid (default 8) */
  int maxpath;       /* paths kept per (light, mirror, point) */
} ropts;

/* Reflected irradiance E (per channel, added into E[3]) at point P with
** unit normal m (the side that is seen), from every light via every
** mirror, excluding mirror 'self' when it is the receiver's own surface
** at P.  Returns the number of specular paths found. */
int rref_caustic(const rscene *s, const ropts *o, d3 P, d3 m, int self,
                 double E[3]);
/* All specular points on mirror k for light L and point P (both sides
** tested for visibility only when vis): up to max points into w[], their
** reflecting normals into n[].  Returns the count. */
int rref_specular(const rscene *s, const ropts *o, int k, d3 L, d3 P,
                  int vis, d3 *w, d3 *n, int max);

/* Camera ray through pixel centre (i + 0.5, j + 0.5), j from the top. */
void rref_camray(const rscene *s, int w, int h, double px, double py,
                 d3 *o, d3 *d);

typedef struct {
  int w, h;
  float *rgb;        /* total radiance */
  float *dir;        /* direct (incl. ambient) part of non-mirror pixels */
  float *refl;       /* reflected-light (caustic) part of non-mirror pixels */
  float *mask;       /* R caustic region, G direct region, B mirror pixels */
  int *prim;         /* primary-hit primitive, -1 background */
} rimage;

/* Caustic irradiance at a shaded point, callback so ltrace can swap in its
** photon-map estimate.  Adds into E[3]. */
typedef void (*rref_reflfn)(void *ctx, const rscene *s, d3 P, d3 m, int prim,
                            double E[3]);
typedef struct {
  int bounces;       /* mirror bounces shown for eye rays (default 1) */
  int aa;            /* aa x aa samples per pixel (default 1) */
  rref_reflfn refl; void *ctx;
  int verbose;
} rrender;

int rref_render(const rscene *s, const rrender *r, int w, int h, rimage *im);
/* One pixel (i, j) of a w x h image: the box filter of aa x aa samples on
** a regular grid at the centres of its aa x aa sub-squares (aa 1: the
** pixel centre).  mirror: some sample showed a mirror; prim: the
** primary primitive of every sample, -1 background, -3 mixed. */
void rref_pixel(const rscene *s, const rrender *r, int w, int h, int i, int j,
                int aa, double rgb[3], double dir[3], double refl[3], int *mirror,
                int *prim);

/* Reflected-light part of the pixels flagged in sel (w x h, row 0 at the
** top) in flux form (rflux.c): M x M rays per light and mirror, binned
** where they land seen by the eye; refl[3 * (y w + x) + c] (zeroed first)
** converges to the pixel's box filter of the reflected part rref_pixel
** samples (kd/pi E of rref_caustic), like 1/M, caustics included. */
void rref_flux(const rscene *s, int w, int h, int M, const unsigned char *sel,
               double *refl);

/* The command line zref and ltrace share (rscene.c): outputs, size,
** exposure, masks, and the -aa -b -v of rr. */
typedef struct rtool {
  const char *out, *pre, *prev, *scene;
  int w, h, erode;            /* w, h <= 0: the scene's resolution */
  double expo;                /* < 0: the scene's exposure         */
} rtool;
void rtool_init(rtool *t, const char *out);
/* argv[*i] (with its value): 1 if it was a shared option (-o -c -p -r -aa
** -b -e -noerode -v) or the scene, *i moved past it; 0 if it is none of
** them; -1 if it is malformed or a second scene. */
int rtool_arg(rtool *t, rrender *rr, int argc, char **argv, int *i);
double rtool_now(void);        /* monotonic seconds */
void rref_image_free(rimage *im);
/* Region masks from the components (see rref.c for the thresholds). */
void rref_masks(rimage *im, int erode);
/* The default reflfn: exact caustics by rref_caustic (ctx = ropts *). */
void rref_refl_exact(void *ctx, const rscene *s, d3 P, d3 m, int prim,
                     double E[3]);

#endif
