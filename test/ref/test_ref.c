/*
** test_ref.c -- tests of the double-precision reference (test/ref/).
**   orient     camera convention: +x right, up at the top, pixel position
**              of a sphere centre computed from the pinhole model
**   coddington E(P) of doc/DESIGN.txt section 4 against the area of a traced
**              ray bundle (finite differences of the reflection map), every
**              curved mirror kind, random configurations
**   newton     the specular solver finds the path the bundle test traced
**   alhazen    sphere mirrors: number of specular points equals the number
**              of sign changes of the law-of-reflection residual along the
**              great circle through L and P (brute force, 200000 steps)
**   flat       flat mirror: reflected irradiance = the mirror-image source
**              formula, at points and in a rendered image (0.1%)
**   planar     what exact flat mirrors in zbem (issue 13) are measured on,
**              against a closed form with analytic visibility: a mirror
**              floor under fine slats (both legs blocked by them), part
**              of the mirror in an occluder's shadow, a light at grazing
**              height over the plane, and receivers behind the plane (the
**              mirror reflects on the light's side only) (0.1%)
**   parabola   light at the focus: E = Ks I / (f + rho^2/(4f))^2 on a
**              ceiling across the axis, points and image (0.1%)
** Usage: test_ref [DIR]  (DIR holds the scenes, default test/ref/scenes)
*/
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "rref.h"
#include "../tgroup.h"

static const char *dir = "test/ref/scenes";


static int load(rscene *s, const char *name) {
  char path[512], err[512];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  if (!rref_load(s, path, err, sizeof err)) { t_check(name, 0, "load: %s", err); return 0; }
  return 1;
}

static int load_text(rscene *s, const char *text) {
  char path[] = "/tmp/test_refXXXXXX", err[512];
  int fd = mkstemp(path), ok;
  FILE *f;
  if (fd < 0) return 0;
  f = fdopen(fd, "w"); fputs(text, f); fclose(f);
  ok = rref_load(s, path, err, sizeof err);
  remove(path);
  if (!ok) t_check("load text", 0, "%s", err);
  return ok;
}

static unsigned long long rng = 88172645463325252ULL;
static double urand(void) {
  rng ^= rng << 13; rng ^= rng >> 7; rng ^= rng << 17;
  return (rng >> 11) * (1.0 / 9007199254740992.0);
}
static d3 rdir(void) {
  for (;;) {
    d3 v = d3v(2 * urand() - 1, 2 * urand() - 1, 2 * urand() - 1);
    double l = d3len(v);
    if (l > 0.1 && l <= 1) return d3mul(v, 1 / l);
  }
}

/* ---- orient ---- */
static void test_orient(void) {
  rscene s; rimage im; rrender rr; ropts ro = {4, 16};
  double sx[2] = {0, 0}, sy[2] = {0, 0}, sw[2] = {0, 0}, th, ex, ey;
  int x, y;
  if (!load(&s, "orient.nff")) return;
  memset(&rr, 0, sizeof rr); rr.bounces = 1; rr.aa = 1; rr.refl = rref_refl_exact; rr.ctx = &ro;
  rref_render(&s, &rr, s.w, s.h, &im);
  for (y = 0; y < im.h; y++) for (x = 0; x < im.w; x++) {
    const float *p = im.rgb + ((size_t)y * im.w + x) * 3;
    int k = p[0] > p[1] ? 0 : 1;
    if (p[k] <= 0) continue;
    sx[k] += (x + 0.5) * p[k]; sy[k] += (y + 0.5) * p[k]; sw[k] += p[k];
  }
  /* pinhole: a point at (X, Y, 0) seen from distance 5 lands at
     x = w/2 + (X/5)/tan(fov/2) * h/2, y = h/2 - (Y/5)/tan(fov/2) * h/2 */
  th = tan(20 * M_PI / 180);
  ex = s.w / 2.0 + 0.2 / th * s.h / 2.0; ey = s.h / 2.0 - 0.2 / th * s.h / 2.0;
  t_check("orient red sphere on the right (column)", sw[0] > 0 && fabs(sx[0] / sw[0] - ex) < 0.5,
        "expected %.2f got %.2f", ex, sw[0] > 0 ? sx[0] / sw[0] : -1);
  t_check("orient red sphere on the middle row", sw[0] > 0 && fabs(sy[0] / sw[0] - s.h / 2.0) < 0.5,
        "expected %.2f got %.2f", s.h / 2.0, sw[0] > 0 ? sy[0] / sw[0] : -1);
  t_check("orient green sphere at the top (row)", sw[1] > 0 && fabs(sy[1] / sw[1] - ey) < 0.5,
        "expected %.2f got %.2f", ey, sw[1] > 0 ? sy[1] / sw[1] : -1);
  rref_image_free(&im); rref_free(&s);
}

/* ---- coddington vs bundle ---- */

/* Where the ray from L in direction dir lands on the plane (P, m) after one
** reflection on mirror k; 0 if it misses. */
static int land(const rscene *s, int k, d3 L, d3 dir, d3 P, d3 m, d3 u1, d3 u2,
                double out[2]) {
  rhit h; d3 n, r, X; double t;
  if (!rref_hit(s, L, dir, 0, 1e300, 0, -1, &h) || h.prim != k) return 0;
  if (!rref_mnormal(s, k, h.p, L, &n)) return 0;
  r = d3mad(dir, n, -2 * d3dot(dir, n));
  t = d3dot(d3sub(P, h.p), m) / d3dot(r, m);
  X = d3mad(h.p, r, t);
  out[0] = d3dot(d3sub(X, P), u1); out[1] = d3dot(d3sub(X, P), u2);
  return 1;
}

static void test_coddington(const char *kind, const char *text) {
  rscene s; int tries = 0, done = 0, bad = 0, nbad = 0, k = 0;
  double worst = 0, wantw = 0, gotw = 0; char name[128];
  ropts ro = {8, 16};
  if (!load_text(&s, text)) return;
  while (done < 40 && tries < 20000) {
    d3 L, dir, n, r, i, P, m, u1, u2, e1, e2, W[16], Nn[16];
    rhit h; double d, J[4], a[2], b[2], dl = 1e-6, En, Ec, A, S[3][3];
    int ok = 1, c, j, found = 0;
    tries++;
    L = d3mad(s.prims[k].bc, rdir(), s.prims[k].br * (0.3 + 2.5 * urand()));
    dir = d3unit(d3sub(d3mad(s.prims[k].bc, rdir(), s.prims[k].br * urand()), L));
    if (!rref_hit(&s, L, dir, 0, 1e300, 0, -1, &h) || h.prim != k) continue;
    if (!rref_mnormal(&s, k, h.p, L, &n)) continue;
    if (-d3dot(dir, n) < 0.15) continue;                /* not near grazing */
    r = d3mad(dir, n, -2 * d3dot(dir, n));
    d = s.prims[k].br * (0.05 + 3 * urand());
    P = d3mad(h.p, r, d);
    m = d3unit(d3add(d3mul(r, -1), d3mul(rdir(), 0.6)));
    if (-d3dot(r, m) < 0.3) continue;
    /* stay away from caustics, where finite differences are poor */
    rref_shape(&s, k, h.p, S); (void)S;
    u1 = d3perp(m); u2 = d3cross(m, u1);
    e1 = d3perp(dir); e2 = d3cross(dir, e1);
    for (c = 0; c < 2 && ok; c++) {
      d3 dp = d3unit(d3mad(dir, c ? e2 : e1, dl)), dm = d3unit(d3mad(dir, c ? e2 : e1, -dl));
      ok = land(&s, k, L, dp, P, m, u1, u2, a) && land(&s, k, L, dm, P, m, u1, u2, b);
      J[2 * c] = (a[0] - b[0]) / (2 * dl); J[2 * c + 1] = (a[1] - b[1]) / (2 * dl);
    }
    if (!ok) continue;
    A = fabs(J[0] * J[3] - J[1] * J[2]);
    i = d3sub(h.p, L);
    if (A < 0.05 * d3dot(i, i)) continue;               /* near a caustic */
    En = 1 / A;
    Ec = rref_path_E(&s, k, L, h.p, n, P, m);
    if (fabs(Ec - En) > 1e-4 * En) { bad++; if (fabs(Ec - En) / En > worst) { worst = fabs(Ec - En) / En; wantw = En; gotw = Ec; } }
    /* the solver must find this path */
    c = rref_specular(&s, &ro, k, L, P, 0, W, Nn, 16);
    for (j = 0; j < c; j++) if (d3len(d3sub(W[j], h.p)) < 1e-6 * s.prims[k].br) found = 1;
    if (!found) nbad++;
    done++;
  }
  snprintf(name, sizeof name, "coddington %s: %d configurations", kind, done);
  t_check(name, done >= 40 && bad == 0, "expected E %.9g got %.9g", wantw, gotw);
  snprintf(name, sizeof name, "newton %s finds the traced path", kind);
  t_check(name, done >= 40 && nbad == 0, "expected 0 misses got %d", nbad);
  rref_free(&s);
}

/* ---- alhazen ---- */
static void test_alhazen(int inside) {
  rscene s; int t, bad = 0; double wantw = 0, gotw = 0; char name[128];
  ropts ro = {8, 16};
  if (!load_text(&s, inside ? "f 1 1 1 0 1 100000 0 1\ns 0.3 -0.2 0.1 -1.5\n"
                            : "f 1 1 1 0 1 100000 0 1\ns 0.3 -0.2 0.1 1.5\n")) return;
  for (t = 0; t < 60; t++) {
    d3 C = s.prims[0].c, L, P, u, v, W[16], N[16];
    double R = s.prims[0].r, gp = 0, pp = 0;
    int i, roots = 0, c, NS = 200000;
    if (inside) { L = d3mad(C, rdir(), R * 0.95 * urand()); P = d3mad(C, rdir(), R * 0.95 * urand()); }
    else { L = d3mad(C, rdir(), R * (1.05 + 3 * urand())); P = d3mad(C, rdir(), R * (1.05 + 3 * urand())); }
    u = d3unit(d3sub(L, C)); v = d3sub(P, C); v = d3unit(d3sub(v, d3mul(u, d3dot(v, u))));
    for (i = 0; i <= NS; i++) {
      double ph = 2 * M_PI * i / NS;
      d3 rad = d3add(d3mul(u, cos(ph)), d3mul(v, sin(ph))), w = d3mad(C, rad, R);
      d3 tg = d3add(d3mul(u, -sin(ph)), d3mul(v, cos(ph)));
      d3 h = d3add(d3unit(d3sub(L, w)), d3unit(d3sub(P, w)));
      d3 nn = inside ? d3mul(rad, -1) : rad;
      double g = d3dot(h, tg), p = d3dot(h, nn);
      if (i > 0 && (g > 0) != (gp > 0) && p > 0 && pp > 0 && d3len(h) > 1e-3) roots++;
      gp = g; pp = p;
    }
    c = rref_specular(&s, &ro, 0, L, P, 0, W, N, 16);
    if (c != roots) { bad++; wantw = roots; gotw = c; }
  }
  snprintf(name, sizeof name, "alhazen %s sphere: all specular points (60 cases)", inside ? "concave" : "convex");
  t_check(name, bad == 0, "expected %.0f points got %.0f", wantw, gotw);
  rref_free(&s);
}

/* ---- flat mirror ---- */
static int in_mirror(d3 q) { return fabs(q.x - 1.9) < 1e-9 && q.y > 0.2 && q.y < 1.2 && q.z > -1 && q.z < 0; }

/* Closed form: E = Ks I cos / |Li - P|^2 with Li the mirror image of L
** across the plane x = 1.9, when the segment Li-P crosses the mirror.
** Sets *edge when that crossing is within 1e-6 of the mirror's border. */
static double flat_E(d3 P, d3 m, int *edge) {
  d3 L = d3v(-0.5, 1.5, 0.5), Li = d3v(2 * 1.9 + 0.5, 1.5, 0.5), q, r;
  double t = (1.9 - P.x) / (Li.x - P.x), dd;
  *edge = 0;
  (void)L;
  if (P.x >= 1.9) return 0;
  q = d3add(P, d3mul(d3sub(Li, P), t));
  if (fabs(q.y - 0.2) < 1e-6 || fabs(q.y - 1.2) < 1e-6 || fabs(q.z + 1) < 1e-6 || fabs(q.z) < 1e-6) *edge = 1;
  if (!in_mirror(d3v(1.9, q.y, q.z))) return 0;
  r = d3unit(d3sub(P, Li)); dd = d3dot(d3sub(P, Li), d3sub(P, Li));
  return fmax(0, -d3dot(r, m)) * 0.9 * 3 / dd;
}

static void test_flat(void) {
  rscene s; rimage im; rrender rr; ropts ro = {8, 16};
  int i, j, bad = 0, n = 0, edge, x, y;
  double worst = 0, ww = 0, gw = 0;
  if (!load(&s, "flat.nff")) return;
  for (i = 0; i < 41; i++) for (j = 0; j < 41; j++) {       /* floor and wall grids */
    int wall;
    for (wall = 0; wall < 2; wall++) {
      d3 P = wall ? d3v(-2 + 4 * i / 40.0, 3 * j / 40.0, -2) : d3v(-2 + 3.9 * i / 40.0, 0, -2 + 4 * j / 40.0);
      d3 m = wall ? d3v(0, 0, 1) : d3v(0, 1, 0);
      double E[3] = {0, 0, 0}, want = flat_E(P, m, &edge);
      if (edge) continue;
      rref_caustic(&s, &ro, P, m, -1, E);
      n++;
      if (fabs(E[0] - want) > 1e-3 * want + 1e-12) { bad++; if (fabs(E[0] - want) >= worst) { worst = fabs(E[0] - want); ww = want; gw = E[0]; } }
    }
  }
  t_check("flat mirror: mirror-image irradiance at 3362 points (0.1%)", bad == 0 && n > 3000,
        "expected %.9g got %.9g", ww, gw);
  /* image: refl component = albedo/pi * E_closed at the pixel's floor or wall point */
  memset(&rr, 0, sizeof rr); rr.bounces = 1; rr.aa = 1; rr.refl = rref_refl_exact; rr.ctx = &ro;
  rref_render(&s, &rr, 80, 60, &im);
  bad = 0; n = 0; worst = 0;
  for (y = 0; y < im.h; y++) for (x = 0; x < im.w; x++) {
    d3 o, d, P, m; double t, want, got, alb;
    int pr = im.prim[y * im.w + x];
    if (pr != 0 && pr != 1) continue;
    rref_camray(&s, im.w, im.h, x + 0.5, y + 0.5, &o, &d);
    if (pr == 0) { t = -o.y / d.y; m = d3v(0, 1, 0); alb = 0.8 * 0.9; }
    else { t = (-2 - o.z) / d.z; m = d3v(0, 0, 1); alb = 0.7 * 0.8; }
    P = d3mad(o, d, t);
    want = alb / M_PI * flat_E(P, m, &edge);
    if (edge) continue;
    got = im.refl[(y * im.w + x) * 3];
    n += want > 0;
    if (fabs(got - want) > 1e-3 * want + 1e-9) { bad++; ww = want; gw = got; }
  }
  t_check("flat mirror: image reflected component (0.1%)", bad == 0 && n > 200, "expected %.9g got %.9g", ww, gw);
  rref_image_free(&im); rref_free(&s);
}

/* ---- flat mirrors: the cases of issue 13 ---- */
/* Mirror floor y = 0, |x|, |z| <= 2, Ks 0.8; slats y = 0.6, x in
** [-1.5 + 0.25 k, -1.4 + 0.25 k] (k = 0..11), z in [-1, 1]; an occluder
** y = 1.8 over x in [0.2, 1.2], z in [-2, 0.5] (shadows part of the
** mirror); receivers: a ceiling y = 3 facing down, a floor y = -1 facing
** up (the other side of the mirror plane) and a wall x = 2.5 facing -x
** (between the plane and the receiver on the light's side). */
static const char *planar_scene(double lx, double ly, double lz, char *buf, size_t n) {
  int k, m = 0;
  m += snprintf(buf + m, n - m, "v\nfrom 0 2 6\nat 0 0.5 0\nup 0 1 0\nangle 60\nhither 0.01\nresolution 40 30\n"
                "light %.17g %.17g %.17g 2 2 2\nf 1 1 1 0 0.8 100000 0 1\np 4\n-2 0 -2\n-2 0 2\n2 0 2\n2 0 -2\n"
                "f 0.8 0.8 0.8 0.8 0 100000 0 1\n", lx, ly, lz);
  for (k = 0; k < 12; k++)
    m += snprintf(buf + m, n - m, "p 4\n%.17g 0.6 -1\n%.17g 0.6 1\n%.17g 0.6 1\n%.17g 0.6 -1\n",
                  -1.5 + 0.25 * k, -1.5 + 0.25 * k, -1.4 + 0.25 * k, -1.4 + 0.25 * k);
  m += snprintf(buf + m, n - m, "p 4\n0.2 1.8 -2\n0.2 1.8 0.5\n1.2 1.8 0.5\n1.2 1.8 -2\n"
                "p 4\n-4 3 -4\n4 3 -4\n4 3 4\n-4 3 4\np 4\n-4 -1 -4\n-4 -1 4\n4 -1 4\n4 -1 -4\n");
  return buf;
}

/* Does the segment A-B cross the rectangle y = yc, x0..x1, z0..z1 (strictly
** inside, with *near set when within 1e-6 of its border)? */
static int seg_rect(d3 A, d3 B, double yc, double x0, double x1, double z0, double z1, int *near) {
  double t, x, z;
  if ((A.y - yc) * (B.y - yc) >= 0) return 0;
  t = (yc - A.y) / (B.y - A.y);
  x = A.x + t * (B.x - A.x); z = A.z + t * (B.z - A.z);
  if (fabs(x - x0) < 1e-6 || fabs(x - x1) < 1e-6 || fabs(z - z0) < 1e-6 || fabs(z - z1) < 1e-6) *near = 1;
  return x > x0 && x < x1 && z > z0 && z < z1;
}

static int blocked(d3 A, d3 B, int *near) {
  int k;
  for (k = 0; k < 12; k++)
    if (seg_rect(A, B, 0.6, -1.5 + 0.25 * k, -1.4 + 0.25 * k, -1, 1, near)) return 1;
  return seg_rect(A, B, 1.8, 0.2, 1.2, -2, 0.5, near);
}

/* Closed form: Ks I cos / |Li - P|^2 through the mirror, both legs clear. */
static double planar_E(d3 L, d3 P, d3 m, int *near) {
  d3 Li = d3v(L.x, -L.y, L.z), W, r;
  double t, dd;
  *near = 0;
  if ((P.y > 0) != (L.y > 0)) return 0;      /* behind the plane: not lit by it */
  t = P.y / (P.y - Li.y);
  W = d3add(P, d3mul(d3sub(Li, P), t));
  if (fabs(fabs(W.x) - 2) < 1e-6 || fabs(fabs(W.z) - 2) < 1e-6) *near = 1;
  if (fabs(W.x) >= 2 || fabs(W.z) >= 2) return 0;
  if (blocked(L, W, near) || blocked(W, P, near)) return 0;
  r = d3unit(d3sub(P, Li)); dd = d3dot(d3sub(P, Li), d3sub(P, Li));
  return fmax(0, -d3dot(r, m)) * 0.8 * 2 / dd;
}

static void test_planar(const char *name, d3 L) {
  rscene s; ropts ro = {8, 16};
  char buf[4096];
  int i, j, side, bad = 0, n = 0, lit = 0, near;
  double ww = 0, gw = 0;
  if (!load_text(&s, planar_scene(L.x, L.y, L.z, buf, sizeof buf))) return;
  for (side = 0; side < 3; side++)
    for (i = 0; i <= 60; i++) for (j = 0; j <= 60; j++) {
      d3 P = side == 2 ? d3v(2.5, (L.y > 0 ? 2.9 : -0.98) * (i + 0.5) / 61.0, -3 + 6 * j / 60.0)
                       : d3v(-3 + 6 * i / 60.0, side ? -1 : 3, -3 + 6 * j / 60.0);
      d3 m = side == 2 ? d3v(-1, 0, 0) : d3v(0, side ? 1 : -1, 0);
      double E[3] = {0, 0, 0}, want = planar_E(L, P, m, &near);
      if (near) continue;
      rref_caustic(&s, &ro, P, m, -1, E);
      n++;
      lit += want > 0;
      if (fabs(E[0] - want) > 1e-3 * want + 1e-12) { bad++; ww = want; gw = E[0]; }
    }
  {
    char title[200];
    snprintf(title, sizeof title, "planar: %s (%d points, %d lit, 0.1%%)", name, n, lit);
    t_check(title, bad == 0 && n > 9000 && lit > 200, "expected %.9g got %.9g", ww, gw);
  }
  rref_free(&s);
}

/* ---- paraboloid with the light at its focus ---- */
static void test_parabola(void) {
  rscene s; rimage im; rrender rr; ropts ro = {6, 16};
  int i, j, bad = 0, n = 0, x, y;
  double f = 0.5, rim = 0.8, I = 1, Ks = 0.9, ww = 0, gw = 0, hgt;
  if (!load(&s, "para.nff")) return;
  for (hgt = 1.0; hgt < 3; hgt += 0.9)   /* below the ceiling y = 3 */ {
    for (i = 0; i < 25; i++) for (j = 0; j < 25; j++) {
      d3 P = d3v(-1 + 2 * i / 24.0, hgt, -1 + 2 * j / 24.0), m = d3v(0, -1, 0);
      double E[3] = {0, 0, 0}, rho = hypot(P.x, P.z), want;
      if (fabs(rho - rim) < 1e-3) continue;
      want = rho < rim ? Ks * I / pow(f + rho * rho / (4 * f), 2) : 0;
      rref_caustic(&s, &ro, P, m, -1, E);
      n++;
      if (fabs(E[0] - want) > 1e-3 * want + 1e-12) { bad++; ww = want; gw = E[0]; }
    }
  }
  t_check("paraboloid, light at focus: collimated beam at 1875 points (0.1%)", bad == 0 && n > 1800,
        "expected %.9g got %.9g", ww, gw);
  memset(&rr, 0, sizeof rr); rr.bounces = 1; rr.aa = 1; rr.refl = rref_refl_exact; rr.ctx = &ro;
  rref_render(&s, &rr, 64, 48, &im);
  bad = 0; n = 0;
  for (y = 0; y < im.h; y++) for (x = 0; x < im.w; x++) {
    d3 o, d, P; double want, got, rho;
    if (im.prim[y * im.w + x] != 0) continue;
    rref_camray(&s, im.w, im.h, x + 0.5, y + 0.5, &o, &d);
    P = d3mad(o, d, (3 - o.y) / d.y);
    rho = hypot(P.x, P.z);
    if (fabs(rho - rim) < 1e-3) continue;
    want = rho < rim ? 0.8 / M_PI * Ks * I / pow(f + rho * rho / (4 * f), 2) : 0;
    got = im.refl[(y * im.w + x) * 3];
    n += want > 0;
    if (fabs(got - want) > 1e-3 * want + 1e-9) { bad++; ww = want; gw = got; }
  }
  t_check("paraboloid: image reflected component (0.1%)", bad == 0 && n > 50, "expected %.9g got %.9g", ww, gw);
  rref_image_free(&im); rref_free(&s);
}

int main(int argc, char **argv) {
  if (argc > 1) dir = argv[1];
  test_orient();
  test_coddington("sphere outside", "f 1 1 1 0 1 100000 0 1\ns 0.1 0.2 -0.3 1.3\n");
  test_coddington("sphere inside", "f 1 1 1 0 1 100000 0 1\ns 0.1 0.2 -0.3 -1.3\n");
  test_coddington("cap concave", "f 1 1 1 0 1 100000 0 1\ncap 0 0 0  0.3 1 0.2  2 1.5\n");
  test_coddington("cap convex", "f 1 1 1 0 1 100000 0 1\ncap 0 0 0  0.3 1 0.2  -2 1.5\n");
  test_coddington("dish", "f 1 1 1 0 1 100000 0 1\ndish 0.2 0 0  0 1 0.4  0.6 1.2\n");
  test_coddington("cylinder inside", "f 1 1 1 0 1 100000 0 1\nc 0 0 0 -1  0.2 2 0.1 -1\n");
  test_coddington("cylinder outside", "f 1 1 1 0 1 100000 0 1\nc 0 0 0 1  0.2 2 0.1 1\n");
  test_coddington("cone outside", "f 1 1 1 0 1 100000 0 1\nc 0 0 0 1.2  0.2 2 0.1 0.4\n");
  test_coddington("cone inside", "f 1 1 1 0 1 100000 0 1\nc 0 0 0 -1.2  0.2 2 0.1 -0.4\n");
  test_alhazen(1);
  test_alhazen(0);
  test_flat();
  test_planar("mirror floor under slats, part in shadow", d3v(0.3, 2.2, 0.2));
  test_planar("light at grazing height over the plane", d3v(-2.6, 0.12, 0.3));
  test_planar("light on the other side of the plane (receivers on the far side get nothing)", d3v(0.3, -0.5, 0.2));
  test_parabola();
  return t_finish();
}
