/*
** ltrace -- the baseline the 1992 sketch argues against: light (forward)
** ray tracing of the reflected light, in double precision (test/bench only).
**
**   ltrace [options] scene.nff
**     -n N         photons emitted in all (default 100000), split over every
**                  (light, mirror) pair in proportion to the flux sent into
**                  the cone the mirror's bounding sphere subtends
**     -k K         photons gathered per shaded point (default: M^(2/3)/4
**                  for M stored photons, within 16..4096, so that both the
**                  noise and the blur fall as N grows)
**     -R RADIUS    largest gather radius, world units (default scene/20)
**     -seed S      random seed (default 1; fixed, so runs repeat)
**     -o -c -p -r -aa -b -e -noerode   as for zref
** Photons leave each point light uniformly inside the cone of a mirror,
** count only when that mirror is the first surface they meet (so cones may
** overlap), reflect once (flux times Ks) and are stored on the first
** surface after the mirror when it has a diffuse part.  The image is
** rendered exactly as zref renders it (direct light by shadow rays, mirrors
** by ray-traced reflection), except that the reflected irradiance at a
** shaded point is the photon density: the K nearest photons on surfaces
** facing the same way (normals within 45 degrees) within RADIUS, their
** flux over pi r^2 (r = distance of the K-th, or RADIUS if fewer).
** Prints the photon and render times on stderr and one line on stdout:
**   photons=N stored=M k=K trace_s=T render_s=R total_s=S
*/
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "rref.h"
#include "rimg.h"

typedef struct { d3 p, n; float flux[3]; int axis; } photon;

typedef struct {
  photon *ph; long n, cap;
  int k; double rmax;
} pmap;

static unsigned long long rng_s = 1;
static double urand(void) {           /* xorshift64*, 53-bit uniform [0,1) */
  rng_s ^= rng_s >> 12; rng_s ^= rng_s << 25; rng_s ^= rng_s >> 27;
  return ((rng_s * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
}

static double comp(d3 v, int a) { return a == 0 ? v.x : a == 1 ? v.y : v.z; }

/* Balanced kd-tree in place: the median of [lo,hi) along the widest axis
** sits at the middle, its halves recursively (quickselect). */
static void kd_build(photon *p, long lo, long hi) {
  long mid = (lo + hi) / 2, i, a, b;
  int ax = 0;
  d3 mn = p[lo].p, mx = p[lo].p;
  if (hi - lo <= 1) { if (hi > lo) p[lo].axis = 0; return; }
  for (i = lo; i < hi; i++) {
    mn = d3v(fmin(mn.x, p[i].p.x), fmin(mn.y, p[i].p.y), fmin(mn.z, p[i].p.z));
    mx = d3v(fmax(mx.x, p[i].p.x), fmax(mx.y, p[i].p.y), fmax(mx.z, p[i].p.z));
  }
  if (mx.y - mn.y > mx.x - mn.x) ax = 1;
  if (mx.z - mn.z > comp(mx, ax) - comp(mn, ax)) ax = 2;
  a = lo; b = hi - 1;
  while (a < b) {                      /* quickselect the median */
    double piv = comp(p[(a + b) / 2].p, ax);
    long x = a, y = b;
    while (x <= y) {
      while (comp(p[x].p, ax) < piv) x++;
      while (comp(p[y].p, ax) > piv) y--;
      if (x <= y) { photon t = p[x]; p[x] = p[y]; p[y] = t; x++; y--; }
    }
    if (mid <= y) b = y; else if (mid >= x) a = x; else break;
  }
  p[mid].axis = ax;
  kd_build(p, lo, mid);
  kd_build(p, mid + 1, hi);
}

typedef struct { double d2[4096]; long id[4096]; int n, k; double r2; } heap;

static void heap_push(heap *h, double d2, long id) {
  int i;
  if (h->n < h->k) {
    i = h->n++;
    while (i > 0 && h->d2[(i - 1) / 2] < d2) { h->d2[i] = h->d2[(i - 1) / 2]; h->id[i] = h->id[(i - 1) / 2]; i = (i - 1) / 2; }
    h->d2[i] = d2; h->id[i] = id;
  } else if (d2 < h->d2[0]) {
    int c;
    i = 0;
    for (;;) {                         /* sift the new root down */
      c = 2 * i + 1;
      if (c >= h->n) break;
      if (c + 1 < h->n && h->d2[c + 1] > h->d2[c]) c++;
      if (h->d2[c] <= d2) break;
      h->d2[i] = h->d2[c]; h->id[i] = h->id[c]; i = c;
    }
    h->d2[i] = d2; h->id[i] = id;
  }
  if (h->n == h->k) h->r2 = h->d2[0];
}

static void kd_knn(const photon *p, long lo, long hi, d3 q, d3 m, heap *h) {
  long mid;
  double dx, d2;
  if (hi <= lo) return;
  mid = (lo + hi) / 2;
  dx = comp(q, p[mid].axis) - comp(p[mid].p, p[mid].axis);
  if (dx < 0) kd_knn(p, lo, mid, q, m, h); else kd_knn(p, mid + 1, hi, q, m, h);
  if (dx * dx < h->r2) {
    d3 v = d3sub(p[mid].p, q);
    d2 = d3dot(v, v);
    if (d2 < h->r2 && d3dot(p[mid].n, m) > 0.7071) heap_push(h, d2, mid);
    if (dx < 0) kd_knn(p, mid + 1, hi, q, m, h); else kd_knn(p, lo, mid, q, m, h);
  }
}

static void photon_refl(void *ctx, const rscene *s, d3 P, d3 m, int prim, double E[3]) {
  const pmap *pm = ctx;
  static heap h;
  double area;
  int i;
  (void)s; (void)prim;
  if (pm->n == 0) return;
  h.n = 0; h.k = pm->k; h.r2 = pm->rmax * pm->rmax;
  kd_knn(pm->ph, 0, pm->n, P, m, &h);
  if (h.n == 0) return;
  area = M_PI * (h.n == h.k ? h.d2[0] : pm->rmax * pm->rmax);
  if (area <= 0) return;
  for (i = 0; i < h.n; i++) {
    const photon *ph = &pm->ph[h.id[i]];
    E[0] += ph->flux[0] / area; E[1] += ph->flux[1] / area; E[2] += ph->flux[2] / area;
  }
}

static void store(pmap *pm, d3 p, d3 n, const double f[3]) {
  if (pm->n == pm->cap) {
    pm->cap = pm->cap ? 2 * pm->cap : 4096;
    pm->ph = realloc(pm->ph, (size_t)pm->cap * sizeof *pm->ph);
  }
  pm->ph[pm->n].p = p; pm->ph[pm->n].n = n;
  pm->ph[pm->n].flux[0] = (float)f[0]; pm->ph[pm->n].flux[1] = (float)f[1]; pm->ph[pm->n].flux[2] = (float)f[2];
  pm->n++;
}

/* Emits about N photons over every (light, mirror) pair. */
static void shoot(const rscene *s, long N, pmap *pm) {
  int l, k, c;
  double wsum = 0, w[64 * 64] = {0}, ca[64 * 64] = {0};
  int pairs = 0, pl[64 * 64], pk[64 * 64];
  for (l = 0; l < s->nlights; l++) for (k = 0; k < s->nprims && pairs < 64 * 64; k++) {
    const rprim *p = &s->prims[k];
    double D, cosa, I;
    if (s->mats[p->mat].ks <= 0) continue;
    D = d3len(d3sub(p->bc, s->lpos[l]));
    cosa = D > p->br ? sqrt(1 - (p->br / D) * (p->br / D)) : -1;
    I = (s->lI[l][0] + s->lI[l][1] + s->lI[l][2]) / 3;
    pl[pairs] = l; pk[pairs] = k; ca[pairs] = cosa;
    w[pairs] = I * 2 * M_PI * (1 - cosa);
    wsum += w[pairs]; pairs++;
  }
  for (c = 0; c < pairs; c++) {
    long n = wsum > 0 ? (long)(N * w[c] / wsum + 0.5) : 0, i;
    const rprim *p = &s->prims[pk[c]];
    d3 L = s->lpos[pl[c]], ax, e1, e2;
    double om = 2 * M_PI * (1 - ca[c]), ks = s->mats[p->mat].ks, f[3];
    if (n <= 0) continue;
    ax = d3unit(d3sub(p->bc, L)); e1 = d3perp(ax); e2 = d3cross(ax, e1);
    for (i = 0; i < 3; i++) f[i] = s->lI[pl[c]][i] * om / n * ks;
    for (i = 0; i < n; i++) {
      double ct = 1 - urand() * (1 - ca[c]), st = sqrt(fmax(0, 1 - ct * ct)), ph = 2 * M_PI * urand();
      d3 d = d3add(d3mul(ax, ct), d3add(d3mul(e1, st * cos(ph)), d3mul(e2, st * sin(ph))));
      d3 n0, r, m;
      rhit h, h2;
      const double *kd;
      if (!rref_hit(s, L, d, 0, 1e300, 0, -1, &h) || h.prim != pk[c]) continue;
      if (!rref_mnormal(s, h.prim, h.p, L, &n0)) continue;
      r = d3mad(d, n0, -2 * d3dot(d, n0));
      if (!rref_hit(s, h.p, r, 1e-8 * s->scale, 1e300, 0, -1, &h2)) continue;
      kd = s->mats[s->prims[h2.prim].mat].kd;
      if (kd[0] <= 0 && kd[1] <= 0 && kd[2] <= 0) continue;
      m = d3dot(h2.ng, r) < 0 ? h2.ng : d3mul(h2.ng, -1);
      store(pm, h2.p, m, f);
    }
  }
}

static int usage(void) {
  fprintf(stderr, "usage: ltrace [-n PHOTONS] [-k K] [-R RADIUS] [-seed S] [-o out.pfm|.exr] "
                  "[-c prefix] [-p preview.ppm] [-r WxH] [-aa N] [-b N] [-e K] [-noerode] scene.nff\n");
  return 2;
}

int main(int argc, char **argv) {
  int i;
  long N = 100000;
  double t0, t1, t2, R = -1;
  char err[512];
  rscene s; rimage im; rrender rr; pmap pm; rtool t;
  memset(&rr, 0, sizeof rr); memset(&pm, 0, sizeof pm);
  rr.bounces = 1; rr.aa = 1; rr.refl = photon_refl; rr.ctx = &pm;
  pm.k = 0;
  rtool_init(&t, "ltrace.pfm");
  for (i = 1; i < argc; i++) {
    const char *a = argv[i];
    int k = rtool_arg(&t, &rr, argc, argv, &i);
    if (k < 0) return usage();
    if (k > 0) continue;
    if (!strcmp(a, "-n") && i + 1 < argc) N = atol(argv[++i]);
    else if (!strcmp(a, "-k") && i + 1 < argc) pm.k = atoi(argv[++i]);
    else if (!strcmp(a, "-R") && i + 1 < argc) R = atof(argv[++i]);
    else if (!strcmp(a, "-seed") && i + 1 < argc) rng_s = strtoull(argv[++i], NULL, 10) * 2654435761ULL + 1;
    else return usage();
  }
  if (!t.scene || pm.k < 0 || pm.k > 4096 || N < 0) return usage();
  if (!rref_load(&s, t.scene, err, sizeof err)) { fprintf(stderr, "ltrace: %s\n", err); return 1; }
  if (t.w <= 0 || t.h <= 0) { t.w = s.w; t.h = s.h; }
  if (t.expo < 0) t.expo = s.exposure;
  pm.rmax = R > 0 ? R : s.scale / 20;
  t0 = rtool_now();
  shoot(&s, N, &pm);
  kd_build(pm.ph, 0, pm.n);
  if (pm.k == 0) {          /* k ~ stored^(2/3): bias and noise both fall with N */
    pm.k = (int)(0.25 * pow((double)pm.n, 2.0 / 3.0) + 0.5);
    if (pm.k < 16) pm.k = 16;
    if (pm.k > 4096) pm.k = 4096;
  }
  t1 = rtool_now();
  if (!rref_render(&s, &rr, t.w, t.h, &im)) { fprintf(stderr, "ltrace: out of memory\n"); return 1; }
  t2 = rtool_now();
  rref_masks(&im, t.erode);
  fprintf(stderr, "ltrace: %s %dx%d: %ld photons (%ld stored) in %.3f s, render %.3f s\n",
          t.scene, t.w, t.h, N, pm.n, t1 - t0, t2 - t1);
  printf("photons=%ld stored=%ld k=%d trace_s=%.6f render_s=%.6f total_s=%.6f\n", N, pm.n, pm.k, t1 - t0, t2 - t1, t2 - t0);
  if (!rimg_write_set("ltrace", t.out, t.pre, t.prev, t.w, t.h, im.rgb, im.dir, im.refl,
                      im.mask, t.expo)) return 1;
  free(pm.ph);
  rref_image_free(&im);
  rref_free(&s);
  return 0;
}
