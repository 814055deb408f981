/*
** test_tess.c -- tests of the polygon triangulation (tess_ears, src/tess.c).
**   1. tess_ears gives exactly the triangles, in the same order, of the
**      plain quadratic ear clipping it replaced (reference below, the old
**      code of tess.c): random star-shaped and self-intersecting polygons,
**      small integer grids (collinear and repeated vertices), all points
**      on a line, both orientations, tiny and huge coordinates (to 2^30:
**      the grid's reduced coordinates), 3 to 400 vertices.
**   2. the 100,000-vertex polygon of test/bigpoly.py (a circle, as 'pp'):
**      scn_parse + tess_build give its 99,998 triangles, and tess_ears's
**      work (grid nodes and vertices visited) stays below 40 n log2 n --
**      the quadratic clipping made about n^2 / 2 = 5e9 tests.  The time
**      is printed for information, not checked (shared machines).
**   3. out of memory: -1, nothing leaked.
**   4. adaptive tessellation (tess_build_opts, seg.c): on spheres, dishes,
**      caps and cones of several shapes, every two facets that share an
**      edge, and every facet and its own vertex normals, differ by at most
**      the bound (tesserr; 6 times it, at most 45, on a convex or diffuse
**      surface; plus
**      0.05 degrees of rounding), at several bounds; the
**      check fails on a uniform tess=8 at a bound of 8 degrees (it can
**      fail); the counts per primitive class add up; a primitive seen from
**      afar gets fewer triangles than seen from near, a mirror no fewer
**      than the same shape diffuse; the budget (maxtris) holds.
**   5. curved pp patches (pch.c): a sphere of 32 exact patches (an
**      octahedron's faces split in four) is cut into parts whose every
**      vertex lies on the sphere (within 0.05% of R) with the radial
**      normal (0.05 degrees), every part's centroid within 1% of R of it
**      (the flat patches' lie up to 16% inside), every edge shared by
**      exactly two parts (no crack, no T-junction), one reflector of 32
**      primitives, K's tangential terms -1/R within 10%; with views the
**      parts follow the chord bound (a far view: fewer).
** C99 (test code).
*/
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <time.h>
#include "tess.h"
#include "seg.h"
#include "plat.h"
#include "tgroup.h"

#define M_PI 3.14159265358979323846

/* ---- the reference: tess.c's ear clipping before tess_ears ---- */
static int ref_orient(fx ax, fx ay, fx bx, fx by, fx cx, fx cy)
{
  long long a = (long long)(bx - ax) * (cy - ay), b = (long long)(by - ay) * (cx - ax);
  return a == b ? 0 : a > b ? 1 : -1;
}

static int ref_ears(const fx *X, const fx *Y, int nv, int sgn, int *tri)
{
  int *idx = malloc(sizeof(int) * nv), cnt = nv, i, guard = 0, nt = 0;
  for (i = 0; i < nv; i++) idx[i] = i;
#define EMIT(a, b, c) (tri[3 * nt] = (a), tri[3 * nt + 1] = (b), tri[3 * nt + 2] = (c), nt++)
  while (cnt > 3) {
    int found = 0;
    for (i = 0; i < cnt && !found; i++) {
      int ia = idx[(i + cnt - 1) % cnt], ib = idx[i], ic = idx[(i + 1) % cnt], j, inside = 0;
      if (ref_orient(X[ia], Y[ia], X[ib], Y[ib], X[ic], Y[ic]) * sgn <= 0) continue;
      for (j = 0; j < cnt && !inside; j++) {
        int q = idx[j];
        if (q == ia || q == ib || q == ic) continue;
        if (ref_orient(X[ia], Y[ia], X[ib], Y[ib], X[q], Y[q]) * sgn >= 0 &&
            ref_orient(X[ib], Y[ib], X[ic], Y[ic], X[q], Y[q]) * sgn >= 0 &&
            ref_orient(X[ic], Y[ic], X[ia], Y[ia], X[q], Y[q]) * sgn >= 0)
          inside = 1;
      }
      if (inside) continue;
      EMIT(ia, ib, ic);
      for (j = i; j < cnt - 1; j++) idx[j] = idx[j + 1];
      cnt--;
      found = 1;
    }
    if (!found) {
      for (i = 1; i + 1 < cnt; i++) EMIT(idx[0], idx[i], idx[i + 1]);
      cnt = 0;
    }
    if (++guard > nv * 2) break;
  }
  if (cnt == 3) EMIT(idx[0], idx[1], idx[2]);
#undef EMIT
  free(idx);
  return nt;
}

static unsigned long long rng = 88172645463325252ULL;
static long rr(long lo, long hi)    /* uniform in [lo, hi] */
{
  rng ^= rng << 13; rng ^= rng >> 7; rng ^= rng << 17;
  return lo + (long)(rng % (unsigned long long)(hi - lo + 1));
}

/* One random polygon of n vertices, kind 0..5, coordinates up to amp. */
static void make_poly(int kind, int n, long amp, fx *X, fx *Y)
{
  int i;
  for (i = 0; i < n; i++) {
    double a = 2 * M_PI * i / n, r;
    switch (kind) {
    case 0:                               /* star-shaped, simple */
      r = amp * (0.2 + 0.8 * rr(0, 1000) / 1000.0);
      X[i] = (fx)(r * cos(a)); Y[i] = (fx)(r * sin(a));
      break;
    case 1:                               /* random points: self-intersecting */
      X[i] = (fx)rr(-amp, amp); Y[i] = (fx)rr(-amp, amp);
      break;
    case 2:                               /* small integer grid: collinear, repeats */
      X[i] = (fx)(rr(0, 4) * (amp / 4)); Y[i] = (fx)(rr(0, 4) * (amp / 4));
      break;
    case 3:                               /* star on a coarse grid */
      r = rr(1, 3) * (amp / 3);
      X[i] = (fx)(r * cos(a) / (amp / 4)) * (amp / 4); Y[i] = (fx)(r * sin(a) / (amp / 4)) * (amp / 4);
      break;
    case 4:                               /* comb: long thin teeth */
      X[i] = (fx)((i / 2) * (2 * amp / n));
      Y[i] = (fx)(i % 2 ? amp : -amp + rr(0, amp / 8));
      if (i >= n / 2 * 2 - 1) Y[i] = -2 * amp;
      break;
    default:                              /* all on one line, some repeated */
      X[i] = (fx)rr(-amp, amp); Y[i] = X[i] / 2;
      break;
    }
  }
}

static void test_same(void)
{
  static const long amps[] = { 3, 1000, 65536L * 30, 1L << 29 };   /* differences < 2^31 */
  grp g;
  int it;
  g_begin(&g, "tess_ears = the quadratic ear clipping, triangle for triangle");
  for (it = 0; it < 6000; it++) {
    int kind = it % 6, n = (int)(it % 97 == 0 ? rr(200, 400) : rr(3, 60));
    long amp = amps[rr(0, 3)];
    int sgn = rr(0, 1) ? 1 : -1, na, nb;
    fx *X = malloc(sizeof(fx) * n), *Y = malloc(sizeof(fx) * n);
    int *ta = malloc(sizeof(int) * 3 * n), *tb = malloc(sizeof(int) * 3 * n);
    if (kind == 4 && amp < 1000) amp = 1000;
    make_poly(kind, n, amp, X, Y);
    na = ref_ears(X, Y, n, sgn, ta);
    nb = tess_ears(X, Y, n, sgn, tb, 0);
    g_ok(&g, na == nb && na == n - 2 && memcmp(ta, tb, sizeof(int) * 3 * na) == 0,
         "kind %d n %d amp %ld sgn %d: %d vs %d triangles, differ", kind, n, amp, sgn, na, nb);
    free(X); free(Y); free(ta); free(tb);
  }
  g_ok(&g, plat_inuse() == 0, "%lu bytes leaked", plat_inuse());
  g_end(&g);
}

/* ---- the big polygon: test/bigpoly.py's scene, made here the same way ---- */
static char *bigpoly_text(int n, long *len)
{
  size_t cap = (size_t)n * 64 + 1024, k = 0;
  char *t = malloc(cap);
  int i;
  k += snprintf(t + k, cap - k, "v\nfrom 0 -6 2\nat 0 0 0.5\nup 0 0 1\nangle 40\nhither 0.01\n"
                "resolution 64 64\nlight 1 -2 3 5 5 5\nf 0.8 0.8 0.8 0.8 0 100000 0 0\npp %d\n", n);
  for (i = 0; i < n; i++) {
    double a = 2 * M_PI * i / n;
    k += snprintf(t + k, cap - k, "%.6f %.6f 1 0 0 1\n", cos(a), sin(a));
  }
  *len = (long)k;
  return t;
}

static double now(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static void test_big(void)
{
  const int n = 100000;
  long len, work = 0;
  char *text = bigpoly_text(n, &len), err[256];
  scn_scene s;
  tess_mesh m;
  grp g;
  int ok, i, nt;
  double t0, t1, bound = 40.0 * n * log2(n);
  g_begin(&g, "100,000-vertex polygon: triangles, work below 40 n log2 n");
  ok = scn_parse(&s, "bigpoly", text, len, err, sizeof err);
  g_ok(&g, ok && s.nverts == n, "%s", err);
  if (ok) {
    fx *X = malloc(sizeof(fx) * n), *Y = malloc(sizeof(fx) * n);
    int *tri = malloc(sizeof(int) * 3 * n);
    for (i = 0; i < n; i++) { X[i] = s.verts[i].p.x; Y[i] = s.verts[i].p.y; }
    t0 = now();
    nt = tess_ears(X, Y, n, 1, tri, &work);
    t1 = now();
    printf("  tess_ears on %d vertices: %.3f s, work %ld (%.1f n log2 n)\n", n, t1 - t0,
           work, work / (n * log2(n)));
    g_ok(&g, nt == n - 2 && work > n && work < bound, "%d triangles, work %ld", nt, work);
    t0 = now();
    ok = tess_build(&s, 8, &m);
    t1 = now();
    printf("  tess_build: %.3f s, %d triangles, %d dropped\n", t1 - t0, m.ntris, m.ndropped);
    g_ok(&g, ok && m.ntris + m.ndropped == n - 2 && m.ntris > n - 100, "%d + %d triangles",
         m.ntris, m.ndropped);
    tess_free(&m);
    free(X); free(Y); free(tri);
  }
  scn_free(&s);
  free(text);
  g_ok(&g, plat_inuse() == 0, "%lu bytes leaked", plat_inuse());
  g_end(&g);
}

static void test_oom(void)
{
  fx X[5] = { 0, 4, 4, 2, 0 }, Y[5] = { 0, 0, 4, 2, 4 };
  int tri[9], nt;
  grp g;
  g_begin(&g, "tess_ears out of memory");
  plat_fail_after(1);
  nt = tess_ears(X, Y, 5, 1, tri, 0);
  plat_fail_after(0);
  g_ok(&g, nt == -1 && plat_inuse() == 0, "%d, %lu bytes in use", nt, plat_inuse());
  {
    int ref[9];
    nt = tess_ears(X, Y, 5, 1, tri, 0);
    g_ok(&g, nt == 3 && ref_ears(X, Y, 5, 1, ref) == 3 && !memcmp(tri, ref, sizeof tri),
         "%d triangles", nt);
  }
  g_end(&g);
}

/* ---- adaptive tessellation: the normal-error bound ---- */

static double ang_deg(v3 a, v3 b)
{
  double ax = a.x / 65536.0, ay = a.y / 65536.0, az = a.z / 65536.0;
  double bx = b.x / 65536.0, by = b.y / 65536.0, bz = b.z / 65536.0;
  double d = (ax * bx + ay * by + az * bz) /
             sqrt((ax * ax + ay * ay + az * az) * (bx * bx + by * by + bz * bz));
  if (d > 1) d = 1;
  if (d < -1) d = -1;
  return acos(d) * 180 / M_PI;
}

typedef struct edge_rec { int a, b, tri; } edge_rec;

static int edge_cmp(const void *x, const void *y)
{
  const edge_rec *p = x, *q = y;
  if (p->a != q->a) return p->a < q->a ? -1 : 1;
  if (p->b != q->b) return p->b < q->b ? -1 : 1;
  return p->tri - q->tri;
}

/* Per primitive, the largest angle between two of its facets sharing an
** edge (vertices merged by index: grids repeat none but poles and
** apexes) and between a facet and its vertex normals, the worst of both
** as a multiple of that primitive's bound bnd[prim]; fa, va: the worst
** angles themselves (of the worst primitive). */
static double worst_ratio(const tess_mesh *m, const double *bnd, double *fa, double *va)
{
  edge_rec *e = malloc(sizeof(edge_rec) * 3 * (m->ntris + 1));
  int i, k, ne = 0;
  double worst = 0;
  *fa = *va = 0;
  for (i = 0; i < m->ntris; i++)
    for (k = 0; k < 3; k++) {
      int a = m->tris[i].v[k], b = m->tris[i].v[(k + 1) % 3];
      double d = ang_deg(m->tris[i].n, m->verts[a].n), r = d / bnd[m->tris[i].prim];
      if (r > worst) { worst = r; *va = d; }
      e[ne].a = a < b ? a : b; e[ne].b = a < b ? b : a; e[ne].tri = i; ne++;
    }
  qsort(e, ne, sizeof *e, edge_cmp);
  for (i = 0; i + 1 < ne; i++) {
    const tess_tri *t = &m->tris[e[i].tri], *u = &m->tris[e[i + 1].tri];
    double d, r;
    if (e[i].a != e[i + 1].a || e[i].b != e[i + 1].b || t->prim != u->prim) continue;
    d = ang_deg(t->n, u->n);
    r = d / bnd[t->prim];
    if (r > worst) { worst = r; *fa = d; }
  }
  free(e);
  return worst;
}

/* Mirrors: concave ones (the inside sphere, the dishes, the concave cap,
** the inside cylinder) are held to the bound, the convex ones to 6 times
** it (at most 45 degrees); the diffuse sphere last, to 6 times it. */
static const char *bound_scene =
  "v\nfrom 0 -12 3\nat 0 0 0.5\nup 0 0 1\nangle 40\nhither 0.01\n"
  "resolution 64 64\nlight 1 -2 3 5 5 5\nf 1 1 1 0 0.9 100000 0 0\n"
  "s -3 0 1 1\n"                          /* sphere, outside: convex */
  "s 3 0 1 -0.7\n"                        /* sphere, inside: concave */
  "dish 0 3 0  0 0 1  0.5 1.5\n"           /* deep dish: tilt 56 degrees */
  "dish 0 -3 0  0 0 1  2 1\n"              /* shallow */
  "cap 2 2 0  0 0 1  1 1\n"                /* hemisphere, concave */
  "cap -2 -2 0  0 0 1  -3 1\n"             /* convex, flat */
  "c 0 0 2 0.5  0 0 3 0.1\n"               /* cone, convex */
  "c 4 4 0 -0.3  4 4 2 -0.3\n"             /* cylinder, inside: concave */
  "f 0.8 0.8 0.8 0.8 0 100000 0 0\n"
  "s -4 -4 1 0.5\n";                      /* diffuse sphere */
static const int bound_concave[10] = { 0, 1, 1, 1, 1, 0, 0, 1, 0 };

static int load(scn_scene *s, const char *text)
{
  char err[256];
  int ok = scn_parse(s, "bound", text, (long)strlen(text), err, sizeof err);
  if (!ok) printf("  %s\n", err);
  return ok;
}

static void test_bound(void)
{
  static const double bounds[] = { 2, 4, 8, 11 };
  scn_scene s;
  tess_mesh m;
  seg_opts o;
  grp g;
  int i, ok, k;
  double fa, va, w, bnd[9];
  g_begin(&g, "adaptive tessellation: facet normals within the bound");
  ok = load(&s, bound_scene);
  g_ok(&g, ok && s.nprims == 9, "scene");
  for (i = 0; ok && i < 4; i++) {
    long sum = 0;
    for (k = 0; k < 9; k++) bnd[k] = bound_concave[k] ? bounds[i] : 6 * bounds[i] > 45 ? 45 : 6 * bounds[i];
    o.n = 0; o.err = (fx)(bounds[i] * 65536); o.views = 0; o.nviews = 0; o.maxtris = 1L << 22;
    g_ok(&g, tess_build_opts(&s, &o, &m), "out of memory");
    w = worst_ratio(&m, bnd, &fa, &va);
    printf("  tesserr=%g: %d triangles, worst %.3f of the bound (neighbours %.2f, facet vs "
           "vertex normal %.2f degrees)\n", bounds[i], m.ntris, w, fa, va);
    /* 0.05 degrees of rounding */
    g_ok(&g, w <= 1 + 0.05 / bounds[i], "bound %g: %.3f of it (%.3f, %.3f degrees)",
         bounds[i], w, fa, va);
    for (k = 0; k <= SCN_CAP; k++) sum += m.nclass[k];
    g_ok(&g, sum == m.ntris && m.nclass[SCN_SPHERE] > 0 && m.nclass[SCN_DISH] > 0 &&
         m.nclass[SCN_CAP] > 0 && m.nclass[SCN_CONE] > 0 && m.nclass[SCN_POLY] == 0,
         "classes add to %ld of %d", sum, m.ntris);
    tess_free(&m);
  }
  /* the check can fail: a uniform 8 segments are coarser than 8 degrees */
  if (ok) {
    for (k = 0; k < 9; k++) bnd[k] = 8;
    g_ok(&g, tess_build(&s, 8, &m), "out of memory");
    w = worst_ratio(&m, bnd, &fa, &va);
    g_ok(&g, w > 1.1, "tess=8: only %.2f of 8 degrees", w);
    tess_free(&m);
  }
  scn_free(&s);
  g_ok(&g, plat_inuse() == 0, "%lu bytes leaked", plat_inuse());
  g_end(&g);
}

/* Sized by the views: far is coarser than near, a mirror no coarser than
** the same surface diffuse, the budget holds. */
static void test_views(void)
{
  scn_scene s;
  tess_mesh m;
  seg_opts o;
  seg_view v;
  grp g;
  int nu, nv, nu2, nv2, ok;
  g_begin(&g, "adaptive tessellation: sized by the views, within the budget");
  ok = load(&s, "v\nfrom 0 -6 2\nat 0 0 0.5\nup 0 0 1\nangle 40\nhither 0.01\n"
            "resolution 64 64\nlight 1 -2 3 5 5 5\nf 0.8 0.8 0.8 0.8 0 100000 0 0\n"
            "s 0 0 0 -0.2\ns 0 0 0 -1\nf 1 1 1 0 0.9 100000 0 0\ns 0 0 0 -0.2\n"
            "s 0 0 0 -1\n");
  g_ok(&g, ok, "scene");
  if (ok) {
    o.n = 0; o.err = FX_INT(2); o.views = &v; o.nviews = 1; o.maxtris = 1L << 22;
    v.eye = v3_make(0, -FX_INT(20), 0); v.f = FX_INT(100);
    seg_counts(&s, &o, 0, &nu, &nv);
    seg_counts(&s, &o, 1, &nu2, &nv2);
    g_ok(&g, nu < nu2 && nv < nv2 && nu >= 8 && nv >= 2, "small %dx%d, large %dx%d",
         nu, nv, nu2, nv2);
    seg_counts(&s, &o, 2, &nu2, &nv2);
    g_ok(&g, nu2 >= nu && nv2 >= nv && nu2 * nv2 > nu * nv, "mirror %dx%d, diffuse %dx%d",
         nu2, nv2, nu, nv);
    v.eye = v3_make(0, -FX_INT(2), 0);
    seg_counts(&s, &o, 3, &nu, &nv);
    g_ok(&g, nu >= 192 && nv >= 96, "near: %dx%d, under the bound's 192x96", nu, nv);
    o.nviews = 0;
    seg_counts(&s, &o, 3, &nu, &nv);
    g_ok(&g, nu == 192 && nv == 96, "no view: %dx%d, the bound's 192x96", nu, nv);
    seg_counts(&s, &o, 1, &nu, &nv);
    g_ok(&g, nu == 32 && nv == 16, "no view, diffuse: %dx%d, 6 times the bound's 32x16",
         nu, nv);
    o.maxtris = 5000;
    g_ok(&g, tess_build_opts(&s, &o, &m), "out of memory");
    g_ok(&g, m.ntris <= 5000 && m.ntris > 1000, "budget 5000: %d triangles", m.ntris);
    tess_free(&m);
    o.maxtris = 1L << 22; o.n = 16;
    seg_counts(&s, &o, 0, &nu, &nv);
    g_ok(&g, nu == 16 && nv == 8, "tess=16: %dx%d", nu, nv);
  }
  scn_free(&s);
  g_ok(&g, plat_inuse() == 0, "%lu bytes leaked", plat_inuse());
  g_end(&g);
}


/* ---- curved patches: a sphere of 32 pp patches ---- */
static void oct_point(int f, double a, double b, double c, double *p)
{
  /* octant f: signs of x, y, z; barycentrics on its face, then normalised */
  double v[3] = { a * (f & 1 ? -1 : 1), b * (f & 2 ? -1 : 1), c * (f & 4 ? -1 : 1) };
  double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  int k;
  for (k = 0; k < 3; k++) p[k] = v[k] / l;
}

static char *patch_sphere(const double *C, double R)
{
  static const double t[4][3][3] = {
    { { 1, 0, 0 }, { .5, .5, 0 }, { .5, 0, .5 } }, { { .5, .5, 0 }, { 0, 1, 0 }, { 0, .5, .5 } },
    { { .5, 0, .5 }, { 0, .5, .5 }, { 0, 0, 1 } }, { { .5, .5, 0 }, { 0, .5, .5 }, { .5, 0, .5 } } };
  char *s = malloc(16384), *q = s;
  int f, k, j;
  q += sprintf(q, "v\nfrom 0 -6 2\nat 0 0 0\nup 0 0 1\nangle 40\nhither 0.01\n"
               "resolution 64 64\nl 3 -3 5\nf 1 1 1 0.1 0.9 100000 0 0\n");
  for (f = 0; f < 8; f++)
    for (k = 0; k < 4; k++) {
      q += sprintf(q, "pp 3\n");
      for (j = 0; j < 3; j++) {
        int jj = (f == 0 || f == 3 || f == 5 || f == 6) ? j : 2 - j;   /* outward order */
        double n[3];
        oct_point(f, t[k][jj][0], t[k][jj][1], t[k][jj][2], n);
        q += sprintf(q, "%.9f %.9f %.9f %.9f %.9f %.9f\n", C[0] + R * n[0], C[1] + R * n[1],
                     C[2] + R * n[2], n[0], n[1], n[2]);
      }
    }
  return s;
}

static double fxd(fx a) { return a / 65536.0; }

typedef struct pedge { fx a[3], b[3]; } pedge;
static int sedge_cmp(const void *x, const void *y)
{
  return memcmp(x, y, sizeof(pedge));
}

/* Every edge (its ends by position, in one order) used exactly twice. */
static long odd_edges(const tess_mesh *m)
{
  pedge *e = malloc((size_t)m->ntris * 3 * sizeof *e);
  long n = 0, bad = 0, i, j;
  int t, k;
  for (t = 0; t < m->ntris; t++)
    for (k = 0; k < 3; k++) {
      v3 a = m->verts[m->tris[t].v[k]].p, b = m->verts[m->tris[t].v[(k + 1) % 3]].p, c;
      if (memcmp(&a, &b, sizeof a) > 0) { c = a; a = b; b = c; }
      memset(&e[n], 0, sizeof e[n]);
      e[n].a[0] = a.x; e[n].a[1] = a.y; e[n].a[2] = a.z;
      e[n].b[0] = b.x; e[n].b[1] = b.y; e[n].b[2] = b.z;
      n++;
    }
  qsort(e, (size_t)n, sizeof *e, sedge_cmp);
  for (i = 0; i < n; i = j) {
    for (j = i + 1; j < n && !sedge_cmp(&e[i], &e[j]); j++) {}
    if (j - i != 2) bad++;
  }
  free(e);
  return bad;
}

static void sphere_check(grp *g, const tess_mesh *m, const double *C, double R, double *wc,
                         int check)
{
  double wv = 0, wn = 0, wk = 0;
  int i, t, k;
  *wc = 0;
  for (i = 0; i < m->nverts; i++) {
    const tess_vert *v = &m->verts[i];
    double d[3] = { fxd(v->p.x) - C[0], fxd(v->p.y) - C[1], fxd(v->p.z) - C[2] };
    double l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    /* the angle from the cross product: acos of a dot near 1 would
    ** show the normal's 16.16 length error as tenths of a degree */
    double nx = fxd(v->n.x), ny = fxd(v->n.y), nz = fxd(v->n.z);
    double cx = d[1] * nz - d[2] * ny, cy = d[2] * nx - d[0] * nz, cz = d[0] * ny - d[1] * nx;
    double c = sqrt(cx * cx + cy * cy + cz * cz) / (l * sqrt(nx * nx + ny * ny + nz * nz));
    /* t.K.t on a tangent t: -1/R */
    double tt[3] = { -d[1], d[0], 0 }, tl = sqrt(d[0] * d[0] + d[1] * d[1]), kt;
    if (fabs(l / R - 1) > wv) wv = fabs(l / R - 1);
    if (asin(c > 1 ? 1 : c) * 180 / M_PI > wn) wn = asin(c > 1 ? 1 : c) * 180 / M_PI;
    if (tl < 0.1 * R) continue;
    for (k = 0; k < 3; k++) tt[k] /= tl;
    kt = tt[0] * tt[0] * fxd(v->k[TK_XX]) + tt[1] * tt[1] * fxd(v->k[TK_YY]) +
         2 * tt[0] * tt[1] * fxd(v->k[TK_XY]);
    if (fabs(kt * R + 1) > wk) wk = fabs(kt * R + 1);
  }
  for (t = 0; t < m->ntris; t++) {
    double p[3] = { 0, 0, 0 }, l;
    for (k = 0; k < 3; k++) {
      p[0] += fxd(m->verts[m->tris[t].v[k]].p.x) / 3 - C[0] / 3;
      p[1] += fxd(m->verts[m->tris[t].v[k]].p.y) / 3 - C[1] / 3;
      p[2] += fxd(m->verts[m->tris[t].v[k]].p.z) / 3 - C[2] / 3;
    }
    l = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    if (1 - l / R > *wc) *wc = 1 - l / R;
  }
  if (check) {
    g_ok(g, wv < 5e-4, "a vertex %.5f of R off the sphere", wv);
    g_ok(g, wn < 0.05, "a vertex normal %.3f degrees off the radius", wn);
    g_ok(g, wk < 0.1, "t.K.t %.3f of 1/R off -1/R", wk);
  }
  printf("  %d parts, vertices within %.6f of R, normals %.4f degrees, t.K.t %.4f of 1/R, "
         "centroids %.4f of R inside\n", m->ntris, wv, wn, wk, *wc);
}

static void test_patch(void)
{
  static const double C0[3] = { 0.25, -0.5, 0.75 };
  double C[3] = { 0, 0, 0 }, R;
  char *text = patch_sphere(C0, 0.5);
  scn_scene s;
  tess_mesh m;
  seg_opts o;
  seg_view v;
  grp g;
  double wc;
  int ok, near;
  g_begin(&g, "curved pp patches: a sphere of 32 cut onto the sphere, no cracks");
  ok = load(&s, text);
  free(text);
  g_ok(&g, ok && s.nprims == 32, "scene");
  if (ok) {
    int i;
    /* the sphere in canonical units (scn.h): its vertices' mean and distance */
    for (i = 0; i < s.nverts; i++) {
      C[0] += fxd(s.verts[i].p.x) / s.nverts;
      C[1] += fxd(s.verts[i].p.y) / s.nverts;
      C[2] += fxd(s.verts[i].p.z) / s.nverts;
    }
    R = sqrt(pow(fxd(s.verts[0].p.x) - C[0], 2) + pow(fxd(s.verts[0].p.y) - C[1], 2) +
             pow(fxd(s.verts[0].p.z) - C[2], 2));
    o.n = 0; o.err = FX_INT(2); o.views = 0; o.nviews = 0; o.maxtris = 1L << 22;
    g_ok(&g, tess_build_opts(&s, &o, &m), "out of memory");
    g_ok(&g, m.ntris > 32 * 4, "%d parts of 32 patches", m.ntris);
    sphere_check(&g, &m, C, R, &wc, 1);
    g_ok(&g, wc < 0.01, "a part's centroid %.4f of R inside the sphere", wc);
    g_ok(&g, odd_edges(&m) == 0, "%ld edges not shared by exactly two parts", odd_edges(&m));
    g_ok(&g, m.nrefl == 1 && m.refl_nprims[0] == 32, "%d reflectors (%d primitives)",
         m.nrefl, m.nrefl ? m.refl_nprims[0] : 0);
    tess_free(&m);
    /* views: the chord bound; a near eye cuts finer than a far one */
    o.views = &v; o.nviews = 1; v.f = FX_INT(200);
    v.eye = v3_make(0, -FX_INT(3), 0);
    g_ok(&g, tess_build_opts(&s, &o, &m), "out of memory");
    near = m.ntris;
    g_ok(&g, odd_edges(&m) == 0, "near view: %ld edges not shared by two", odd_edges(&m));
    tess_free(&m);
    v.eye = v3_make(0, -FX_INT(300), 0);
    g_ok(&g, tess_build_opts(&s, &o, &m), "out of memory");
    g_ok(&g, m.ntris < near && m.ntris >= 32, "far %d parts, near %d", m.ntris, near);
    tess_free(&m);
    /* the check can fail: tess=3 (120 degrees a part) leaves the patches
    ** flat, their centroids far inside */
    o.n = 3;
    g_ok(&g, tess_build_opts(&s, &o, &m), "out of memory");
    sphere_check(&g, &m, C, R, &wc, 0);
    g_ok(&g, m.ntris == 32 && wc > 0.1, "tess=3: %d parts, centroids %.4f of R inside",
         m.ntris, wc);
    tess_free(&m);
  }
  scn_free(&s);
  g_ok(&g, plat_inuse() == 0, "%lu bytes leaked", plat_inuse());
  g_end(&g);
}

int main(void)
{
  test_same();
  test_oom();
  test_big();
  test_bound();
  test_views();
  test_patch();
  return t_finish();
}
