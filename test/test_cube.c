/* test_cube.c -- the runs of a mesh (cube_groups) and the scans that skip
** a run whole (cube_scan_runs): a run skipped by cube_sphere_out or
** cube_sphere_dark must be one none of whose triangles rast_tri gives a
** span, and a scan over runs must give the very spans, in the same order,
** that cube_scan gives.  C99. */
#include <stdio.h>
#include <stdlib.h>
#include <math.h>
#include "cube.h"
#include "plat.h"
#include "tgroup.h"

static fx F(double v) { return (fx)llround(v * 65536.0); }
static double D(fx v) { return v / 65536.0; }

static unsigned long long rs = 88172645463325252ULL;
static double rnd(void) { rs ^= rs << 13; rs ^= rs >> 7; rs ^= rs << 17; return (rs >> 11) * (1.0 / 9007199254740992.0); }

static unsigned long nspan;
static unsigned long long hash;
static void count(const rast_poly *p, int y, int x0, int x1)
{
  nspan++;
  hash = (hash ^ (unsigned long long)(p->tri * 7919L + y * 131L + x0 * 17L + x1)) * 1099511628211ULL;
}

static int take_refl, take_but;   /* take_but: every reflector but take_refl */
static int take(const void *ctx, const tess_tri *t)
{
  (void)ctx;
  if (take_but) return t->refl != take_refl;
  return take_refl < 0 || t->refl == take_refl;
}

/* NP primitives, each 1..4 triangles in a cluster of random size */
static void make_mesh(tess_mesh *m, int np)
{
  int i, k, nt = 0, nv = 0;
  m->tris = calloc((size_t)np * 4, sizeof(tess_tri));
  m->verts = calloc((size_t)np * 12, sizeof(tess_vert));
  m->nrefl = 4;
  for (i = 0; i < np; i++) {
    double cx = rnd() * 8 - 4, cy = rnd() * 8 - 4, cz = rnd() * 8 - 4;
    double s = exp(log(0.002) + rnd() * log(400.0));   /* 0.002 .. 0.8 */
    int n = 1 + (int)(rnd() * 4), refl = (int)(rnd() * 5) - 1;
    for (k = 0; k < n; k++) {
      tess_tri *t = &m->tris[nt];
      v3 a, b, c;
      int j;
      for (j = 0; j < 3; j++) {
        m->verts[nv].p = v3_make(F(cx + s * (rnd() - 0.5)), F(cy + s * (rnd() - 0.5)),
                                 F(cz + s * (rnd() - 0.5)));
        t->v[j] = nv++;
      }
      a = m->verts[t->v[0]].p; b = m->verts[t->v[1]].p; c = m->verts[t->v[2]].p;
      {
        double ux = D(b.x - a.x), uy = D(b.y - a.y), uz = D(b.z - a.z);
        double vx = D(c.x - a.x), vy = D(c.y - a.y), vz = D(c.z - a.z);
        double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
        double l = sqrt(nx * nx + ny * ny + nz * nz);
        if (l < 1e-12) { nx = 0; ny = 0; nz = 1; l = 1; }
        t->n = v3_make(F(nx / l), F(ny / l), F(nz / l));
        t->d = v3_dot(t->n, a);
      }
      t->prim = i; t->refl = refl; t->mat = 0; t->flags = 0;
      nt++;
    }
  }
  m->ntris = nt; m->nverts = nv;
}

int main(void)
{
  tess_mesh m;
  int k, f, ni;
  static const int sizes[3] = { 4, 16, 64 };
  grp g;
  make_mesh(&m, 3000);
  t_check("runs built", cube_groups(&m), "out of memory");
  /* runs: the triangles in order, one primitive and reflector each, the
  ** sphere holding every vertex */
  g_begin(&g, "runs cover the mesh, spheres hold their vertices");
  {
    int next = 0;
    for (k = 0; k < m.ngrp; k++) {
      const tess_grp *r = &m.grp[k];
      int i, j;
      g_ok(&g, r->t0 == next && r->t1 > r->t0, "run %d: [%d, %d) after %d", k, r->t0, r->t1, next);
      next = r->t1;
      for (i = r->t0; i < r->t1; i++) {
        g_ok(&g, m.tris[i].prim == m.tris[r->t0].prim && m.tris[i].refl == r->refl,
             "run %d: triangle %d of another primitive", k, i);
        for (j = 0; j < 3; j++) {
          v3 p = m.verts[m.tris[i].v[j]].p;
          double dx = D(p.x - r->c.x), dy = D(p.y - r->c.y), dz = D(p.z - r->c.z);
          g_ok(&g, sqrt(dx * dx + dy * dy + dz * dz) <= D(r->r), "run %d: vertex outside", k);
        }
      }
    }
    g_ok(&g, next == m.ntris, "runs end at %d of %d", next, m.ntris);
  }
  g_end(&g);
  g_begin(&g, "each reflector's runs, ascending");
  for (k = 0; k < m.nrefl; k++) {
    int i, want = 0, got = m.rgrp[k + 1] - m.rgrp[k], last = -1;
    for (i = 0; i < m.ngrp; i++) want += m.grp[i].refl == k;
    g_ok(&g, want == got, "reflector %d: %d runs listed, %d exist", k, got, want);
    for (i = m.rgrp[k]; i < m.rgrp[k + 1]; i++) {
      g_ok(&g, m.grp[m.rgrp[i]].refl == k && m.rgrp[i] > last, "reflector %d: run %d", k, m.rgrp[i]);
      last = m.rgrp[i];
    }
  }
  g_end(&g);
  for (ni = 0; ni < 3; ni++) {
    rast_view face[6];
    unsigned long skipped = 0, dark = 0, drawn = 0;
    char name[96];
    v3 eye = v3_make(F(0.1), F(0.2), F(-0.3));
    for (f = 0; f < 6; f++) rast_cube_face(&face[f], eye, f, sizes[ni], FX_ONE / 64);
    snprintf(name, sizeof name, "n=%d: a skipped run has no span", sizes[ni]);
    g_begin(&g, name);
    for (f = 0; f < 6; f++) {
      fx sl[4];
      cube_slopes(&face[f], sl);
      for (k = 0; k < m.ngrp; k++) {
        const tess_grp *r = &m.grp[k];
        int out = cube_sphere_out(&face[f], sl, r->c, r->r), dk = !out && cube_sphere_dark(&face[f], r->c, r->r), i;
        unsigned long before = nspan;
        for (i = r->t0; i < r->t1; i++) {
          const tess_tri *t = &m.tris[i];
          rast_tri(&face[f], m.verts[t->v[0]].p, m.verts[t->v[1]].p, m.verts[t->v[2]].p,
                   t->n, t->d, 0, count, i, 0);
        }
        if (out || dk) g_ok(&g, nspan == before, "face %d run %d (%s): %lu spans", f, k,
                            out ? "outside" : "dark", nspan - before);
        skipped += out; dark += dk; drawn += !out && !dk && nspan > before;
      }
    }
    g_end(&g);
    /* rast_pv: a triangle it calls empty has no span, and rast_tri_pv
    ** gives rast_tri's spans */
    snprintf(name, sizeof name, "n=%d: rast_pv_none and rast_tri_pv agree with rast_tri", sizes[ni]);
    g_begin(&g, name);
    {
      unsigned long none = 0, some = 0;
      for (f = 0; f < 6; f++)
        for (k = 0; k < m.ntris; k++) {
          const tess_tri *t = &m.tris[k];
          rast_pv pv[3];
          unsigned long n0;
          unsigned long long h0;
          int j, e;
          for (j = 0; j < 3; j++) rast_pv_set(&face[f], m.verts[t->v[j]].p, &pv[j]);
          e = rast_pv_none(&face[f], &pv[0], &pv[1], &pv[2]);
          nspan = 0; hash = 1;
          rast_tri(&face[f], m.verts[t->v[0]].p, m.verts[t->v[1]].p, m.verts[t->v[2]].p,
                   t->n, t->d, 0, count, k, 0);
          n0 = nspan; h0 = hash;
          nspan = 0; hash = 1;
          rast_tri_pv(&face[f], &pv[0], &pv[1], &pv[2], m.verts[t->v[0]].p,
                      m.verts[t->v[1]].p, m.verts[t->v[2]].p, t->n, t->d, 0, count, k, 0);
          g_ok(&g, !e || n0 == 0, "face %d triangle %d: empty, yet %lu spans", f, k, n0);
          g_ok(&g, nspan == n0 && hash == h0, "face %d triangle %d: %lu spans, %lu by rast_tri_pv",
               f, k, n0, nspan);
          none += e; some += n0 > 0;
        }
      g_ok(&g, none > 100 && some > 10, "%lu empty, %lu drawn: the test sees too few", none, some);
    }
    g_end(&g);
    snprintf(name, sizeof name, "n=%d: the tests skip runs of both kinds", sizes[ni]);
    t_report(name, skipped > 100 && dark > 10 && drawn > 10,
             "%lu outside, %lu dark, %lu drawn", skipped, dark, drawn);
    /* the scans: every run, and each reflector's, against cube_scan */
    snprintf(name, sizeof name, "n=%d: cube_scan_runs gives cube_scan's spans", sizes[ni]);
    g_begin(&g, name);
    for (f = 0; f < 6; f++)
      for (take_refl = -1; take_refl < m.nrefl; take_refl++) {
        unsigned long n0, n1;
        unsigned long long h0, h1;
        zb_u32 *oc = cube_oc(face, &m);
        nspan = 0; hash = 1469598103934665603ULL;
        cube_scan(&face[f], oc, f, &m, 0, take, count, 0, 0);
        n0 = nspan; h0 = hash;
        nspan = 0; hash = 1469598103934665603ULL;
        cube_scan_runs(&face[f], take_refl & 1 ? oc : 0, f, &m, take_refl, take, count, 0, 0);
        n1 = nspan; h1 = hash;
        g_ok(&g, n0 == n1 && h0 == h1, "face %d reflector %d: %lu spans, %lu by runs", f, take_refl, n0, n1);
        if (take_refl >= 0) {                 /* every reflector but this one */
          take_but = 1;
          nspan = 0; hash = 1469598103934665603ULL;
          cube_scan(&face[f], oc, f, &m, 0, take, count, 0, 0);
          n0 = nspan; h0 = hash;
          nspan = 0; hash = 1469598103934665603ULL;
          cube_scan_runs(&face[f], take_refl & 1 ? 0 : oc, f, &m, CUBE_ALL_BUT(take_refl), take,
                         count, 0, 0);
          g_ok(&g, n0 == nspan && h0 == hash, "face %d all but reflector %d: %lu spans, %lu by runs",
               f, take_refl, n0, nspan);
          take_but = 0;
        }
        plat_free(oc);
      }
    g_end(&g);
  }
  free(m.tris); free(m.verts); plat_free(m.grp); plat_free(m.rgrp);
  return t_finish();
}
