/*
** rflux.c -- the reflected light of a pixel in flux form (rref_flux; see
** rref.h): light traced from each light via each mirror and binned per
** pixel, which is exactly the pixel's box filter of the reflected-light
** radiance that rref_caustic gives per point, as M grows.
**
** Why.  The pixel value is (1/pixel area) times the integral over the
** pixel of kd/pi E(P(x)) dx.  Near a caustic (a fold of the reflected
** wavefront) E is unbounded like 1/sqrt(distance), and a grid of samples
** over the pixel converges like N^-1/2 there.  Changing the variable to
** the rays leaving the light, the same integral is the sum over the rays
** that end in the pixel of their flux times the image area per surface
** area where they land: an integrand that is bounded and smooth, cut by
** the pixel's pre-image, so a grid of rays converges like 1/M and the
** fold costs nothing special.
**
** The rays: for light l and mirror k, the directions of the cone of k's
** bounding sphere seen from l (the whole sphere when l is inside it) on
** an M x M grid made equal-area by the concentric square-to-disc map and
** the equal-area disc-to-spherical-cap map, so every ray carries the
** solid angle Omega / M^2.  A ray counts when its first hit (light rays:
** both sides block) is k, on k's reflecting side; reflected there, its
** first hit Q, on a surface with kd > 0, counts when the light arrives on
** the side the eye sees and the eye ray through Q's image point (x, y)
** first meets that surface at Q (so Q is seen in the pixel).  The pixel
** gets ks * I * Omega/M^2 * kd/pi * dA_image/dA_Q, where dA_image/dA_Q =
** f^2 |m.v| / (|V|^2 (a.v)^3), V = Q - eye, v = V/|V|, a the view axis, f
** the focal length in pixels, m Q's normal.  These are the paths of
** rref_caustic (one mirror bounce, both legs clear), counted by flux.
*/
#include <stdlib.h>
#include <string.h>
#include "rref.h"

/* Concentric map of (a, b) in [-1,1]^2 to the unit disc: radius, angle. */
static void concentric(double a, double b, double *r, double *ph) {
  if (a == 0 && b == 0) { *r = 0; *ph = 0; return; }
  if (fabs(a) > fabs(b)) { *r = a; *ph = M_PI / 4 * b / a; }
  else { *r = b; *ph = M_PI / 2 - M_PI / 4 * a / b; }
  if (*r < 0) { *r = -*r; *ph += M_PI; }
}

typedef struct {
  const rscene *s;
  int w, h;
  const unsigned char *sel;
  double *refl;
  d3 fw, rt, up;                 /* camera frame */
  double th, fpx;                /* tan(half angle), focal length in pixels */
} fctx;

/* The receiver end of one ray: from mirror point W along rd, weight wt[3]
** (ks * I * solid angle per channel). */
static void land(const fctx *f, d3 W, d3 rd, const double wt[3]) {
  const rscene *s = f->s;
  rhit q, e;
  d3 V, v, m, o, d;
  double vz, x, y, px, py, J, dist;
  const double *kd;
  int i, j, c;
  size_t pix;
  if (!rref_hit(s, W, rd, 1e-8 * s->scale, 1e300, 0, -1, &q)) return;
  kd = s->mats[s->prims[q.prim].mat].kd;
  if (kd[0] <= 0 && kd[1] <= 0 && kd[2] <= 0) return;
  V = d3sub(q.p, s->from); dist = d3len(V); v = d3mul(V, 1 / dist);
  vz = d3dot(v, f->fw);
  if (vz <= 0) return;
  m = d3dot(q.ng, v) < 0 ? q.ng : d3mul(q.ng, -1);
  if (d3dot(rd, m) >= 0) return;             /* lit from the unseen side */
  x = d3dot(v, f->rt) / vz; y = d3dot(v, f->up) / vz;
  px = (x / f->th * f->h + f->w) / 2; py = (1 - y / f->th) * f->h / 2;
  if (!(px >= 0 && px < f->w && py >= 0 && py < f->h)) return;
  i = (int)px; j = (int)py;
  pix = (size_t)j * f->w + i;
  if (!f->sel[pix]) return;
  rref_camray(s, f->w, f->h, px, py, &o, &d);
  if (!rref_hit(s, o, d, s->hither / d3dot(d, f->fw), 1e300, 1, -1, &e) ||
      e.prim != q.prim || d3len(d3sub(e.p, q.p)) > 1e-7 * s->scale) return;
  J = f->fpx * f->fpx * fabs(d3dot(m, v)) / (dist * dist * vz * vz * vz);
  for (c = 0; c < 3; c++) f->refl[3 * pix + c] += wt[c] * kd[c] / M_PI * J;
}

/* The M x M rays of light l via mirror k. */
static void fan(const fctx *f, int l, int k, int M) {
  const rscene *s = f->s;
  const rprim *p = &s->prims[k];
  d3 L = s->lpos[l], A = d3sub(p->bc, L), t1, t2;
  double D = d3len(A), cmin, om, ks = s->mats[p->mat].ks, wt[3];
  int a, b, c;
  if (D <= 0) return;
  A = d3mul(A, 1 / D);
  cmin = D > p->br ? sqrt(1 - (p->br / D) * (p->br / D)) : -1;
  om = 2 * M_PI * (1 - cmin);
  t1 = d3perp(A); t2 = d3cross(A, t1);
  for (c = 0; c < 3; c++) wt[c] = ks * s->lI[l][c] * om / ((double)M * M);
  for (a = 0; a < M; a++) for (b = 0; b < M; b++) {
    double r, ph, u, st;
    d3 dir, n, rd;
    rhit hm;
    concentric(2 * (a + 0.5) / M - 1, 2 * (b + 0.5) / M - 1, &r, &ph);
    u = 1 - r * r * (1 - cmin);
    st = sqrt(fmax(0, 1 - u * u));
    dir = d3add(d3mul(A, u), d3add(d3mul(t1, st * cos(ph)), d3mul(t2, st * sin(ph))));
    if (!rref_hit(s, L, dir, 1e-8 * s->scale, 1e300, 0, -1, &hm) || hm.prim != k) continue;
    if (!rref_mnormal(s, k, hm.p, L, &n)) continue;
    rd = d3mad(dir, n, -2 * d3dot(dir, n));
    land(f, hm.p, rd, wt);
  }
}

void rref_flux(const rscene *s, int w, int h, int M, const unsigned char *sel,
               double *refl) {
  fctx f;
  int l, k;
  f.s = s; f.w = w; f.h = h; f.sel = sel; f.refl = refl;
  f.fw = d3unit(d3sub(s->at, s->from));
  f.rt = d3unit(d3cross(f.fw, s->up)); f.up = d3cross(f.rt, f.fw);
  f.th = tan(0.5 * s->angle * M_PI / 180);
  f.fpx = h / (2 * f.th);
  memset(refl, 0, (size_t)w * h * 3 * sizeof(double));
  for (k = 0; k < s->nprims; k++) {
    if (s->mats[s->prims[k].mat].ks <= 0) continue;
    for (l = 0; l < s->nlights; l++) fan(&f, l, k, M);
  }
}
