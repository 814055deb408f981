/*
** test_mirror.c -- the reflected-light tests of issue 3 item 7, end to end
** through ./zbem (C99 + libm; run from the repository root, after make
** zbem; argv[1] may name another zbem).
**
**  flat-mirror      scenes/flat.nff: the floor's reflected irradiance
**                   (radiance with --effects all minus radiance without
**                   caustics, from --raw PFM, times pi / albedo) against the
**                   mirror-image light (4,0,2): Ks I cos / d^2.  Samples:
**                   every floor pixel whose line to the image light passes
**                   through the mirror and whose whole neighbourhood of
**                   +-2 environment-map texels (seen from the map's centre,
**                   the mirror's bounding-box centre) is inside the lit
**                   wedge, out of the ball's reflected shadow and on one
**                   cube face (no seam).  Pass: median |err| <= 1% and
**                   |mean err| <= 1%, at least 300 samples.
**  mirror-image     flat.nff: the mirror pixels show Ks times the exact
**                   radiance (direct + mirror-image light, ball shadows
**                   ray-cast) of the floor point the reflected eye ray
**                   meets; 90th percentile of |err| <= 2% (flat mirrors are exact: pm.c).
**  paraboloid       test/mirror/wall.nff, the geometry of scenes/dish.nff
**                   (light at the focus) seen by a camera facing the wall:
**                   E = Ks I / (f + rho^2/4f)^2 for rho < 0.9 (rim 1.2).
**                   Pass: median |err| <= 3%, |mean err| <= 3%.  Also
**                   scenes/dish.nff itself, same criterion.
**  energy <scene>   --stats of every scene in scenes/ and test/mirror/:
**                   each reflector's deposited / reaching ratio <= its Ks
**                   (+1e-4, the printed precision) and > 0 when it has lit
**                   texels (planar reflectors, exact by their mirror
**                   image, have no map and no flux: listed only).
**  no-reflectors    scenes/room.nff: 0 maps built, 0 mirror pixels, no
**                   reflector lines (0 reflectors).
**  shadows-only     scenes/paper.nff --effects shadows: 0 maps, 0 mirror
**                   pixels, 0 lit texels and 0 deposits; the same scene with
**                   all effects has them (the counters are live).
**  *-checker-vs-zref  the same checkers run on the exact reference's image
**                   (zref -c: its reflected part and total), when zref is
**                   built next to this program: they must find <= 0.5%
**                   (mirror pixels 1%), which proves the camera, the
**                   formulas and the sample regions of the checker itself.
** Expected values come from the scene geometry in closed form, never from
** zbem's output.  For looking into a failure: TEST_MIRROR_PPM=prefix writes
** the per-sample error maps, TEST_MIRROR_ARGS="-q tess=64" adds options to
** every zbem run.
*/
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <dirent.h>
#include <unistd.h>
#include "tgroup.h"

#define PI 3.14159265358979323846
static const char *zbem = "./zbem";
static char zref[512] = "build/zref";
static char tmpdir[64];

/* ---- vectors ---- */
typedef struct { double x, y, z; } V;
static V vm(double x, double y, double z) { V v = { x, y, z }; return v; }
static V vadd(V a, V b) { return vm(a.x + b.x, a.y + b.y, a.z + b.z); }
static V vsub(V a, V b) { return vm(a.x - b.x, a.y - b.y, a.z - b.z); }
static V vsc(V a, double s) { return vm(a.x * s, a.y * s, a.z * s); }
static double vdot(V a, V b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static V vcross(V a, V b)
{
  return vm(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static V vunit(V a) { return vsc(a, 1 / sqrt(vdot(a, a))); }
static double vcomp(V a, int k) { return k == 0 ? a.x : k == 1 ? a.y : a.z; }

/* ---- running zbem, files ---- */
static char *slurp(const char *path)
{
  FILE *f = fopen(path, "rb");
  long n;
  char *s;
  if (!f) return 0;
  fseek(f, 0, SEEK_END);
  n = ftell(f);
  fseek(f, 0, SEEK_SET);
  s = malloc((size_t)n + 1);
  if (!s) { fclose(f); return 0; }
  n = (long)fread(s, 1, (size_t)n, f);
  s[n] = 0;
  fclose(f);
  return s;
}

/* Runs zbem with args on scene; raw PFM to tmp/<tag>.pfm (when raw), the
** --stats text returned (malloc'd), NULL when zbem fails. */
static char *run_zbem(const char *tag, const char *args, const char *scene,
                      int raw)
{
  char cmd[1024], err[256], all[512];
  const char *extra = getenv("TEST_MIRROR_ARGS");   /* experiments: e.g. -q tess=64 */
  int rc;
  snprintf(all, sizeof all, "%s %s", args, extra ? extra : "");
  args = all;
  snprintf(err, sizeof err, "%s/%s.err", tmpdir, tag);
  if (raw)
    snprintf(cmd, sizeof cmd, "%s --quiet --stats %s -o %s/%s.pcx --raw %s/%s.pfm %s 2>%s",
             zbem, args, tmpdir, tag, tmpdir, tag, scene, err);
  else
    snprintf(cmd, sizeof cmd, "%s --quiet --stats %s -o %s/%s.pcx %s 2>%s",
             zbem, args, tmpdir, tag, scene, err);
  rc = system(cmd);
  if (rc != 0) {
    char *e = slurp(err);
    printf("  (command failed, status %d: %s\n   %s)\n", rc, cmd, e ? e : "");
    free(e);
    return 0;
  }
  return slurp(err);
}

/* PFM (PF, little-endian, scale < 0, bottom row first) -> rgb floats, top
** row first. */
static float *read_pfm(const char *tag, int *w, int *h)
{
  char path[256], *s;
  int n = 0;
  long i, np;
  double scale;
  float *px;
  const unsigned char *p;
  FILE *f;
  long sz;
  snprintf(path, sizeof path, "%s/%s.pfm", tmpdir, tag);
  f = fopen(path, "rb");
  if (!f) return 0;
  fseek(f, 0, SEEK_END); sz = ftell(f); fseek(f, 0, SEEK_SET);
  s = malloc((size_t)sz + 1);
  if (!s || fread(s, 1, (size_t)sz, f) != (size_t)sz) { fclose(f); free(s); return 0; }
  fclose(f);
  s[sz] = 0;
  if (sscanf(s, "PF %d %d %lf%n", w, h, &scale, &n) != 3 || scale >= 0) { free(s); return 0; }
  n++;                                   /* the single whitespace byte */
  np = (long)*w * *h;
  if (sz - n < np * 12) { free(s); return 0; }
  px = malloc((size_t)np * 3 * sizeof(float));
  p = (const unsigned char *)s + n;
  for (i = 0; i < np * 3; i++) {
    unsigned long u = p[4 * i] | (unsigned long)p[4 * i + 1] << 8 |
                      (unsigned long)p[4 * i + 2] << 16 | (unsigned long)p[4 * i + 3] << 24;
    float v;
    long pix = i / 3, row = pix / *w, col = pix % *w;
    unsigned int u32 = (unsigned int)u;
    memcpy(&v, &u32, 4);
    px[(((long)(*h - 1 - row)) * *w + col) * 3 + i % 3] = v;
  }
  free(s);
  return px;
}

/* ---- camera, from the scene file (README: Conventions) ---- */
typedef struct { V eye, fw, rt, dn; double f; int w, h; } cam;

static int read_view(const char *scene, cam *c)
{
  char *s = slurp(scene), *line;
  V from = { 0, 0, 0 }, at = { 0, 0, 1 }, up = { 0, 0, 1 };
  double angle = 45;
  int got = 0;
  if (!s) return 0;
  c->w = c->h = 0;
  for (line = strtok(s, "\n"); line; line = strtok(0, "\n")) {
    if (sscanf(line, " from %lf %lf %lf", &from.x, &from.y, &from.z) == 3) got |= 1;
    else if (sscanf(line, " at %lf %lf %lf", &at.x, &at.y, &at.z) == 3) got |= 2;
    else if (sscanf(line, " up %lf %lf %lf", &up.x, &up.y, &up.z) == 3) got |= 4;
    else if (sscanf(line, " angle %lf", &angle) == 1) got |= 8;
    else if (sscanf(line, " resolution %d %d", &c->w, &c->h) == 2) got |= 16;
  }
  free(s);
  c->eye = from;
  c->fw = vunit(vsub(at, from));
  c->rt = vunit(vcross(c->fw, up));
  c->dn = vcross(c->fw, c->rt);
  c->f = (c->h / 2.0) / tan(angle * PI / 360);
  return got == 31;
}

/* Direction (not unit) of the ray through the centre of pixel (i, j). */
static V cam_ray(const cam *c, int i, int j)
{
  return vadd(c->fw, vadd(vsc(c->rt, (i + 0.5 - c->w / 2.0) / c->f),
                          vsc(c->dn, (j + 0.5 - c->h / 2.0) / c->f)));
}

/* ---- statistics ---- */
static int cmpd(const void *a, const void *b)
{
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

typedef struct { int n; double med, p90, mean, maxa; } stat;

static stat stats(const double *e, int n)
{
  stat s = { n, 0, 0, 0, 0 };
  double *a = malloc(sizeof(double) * (n ? n : 1));
  int i;
  for (i = 0; i < n; i++) { a[i] = fabs(e[i]); s.mean += e[i]; }
  if (n) {
    qsort(a, (size_t)n, sizeof *a, cmpd);
    s.mean /= n;
    s.med = a[n / 2];
    s.p90 = a[(int)(0.9 * (n - 1))];
    s.maxa = a[n - 1];
  }
  free(a);
  return s;
}

/* With TEST_MIRROR_PPM=prefix set, the samples' errors are written as
** prefix<name>.ppm (red: zbem too high, blue: too low, full at 10%; grey:
** not sampled) for looking at where an error lives. */
static void err_map(const char *name, int w, int h, const double *e, const long *pix, int n)
{
  const char *pre = getenv("TEST_MIRROR_PPM");
  char path[512];
  unsigned char *im;
  FILE *f;
  int k;
  if (!pre) return;
  im = malloc((size_t)w * h * 3);
  memset(im, 40, (size_t)w * h * 3);
  for (k = 0; k < n; k++) {
    int v = (int)(fabs(e[k]) * 2550);
    if (v > 255) v = 255;
    im[pix[k] * 3 + 0] = e[k] > 0 ? (unsigned char)v : 0;
    im[pix[k] * 3 + 1] = 0;
    im[pix[k] * 3 + 2] = e[k] < 0 ? (unsigned char)v : 0;
  }
  snprintf(path, sizeof path, "%s%s.ppm", pre, name);
  f = fopen(path, "wb");
  if (f) { fprintf(f, "P6\n%d %d\n255\n", w, h); fwrite(im, 1, (size_t)w * h * 3, f); fclose(f); }
  free(im);
}

/* ---- geometry of scenes/flat.nff ---- */
#define FL_KS 0.9
#define FL_I 4.0
#define FL_ALB 0.8
static const V fl_light = { 0, 0, 2 }, fl_image = { 4, 0, 2 };
static const V fl_ball = { -1, 1.5, 0.4 };
#define FL_BALLR 0.4
static const V fl_mapc = { 2, 0, 1.005 };    /* mirror's bounding-box centre */
#define FL_MAPN 64

/* Distance from point B to segment PQ. */
static double seg_dist(V P, V Q, V B)
{
  V d = vsub(Q, P);
  double t = vdot(vsub(B, P), d) / vdot(d, d);
  if (t < 0) t = 0;
  if (t > 1) t = 1;
  return sqrt(vdot(vsub(vadd(P, vsc(d, t)), B), vsub(vadd(P, vsc(d, t)), B)));
}

/* Nearest t > 0 of ray E + t d with a sphere, or -1. */
static double ray_sphere(V E, V d, V C, double r)
{
  V o = vsub(E, C);
  double a = vdot(d, d), b = vdot(o, d), cc = vdot(o, o) - r * r, disc = b * b - a * cc;
  double t;
  if (disc < 0) return -1;
  t = (-b - sqrt(disc)) / a;
  if (t > 0) return t;
  t = (-b + sqrt(disc)) / a;
  return t > 0 ? t : -1;
}

/* Reflected light of the flat mirror at floor point P: 1 when the image
** light reaches P through the mirror, unblocked by the ball; *E its
** irradiance Ks I cos / d^2. */
static int fl_reflected(V P, double *E)
{
  double s = (fl_image.x - 2) / (fl_image.x - P.x), d2;
  V C;
  if (P.x >= 2) return 0;
  C = vadd(fl_image, vsc(vsub(P, fl_image), s));   /* crossing of x = 2 */
  if (fabs(C.y) > 1.5 || C.z < 0.01 || C.z > 2) return 0;
  if (seg_dist(P, C, fl_ball) < FL_BALLR || seg_dist(fl_light, C, fl_ball) < FL_BALLR)
    return 0;
  d2 = vdot(vsub(fl_image, P), vsub(fl_image, P));
  *E = FL_KS * FL_I * (fl_image.z - P.z) / sqrt(d2) / d2;
  return 1;
}

/* Whether the reflected-light state (lit or not) of floor point P is the
** same over its +-2 texel neighbourhood in the environment map (seen from
** its centre), and that neighbourhood stays on one cube face: no edge of
** the wedge, of the reflected shadow or of a face seam within 2 texels. */
static int fl_stable(V P, int *lit)
{
  V d = vsub(P, fl_mapc);
  int ax = 0, a1, a2, di, dj, state = -1;
  double m, u, v, tex = 2.0 / FL_MAPN, E;
  if (fabs(d.y) > fabs(vcomp(d, ax))) ax = 1;
  if (fabs(d.z) > fabs(vcomp(d, ax))) ax = 2;
  a1 = (ax + 1) % 3; a2 = (ax + 2) % 3;
  m = fabs(vcomp(d, ax));
  u = vcomp(d, a1) / m; v = vcomp(d, a2) / m;
  if (1 - fabs(u) < 2 * tex || 1 - fabs(v) < 2 * tex) return 0;   /* seam */
  for (dj = -2; dj <= 2; dj++)
    for (di = -2; di <= 2; di++) {
      double c[3], t;
      V q, Q;
      int st;
      c[ax] = vcomp(d, ax) > 0 ? 1 : -1;
      c[a1] = u + di * tex;
      c[a2] = v + dj * tex;
      q = vm(c[0], c[1], c[2]);
      if (q.z >= 0) return 0;
      t = -fl_mapc.z / q.z;
      Q = vadd(fl_mapc, vsc(q, t));
      if (fabs(Q.x) > 3.8 || fabs(Q.y) > 3.8) return 0;
      st = fl_reflected(Q, &E);
      if (state >= 0 && st != state) return 0;
      state = st;
    }
  *lit = state;
  return 1;
}

/* The flat-mirror check on R (reflected radiance of every pixel) and the
** mirror-image check on T (total radiance), w x h of view c. */
static void check_flat(const char *who, const cam *c, const float *R,
                       const float *T, stat *sf, stat *sm)
{
  int w = c->w, h = c->h, i, j, n = 0, nm = 0;
  double *err = calloc((size_t)w * h, sizeof(double)), *errm = calloc((size_t)w * h, sizeof(double));
  long *pix = calloc((size_t)w * h, sizeof(long)), *pixm = calloc((size_t)w * h, sizeof(long));
  char mapname[64];
  for (j = 0; j < h; j++)
    for (i = 0; i < w; i++) {
      V d = cam_ray(c, i, j), P;
      double t, E, got;
      long o = ((long)j * w + i) * 3;
      int lit, k;
      if (d.z >= 0) continue;
      t = -c->eye.z / d.z;
      P = vadd(c->eye, vsc(d, t));
      /* the camera must see the floor: not the ball (with a margin for
      ** the tessellated silhouette), not the mirror (P left of x = 2) */
      { double tb = ray_sphere(c->eye, d, fl_ball, FL_BALLR * 1.1); if (tb > 0 && tb < t) continue; }
      if (P.x > 1.9 || fabs(P.x) > 3.8 || fabs(P.y) > 3.8) continue;
      if (!fl_stable(P, &lit) || !lit || !fl_reflected(P, &E)) continue;
      got = 0;
      for (k = 0; k < 3; k++) got += R[o + k] / 3;
      got *= PI / FL_ALB;
      pix[n] = (long)j * w + i;
      err[n++] = (got - E) / E;
    }
  *sf = stats(err, n);
  snprintf(mapname, sizeof mapname, "flat_floor_%s", who);
  err_map(mapname, w, h, err, pix, n);
  /* the mirror shows the floor: eye ray reflected at x = 2 */
  for (j = 0; j < h; j++)
    for (i = 0; i < w; i++) {
      V d = cam_ray(c, i, j), M, r, F, l;
      double t, tf, Ed, Er = 0, Lx, got, d2;
      long o = ((long)j * w + i) * 3;
      int lit, k;
      if (d.x <= 0) continue;
      t = (2 - c->eye.x) / d.x;
      M = vadd(c->eye, vsc(d, t));
      if (fabs(M.y) > 1.5 - 0.05 || M.z < 0.06 || M.z > 2 - 0.05) continue;
      { double tb = ray_sphere(c->eye, d, fl_ball, FL_BALLR * 1.1); if (tb > 0 && tb < t) continue; }
      r = vm(-d.x, d.y, d.z);
      if (r.z >= 0) continue;
      tf = -M.z / r.z;
      F = vadd(M, vsc(r, tf));
      if (fabs(F.x) > 3.8 || fabs(F.y) > 3.8) continue;
      if (ray_sphere(M, r, fl_ball, FL_BALLR * 1.2) > 0) continue;  /* ball or near it */
      /* direct light, away from the ball's shadow edge */
      l = vsub(fl_light, F);
      d2 = vdot(l, l);
      {
        double sd = seg_dist(F, fl_light, fl_ball);
        if (fabs(sd - FL_BALLR) < 0.1) continue;
        Ed = sd < FL_BALLR ? 0 : FL_I * l.z / sqrt(d2) / d2;
      }
      if (!fl_stable(F, &lit)) continue;
      if (lit) fl_reflected(F, &Er);
      Lx = FL_KS * FL_ALB / PI * (Ed + Er);
      got = 0;
      for (k = 0; k < 3; k++) got += T[o + k] / 3;
      pixm[nm] = (long)j * w + i;
      errm[nm++] = (got - Lx) / Lx;
    }
  *sm = stats(errm, nm);
  snprintf(mapname, sizeof mapname, "flat_mirror_%s", who);
  err_map(mapname, w, h, errm, pixm, nm);
  free(err); free(errm); free(pix); free(pixm);
}

/* Runs zref (when built) on scene: *R its reflected part, *T its total. */
static int run_zref(const char *tag, const char *scene, float **R, float **T, int *w, int *h)
{
  char cmd[1024], t2[80];
  int w2, h2;
  *R = *T = 0;
  if (access(zref, X_OK) != 0) return 0;
  snprintf(cmd, sizeof cmd, "%s -o %s/%s.pfm -c %s/%s %s 2>/dev/null",
           zref, tmpdir, tag, tmpdir, tag, scene);
  if (system(cmd) != 0) return 0;
  snprintf(t2, sizeof t2, "%s_refl", tag);
  *T = read_pfm(tag, w, h);
  *R = read_pfm(t2, &w2, &h2);
  if (!*T || !*R || w2 != *w || h2 != *h) { free(*T); free(*R); *R = *T = 0; return 0; }
  return 1;
}

static void test_flat(void)
{
  cam c;
  int w, h, i, j;
  long k;
  float *A, *B, *R, *T;
  char *s1, *s2;
  stat sf, sm;
  if (!read_view("scenes/flat.nff", &c)) { t_report("flat-mirror", 0, "cannot read the view of scenes/flat.nff"); return; }
  /* the checker itself against the exact reference (its camera, its
  ** formula, its sample region) */
  if (run_zref("flat_ref", "scenes/flat.nff", &R, &T, &w, &h) && w == c.w && h == c.h) {
    check_flat("zref", &c, R, T, &sf, &sm);
    t_report("flat-checker-vs-zref", sf.n >= 300 && sf.maxa <= 0.005 && sm.n >= 100 && sm.maxa <= 0.01,
           "zref's exact image through the same checker: floor %d samples max |err| %.3f%%; mirror %d pixels max |err| %.3f%% (limits 0.5%%, 1%%)",
           sf.n, 100 * sf.maxa, sm.n, 100 * sm.maxa);
    free(R); free(T);
  } else
    t_skip("flat-checker-vs-zref", "no %s", zref);
  s1 = run_zbem("flat_all", "--effects all", "scenes/flat.nff", 1);
  s2 = run_zbem("flat_noc", "--effects shadows,reflections,highlights", "scenes/flat.nff", 1);
  free(s1); free(s2);
  A = read_pfm("flat_all", &w, &h);
  B = read_pfm("flat_noc", &i, &j);
  if (!A || !B || i != w || j != h || w != c.w || h != c.h) {
    t_report("flat-mirror", 0, "zbem produced no usable PFM (%dx%d, scene %dx%d)", w, h, c.w, c.h);
    t_report("mirror-image", 0, "no PFM");
    free(A); free(B);
    return;
  }
  R = malloc(sizeof(float) * 3 * w * h);
  for (k = 0; k < 3L * w * h; k++) R[k] = A[k] - B[k];
  check_flat("zbem", &c, R, A, &sf, &sm);
  t_report("flat-mirror", sf.n >= 300 && sf.med <= 0.01 && fabs(sf.mean) <= 0.01,
         "%d floor samples: median |err| %.2f%%, p90 |err| %.2f%%, mean err %+.2f%%, max |err| %.2f%% (limits: median 1%%, |mean| 1%%, n >= 300)",
         sf.n, 100 * sf.med, 100 * sf.p90, 100 * sf.mean, 100 * sf.maxa);
  t_report("mirror-image", sm.n >= 100 && sm.p90 <= 0.02,
         "%d mirror pixels: median |err| %.2f%%, p90 |err| %.2f%%, mean err %+.2f%% (limits: p90 2%%, n >= 100)",
         sm.n, 100 * sm.med, 100 * sm.p90, 100 * sm.mean);
  free(R); free(A); free(B);
}

/* ---- the paraboloid: light at the focus, beam on the wall x = 3 ---- */
#define DI_KS 0.95
#define DI_I 2.0
#define DI_F 1.0

/* The beam check on R (reflected radiance), view c. */
static stat check_dish(const char *who, const cam *c, const float *R)
{
  int w = c->w, h = c->h, i, j, n = 0;
  double *err = calloc((size_t)w * h, sizeof(double));
  long *pix = calloc((size_t)w * h, sizeof(long));
  stat st;
  for (j = 0; j < h; j++)
    for (i = 0; i < w; i++) {
      V d = cam_ray(c, i, j), P;
      double t, rho, E, got;
      long o = ((long)j * w + i) * 3;
      int k;
      if (d.x <= 0 || c->eye.x >= 3) continue;
      t = (3 - c->eye.x) / d.x;
      P = vadd(c->eye, vsc(d, t));
      if (P.z <= 0.05 || P.z > 3.95 || fabs(P.y) > 3.95) continue;   /* on the wall */
      rho = sqrt(P.y * P.y + (P.z - 1.5) * (P.z - 1.5));
      if (rho >= 0.9) continue;
      E = DI_KS * DI_I / pow(DI_F + rho * rho / (4 * DI_F), 2);
      got = 0;
      for (k = 0; k < 3; k++) got += R[o + k] / 3;
      got *= PI / 0.8;                   /* wall albedo 0.8 */
      pix[n] = (long)j * w + i;
      err[n++] = (got - E) / E;
    }
  st = stats(err, n);
  err_map(who, w, h, err, pix, n);
  free(err); free(pix);
  return st;
}

static void test_dish(const char *name, const char *scene, const char *tag, int selfcheck)
{
  cam c;
  int w, h, i, j;
  long k;
  float *A, *B, *R, *T;
  char tA[64], tB[64], *s1, *s2;
  stat st;
  if (!read_view(scene, &c)) { t_report(name, 0, "cannot read the view of %s", scene); return; }
  if (selfcheck) {
    char nm[128];
    snprintf(nm, sizeof nm, "%s-checker-vs-zref", name);
    snprintf(tA, sizeof tA, "%s_ref", tag);
    if (run_zref(tA, scene, &R, &T, &w, &h) && w == c.w && h == c.h) {
      st = check_dish(nm, &c, R);
      t_report(nm, st.n >= 100 && st.maxa <= 0.005,
             "zref's exact image of %s through the same checker: %d samples, max |err| %.3f%% (limit 0.5%%)",
             scene, st.n, 100 * st.maxa);
      free(R); free(T);
    } else
      t_skip(nm, "no %s", zref);
  }
  snprintf(tA, sizeof tA, "%s_all", tag);
  snprintf(tB, sizeof tB, "%s_noc", tag);
  s1 = run_zbem(tA, "--effects all", scene, 1);
  s2 = run_zbem(tB, "--effects shadows,reflections,highlights", scene, 1);
  free(s1); free(s2);
  A = read_pfm(tA, &w, &h);
  B = read_pfm(tB, &i, &j);
  if (!A || !B || i != w || j != h || w != c.w || h != c.h) {
    t_report(name, 0, "zbem produced no usable PFM for %s", scene);
    free(A); free(B);
    return;
  }
  R = malloc(sizeof(float) * 3 * w * h);
  for (k = 0; k < 3L * w * h; k++) R[k] = A[k] - B[k];
  st = check_dish(name, &c, R);
  t_report(name, st.n >= 100 && st.med <= 0.03 && fabs(st.mean) <= 0.03,
         "%s: %d wall samples (rho < 0.9): median |err| %.2f%%, p90 |err| %.2f%%, mean err %+.2f%%, max |err| %.2f%% (limits: median 3%%, |mean| 3%%, n >= 100)",
         scene, st.n, 100 * st.med, 100 * st.p90, 100 * st.mean, 100 * st.maxa);
  free(R); free(A); free(B);
}

/* ---- --stats parsing ---- */
typedef struct {
  int ok, nrefl, maps, hdr_refl;
  long mirror_pixels;
  int line[16];
  long lit[16], dep[16];
  double ratio[16][3];
  int nratio[16];
  int planar[16];          /* handled exactly (pm.c): no map, no light pass */
} zstats;

static zstats parse_stats(const char *s)
{
  zstats z;
  const char *p;
  memset(&z, 0, sizeof z);
  z.maps = -1; z.mirror_pixels = -1; z.hdr_refl = -1;
  if (!s) return z;
  for (p = s; *p; ) {
    const char *e = strchr(p, '\n');
    char line[512];
    size_t len = e ? (size_t)(e - p) : strlen(p);
    int a, b, k = z.nrefl - 1;
    long x, y;
    double r;
    char ch;
    if (len >= sizeof line) len = sizeof line - 1;
    memcpy(line, p, len); line[len] = 0;
    p += len + (e != 0);
    if (strstr(line, " reflectors") && strstr(line, "lights, ")) {
      const char *q = strstr(line, "lights, ");
      if (sscanf(q, "lights, %d reflectors", &a) == 1) z.hdr_refl = a;
    } else if (sscanf(line, " environment maps: %d built; mirror pixels %ld", &a, &x) == 2) {
      z.maps = a; z.mirror_pixels = x; z.ok = 1;
    } else if (sscanf(line, " reflector %d (line %d)", &a, &b) == 2) {
      if (z.nrefl < 16) { z.line[z.nrefl] = b; z.planar[z.nrefl] = strstr(line, "planar, exact") != 0; z.nrefl++; }
    } else if (k >= 0 && sscanf(line, " light pass: %ld lit mirror texels, %ld deposits", &x, &y) == 2) {
      z.lit[k] = x; z.dep[k] = y;
    } else if (k >= 0 && sscanf(line, " flux %c: deposited / reaching the mirror = %lf", &ch, &r) == 2) {
      if (z.nratio[k] < 3) z.ratio[k][z.nratio[k]++] = r;
    }
  }
  return z;
}

/* Ks of the last 'f' statement before line L of the scene, -1 if none. */
static double ks_at(const char *scene, int L)
{
  char *s = slurp(scene), *p;
  int ln = 1;
  double ks = -1, v[5];
  if (!s) return -1;
  for (p = s; *p && ln < L; ln++) {
    char *e = strchr(p, '\n');
    if (e) *e = 0;
    if (sscanf(p, " f %lf %lf %lf %lf %lf", &v[0], &v[1], &v[2], &v[3], &v[4]) == 5) ks = v[4];
    if (!e) break;
    p = e + 1;
  }
  free(s);
  return ks;
}

static void energy_one(const char *scene)
{
  char name[300], tag[64], msg[1024];
  char *s;
  zstats z;
  int k, c, ok = 1, m = 0;
  snprintf(name, sizeof name, "energy %s", scene);
  snprintf(tag, sizeof tag, "energy");
  s = run_zbem(tag, "--effects all", scene, 0);
  z = parse_stats(s);
  free(s);
  if (!z.ok || z.hdr_refl != z.nrefl) {
    t_report(name, 0, "no usable --stats (%d reflector lines, header says %d)", z.nrefl, z.hdr_refl);
    return;
  }
  msg[0] = 0;
  for (k = 0; k < z.nrefl; k++) {
    double ks = ks_at(scene, z.line[k]), mx = 0;
    if (z.planar[k]) {   /* its light is Ks I cos / d^2 of the mirror image: no flux to keep */
      m += snprintf(msg + m, sizeof msg - m, "reflector %d (line %d): planar, exact; ", k, z.line[k]);
      if (m >= (int)sizeof msg) m = (int)sizeof msg - 1;
      continue;
    }
    if (ks < 0 || z.nratio[k] != 3) { ok = 0; m += snprintf(msg + m, sizeof msg - m, "reflector %d: no Ks or ratios; ", k); continue; }
    for (c = 0; c < 3; c++) if (z.ratio[k][c] > mx) mx = z.ratio[k][c];
    for (c = 0; c < 3; c++)
      if (z.ratio[k][c] > ks + 1e-4) ok = 0;
    if (z.lit[k] > 0 && mx <= 0) ok = 0;
    m += snprintf(msg + m, sizeof msg - m, "reflector %d (line %d) Ks %.4g: %ld lit, %ld deposits, deposited/reaching %.4f %.4f %.4f%s; ",
                  k, z.line[k], ks, z.lit[k], z.dep[k], z.ratio[k][0], z.ratio[k][1], z.ratio[k][2],
                  (z.ratio[k][0] > ks + 1e-4 || z.ratio[k][1] > ks + 1e-4 || z.ratio[k][2] > ks + 1e-4) ? " ABOVE Ks" :
                  (z.lit[k] > 0 && mx <= 0) ? " ZERO though lit" : "");
    if (m >= (int)sizeof msg) m = (int)sizeof msg - 1;
  }
  if (!z.nrefl) snprintf(msg, sizeof msg, "no reflectors; ");
  if (m > 2) msg[strlen(msg) - 2] = 0;
  t_report(name, ok, "%s", msg);
}

static void test_energy(const char *dir)
{
  DIR *d = opendir(dir);
  struct dirent *e;
  char *names[256];
  int n = 0, i;
  if (!d) { t_report("energy", 0, "cannot list %s", dir); return; }
  while ((e = readdir(d)) && n < 256) {
    size_t l = strlen(e->d_name);
    if (l > 4 && !strcmp(e->d_name + l - 4, ".nff")) {
      names[n] = malloc(strlen(dir) + l + 2);
      sprintf(names[n], "%s/%s", dir, e->d_name);
      n++;
    }
  }
  closedir(d);
  for (i = 0; i < n; i++) {       /* sorted, for a stable output */
    int j;
    for (j = i + 1; j < n; j++)
      if (strcmp(names[j], names[i]) < 0) { char *t = names[i]; names[i] = names[j]; names[j] = t; }
  }
  for (i = 0; i < n; i++) { energy_one(names[i]); free(names[i]); }
}

static void test_plan(void)
{
  char *s;
  zstats z;
  int k, ok, lit = 0;
  long tl = 0, td = 0;
  s = run_zbem("room", "--effects all", "scenes/room.nff", 0);
  z = parse_stats(s);
  free(s);
  ok = z.ok && z.maps == 0 && z.mirror_pixels == 0 && z.nrefl == 0 && z.hdr_refl == 0;
  t_report("no-reflectors", ok, "scenes/room.nff: %d reflectors, environment maps %d built, mirror pixels %ld, %d reflector lines (expected 0, 0, 0, 0)",
         z.hdr_refl, z.maps, z.mirror_pixels, z.nrefl);
  s = run_zbem("paper_sh", "--effects shadows", "scenes/paper.nff", 0);
  z = parse_stats(s);
  free(s);
  for (k = 0; k < z.nrefl; k++) { tl += z.lit[k]; td += z.dep[k]; }
  ok = z.ok && z.nrefl > 0 && z.maps == 0 && z.mirror_pixels == 0 && tl == 0 && td == 0;
  t_report("shadows-only", ok, "scenes/paper.nff --effects shadows: %d reflectors, %d maps built, %ld mirror pixels, %ld lit mirror texels, %ld deposits (expected >0, 0, 0, 0, 0)",
         z.nrefl, z.maps, z.mirror_pixels, tl, td);
  s = run_zbem("paper_all", "--effects all", "scenes/paper.nff", 0);
  z = parse_stats(s);
  free(s);
  tl = td = 0;
  for (k = 0; k < z.nrefl; k++) { tl += z.lit[k]; td += z.dep[k]; if (z.lit[k]) lit++; }
  ok = z.ok && z.maps > 0 && z.mirror_pixels > 0 && tl > 0 && td > 0;
  t_report("all-effects-control", ok, "scenes/paper.nff --effects all: %d maps built, %ld mirror pixels, %ld lit mirror texels, %ld deposits (expected all > 0)",
         z.maps, z.mirror_pixels, tl, td);
}

int main(int argc, char **argv)
{
  char cmd[128];
  if (argc > 1) zbem = argv[1];
  {                                   /* zref lives next to this program */
    const char *sl = strrchr(argv[0], '/');
    if (sl && (size_t)(sl - argv[0]) + 6 < sizeof zref)
      snprintf(zref, sizeof zref, "%.*s/zref", (int)(sl - argv[0]), argv[0]);
  }
  if (access(zbem, X_OK) != 0) {
    t_check("zbem", 0, "expected an executable %s (make zbem) got none", zbem);
    return t_finish();
  }
  strcpy(tmpdir, "/tmp/zbem_mirror_XXXXXX");
  if (!mkdtemp(tmpdir)) { t_check("tmpdir", 0, "mkdtemp"); return t_finish(); }
  test_flat();
  test_dish("paraboloid", "test/mirror/wall.nff", "wall", 1);
  test_dish("paraboloid-dish.nff", "scenes/dish.nff", "dish", 0);
  test_energy("scenes");
  test_energy("test/mirror");
  test_plan();
  snprintf(cmd, sizeof cmd, "rm -rf %s", tmpdir);
  if (system(cmd) != 0) printf("  (could not remove %s)\n", tmpdir);
  return t_finish();
}
