/*
** test_shd.c -- shd_lit's exact edge test (src/shd.c) against the exact
** answer: the segment from P to the light met with every triangle of the
** mesh in doubles (C99 + libm; run from the repository root).
**
**  graze-floor   test/shd/graze.nff (a wall 0.15 high lit at 4 degrees):
**                floor points on a 0.02 grid over the wall's shadow and
**                around it, at 256 and 512 texels: shd_lit agrees with the
**                exact answer at every point farther than 0.01 from a
**                shadow edge (the points 0.01 off each way agree).  The
**                scene has shadowed points nearer the light than the
**                wall by less than the old grazing bias (5.4% of the
**                depth): the group needs 200 of them, which the old
**                shadow test (a bias alone) called lit.
**  graze-ball    the ball's light side, points inside facets whose facet
**                normal faces the light (cos > 0.2): lit (no acne); and
**                the floor in the ball's shadow: agrees.
**  no-exact      the same floor points with the exact test's candidates
**                taken away (no mesh adjacency, every stored id a ball
**                triangle): over 100 wrong, so the groups above test the
**                exact path.
*/
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "scn.h"
#include "tess.h"
#include "shd.h"
#include "plat.h"
#include "tgroup.h"

#define ULP (1.0 / 65536.0)

typedef struct d3 { double x, y, z; } d3;
static d3 dv(double x, double y, double z) { d3 a = { x, y, z }; return a; }
static d3 D(v3 a) { return dv(a.x * ULP, a.y * ULP, a.z * ULP); }
static fx X(double a) { return (fx)lround(a * 65536.0); }
static v3 V(d3 a) { return v3_make(X(a.x), X(a.y), X(a.z)); }
static d3 sub(d3 a, d3 b) { return dv(a.x - b.x, a.y - b.y, a.z - b.z); }
static d3 add(d3 a, d3 b) { return dv(a.x + b.x, a.y + b.y, a.z + b.z); }
static d3 mul(d3 a, double s) { return dv(a.x * s, a.y * s, a.z * s); }
static double dot(d3 a, d3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static double len(d3 a) { return sqrt(dot(a, a)); }
static d3 cross(d3 a, d3 b)
{
  return dv(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}

static scn_scene S;
static tess_mesh M;
static d3 Ld;

/* The exact answer: does the segment P L meet a triangle other than
** 'skip' (and not within 1e-7 of P)?  *tnear: the nearest hit's
** parameter along P L (1 if none). */
static int blocked(d3 P, int skip, double *tnear)
{
  d3 d = sub(Ld, P);
  int i, hit = 0;
  *tnear = 1;
  for (i = 0; i < M.ntris; i++) {
    d3 a = D(M.verts[M.tris[i].v[0]].p), b = D(M.verts[M.tris[i].v[1]].p);
    d3 c = D(M.verts[M.tris[i].v[2]].p), e1 = sub(b, a), e2 = sub(c, a);
    d3 p = cross(d, e2), s, q;
    double det = dot(e1, p), u, v, t;
    if (i == skip || fabs(det) < 1e-12) continue;
    s = sub(P, a);
    u = dot(s, p) / det;
    q = cross(s, e1);
    v = dot(d, q) / det;
    t = dot(e2, q) / det;
    if (u < 0 || v < 0 || u + v > 1 || t <= 1e-7 || t >= 1) continue;
    hit = 1;
    if (t < *tnear) *tnear = t;
  }
  return hit;
}

/* The floor triangle under (x, y), -1 if none. */
static int floor_tri(double x, double y)
{
  int i;
  for (i = 0; i < M.ntris; i++) {
    const tess_tri *t = &M.tris[i];
    d3 a = D(M.verts[t->v[0]].p), b = D(M.verts[t->v[1]].p), c = D(M.verts[t->v[2]].p);
    double d0, d1, d2;
    if (fabs(a.z) > 1e-6 || fabs(b.z) > 1e-6 || fabs(c.z) > 1e-6) continue;
    d0 = (b.x - a.x) * (y - a.y) - (b.y - a.y) * (x - a.x);
    d1 = (c.x - b.x) * (y - b.y) - (c.y - b.y) * (x - b.x);
    d2 = (a.x - c.x) * (y - c.y) - (a.y - c.y) * (x - c.x);
    if ((d0 >= 0 && d1 >= 0 && d2 >= 0) || (d0 <= 0 && d1 <= 0 && d2 <= 0)) return i;
  }
  return -1;
}

/* shd_lit at P on triangle tri with unit normal n (towards the light). */
static int lit(shd_cube *c, d3 P, int tri, d3 n)
{
  v3 Pf = V(P), nf = V(n);
  d3 l = sub(Ld, P);
  fx cosi = X(dot(n, l) / len(l));
  return shd_lit(c, &Pf, cosi, tri, &nf, 0);
}

typedef struct tally { long n, bad, nearwall, skipped; char why[200]; } tally;

/* Floor points on the grid: the wall's shadow and around it. */
static void floor_points(shd_cube *c, double scale, tally *t)
{
  double x, y, h = 0.01 * scale;
  memset(t, 0, sizeof *t);
  for (y = -2.6 * scale; y <= 2.6 * scale; y += 0.02 * scale)
    for (x = -0.5 * scale; x <= 3.2 * scale; x += 0.02 * scale) {
      d3 P = dv(x, y, 0);
      double tn, t2;
      int tri = floor_tri(x, y), want, k, edge = 0;
      if (tri < 0) continue;
      want = !blocked(P, tri, &tn);
      for (k = 0; k < 4 && !edge; k++) {
        d3 Q = dv(x + (k == 0 ? h : k == 1 ? -h : 0), y + (k == 2 ? h : k == 3 ? -h : 0), 0);
        if ((!blocked(Q, floor_tri(Q.x, Q.y), &t2)) != want) edge = 1;
      }
      if (edge) { t->skipped++; continue; }
      t->n++;
      /* shadowed, the occluder nearer the light than P by < 5.4% */
      if (!want && tn < 0.054) t->nearwall++;
      if (lit(c, P, tri, dv(0, 0, 1)) != want) {
        if (getenv("SHD_DEBUG")) printf("W %g %g %d\n", x / scale, y / scale, want);
        if (!t->bad)
          snprintf(t->why, sizeof t->why, "at (%.3f, %.3f): shd_lit %d, exact %d",
                   x / scale, y / scale, !want, want);
        t->bad++;
      }
    }
}

static void run_floor(int n, double scale)
{
  int *adj = 0;
  shd_cube c;
  tally t;
  grp g;
  char name[64];
  shd_init(&c, &M, S.lights[0].pos, n, FX_ONE / 64);
  c.adj = &adj;
  floor_points(&c, scale, &t);
  snprintf(name, sizeof name, "graze-floor %d", n);
  g_begin(&g, name);
  g_ok(&g, t.bad == 0, "%ld of %ld points wrong, first %s", t.bad, t.n, t.why);
  g_ok(&g, t.n > 20000, "only %ld points", t.n);
  g_ok(&g, t.nearwall >= 200, "only %ld shadowed points within the old bias", t.nearwall);
  g_end(&g);
  printf("  (%ld points, %ld by an edge skipped, %ld shadowed within the old bias; "
         "%lu exact tests, %lu in shadow)\n", t.n, t.skipped, t.nearwall, c.exact, c.blocked);
  plat_free(adj);
  shd_free(&c);
}

/* The ball: its light side lit; the floor behind it agrees. */
static void run_ball(double scale)
{
  int *adj = 0;
  shd_cube c;
  grp g;
  long nb = 0, bad = 0, nf = 0, badf = 0;
  int i, k;
  double x, y, tn;
  shd_init(&c, &M, S.lights[0].pos, 256, FX_ONE / 64);
  c.adj = &adj;
  for (i = 0; i < M.ntris; i++) {
    const tess_tri *t = &M.tris[i];
    d3 a = D(M.verts[t->v[0]].p), b = D(M.verts[t->v[1]].p), cc = D(M.verts[t->v[2]].p);
    d3 fn = D(t->n);
    if (S.prims[t->prim].kind != SCN_SPHERE) continue;
    for (k = 0; k < 3; k++) {
      double wa = k == 0 ? 0.6 : 0.2, wb = k == 1 ? 0.6 : 0.2;
      d3 P = add(add(mul(a, wa), mul(b, wb)), mul(cc, 1 - wa - wb)), l = sub(Ld, P);
      if (dot(fn, l) < 0.2 * len(l)) continue;
      if (blocked(P, i, &tn)) continue;
      nb++;
      if (!lit(&c, P, i, fn)) bad++;
    }
  }
  for (y = 3.5 * scale; y <= 6.5 * scale; y += 0.03 * scale)
    for (x = 0; x <= 12 * scale; x += 0.03 * scale) {
      d3 P = dv(x, y, 0), Q;
      int tri = floor_tri(x, y), want, edge = 0;
      if (tri < 0) continue;
      want = !blocked(P, tri, &tn);
      for (k = 0; k < 4 && !edge; k++) {
        Q = dv(x + (k == 0 ? 0.01 : k == 1 ? -0.01 : 0) * scale,
               y + (k == 2 ? 0.01 : k == 3 ? -0.01 : 0) * scale, 0);
        if ((!blocked(Q, floor_tri(Q.x, Q.y), &tn)) != want) edge = 1;
      }
      if (edge) continue;
      nf++;
      if (lit(&c, P, tri, dv(0, 0, 1)) != want) {
        if (getenv("SHD_DEBUG")) printf("B %g %g %d\n", x / scale, y / scale, want);
        badf++;
      }
    }
  g_begin(&g, "graze-ball");
  g_ok(&g, bad == 0 && nb > 300, "%ld of %ld points on the ball's light side in shadow", bad, nb);
  g_ok(&g, badf * 1000 <= nf && nf > 5000, "%ld of %ld floor points by the ball wrong", badf, nf);
  g_end(&g);
  printf("  (%ld ball points, %ld floor points, %ld of them wrong; %lu exact tests)\n",
         nb, nf, badf, c.exact);
  plat_free(adj);
  shd_free(&c);
}

/* The exact test disabled (no candidates it may use): must disagree. */
static void run_no_exact(double scale)
{
  shd_cube c;
  tally t;
  int f, ball = 0;
  long k;
  shd_init(&c, &M, S.lights[0].pos, 256, FX_ONE / 64);
  c.adj = 0;
  while (ball < M.ntris && S.prims[M.tris[ball].prim].kind != SCN_SPHERE) ball++;
  for (f = 0; f < 6; f++) {
    if (!shd_face(&c, f)) break;
    /* every id a triangle of the ball, far from the wall: the exact test
    ** finds no blocker */
    for (k = 0; k < 256L * 256; k++) c.tri[f][k] = (unsigned short)ball;
  }
  floor_points(&c, scale, &t);
  t_report("no-exact", t.bad > 100, "%ld of %ld floor points wrong without the exact test",
           t.bad, t.n);
  shd_free(&c);
}

int main(void)
{
  char err[300];
  double scale;
  if (!scn_load(&S, "test/shd/graze.nff", err, (int)sizeof err)) {
    t_check("load", 0, "%s", err);
    return t_finish();
  }
  if (!tess_build(&S, S.q.tess, &M)) {
    t_check("tess", 0, "out of memory");
    return t_finish();
  }
  Ld = D(S.lights[0].pos);
  scale = Ld.x / -14.0;              /* canonical units a scene unit */
  run_floor(256, scale);
  run_floor(512, scale);
  run_ball(scale);
  run_no_exact(scale);
  tess_free(&M);
  scn_free(&S);
  return t_finish();
}
