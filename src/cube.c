/*
** cube.c -- a mesh scan-converted into a cube face or the camera (cube.h).
*/
#include "cube.h"
#include "plat.h"

zb_u32 *cube_oc(const rast_view face[6], const tess_mesh *m)
{
  zb_u32 *oc = (zb_u32 *)plat_alloc((unsigned long)(m->nverts + 1) * sizeof(zb_u32));
  int i;
  if (!oc) return 0;
  for (i = 0; i < m->nverts; i++) oc[i] = rast_cube_oc(face, m->verts[i].p);
  return oc;
}

unsigned long cube_scan(rast_view *v, const zb_u32 *oc, int f,
                        const tess_mesh *m, int cull, cube_take_fn take,
                        rast_span_fn fn, void *ctx, const int *stop)
{
  unsigned long n = 0;
  int i;
  for (i = 0; i < m->ntris && !(stop && *stop); i++) {
    const tess_tri *t = &m->tris[i];
    if (take && !take(ctx, t)) continue;
    if (oc && RAST_OC_OUT(oc[t->v[0]], oc[t->v[1]], oc[t->v[2]], f))
      continue;                       /* rast_tri would reject it */
    rast_tri(v, m->verts[t->v[0]].p, m->verts[t->v[1]].p, m->verts[t->v[2]].p,
             t->n, t->d, cull && (t->flags & TT_CULL) != 0, fn, i, ctx);
    n++;
  }
  return n;
}

fx cube_radius(const tess_mesh *m, int t0, int t1, int refl, v3 c, fx r,
                unsigned char *seen)
{
  int i, k;
  for (i = t0; i < t1; i++) {
    const tess_tri *t = &m->tris[i];
    if (refl != CUBE_ANY && t->refl != refl) continue;
    for (k = 0; k < 3; k++) {
      int v = t->v[k];
      if (seen) {
        if (seen[v >> 3] >> (v & 7) & 1) continue;  /* measured already */
        seen[v >> 3] = (unsigned char)(seen[v >> 3] | 1U << (v & 7));
      }
      r = v3_len_max(v3_sub(m->verts[v].p, c), r);
    }
  }
  return r;
}

void cube_unsee(const tess_mesh *m, int t0, int t1, unsigned char *seen)
{
  int i, k;
  for (i = t0; i < t1; i++)
    for (k = 0; k < 3; k++) seen[m->tris[i].v[k] >> 3] = 0;
}

/* Run g's sphere: the centre of its vertices' bounding box, the largest
** distance to one plus 1/256 for rounding; r FX_MAX when a coordinate
** is beyond 2^10 (the test's products must not overflow).  seen:
** cube_radius's. */
static void run_sphere(const tess_mesh *m, tess_grp *g, unsigned char *seen)
{
  v3 lo = v3_make(FX_MAX, FX_MAX, FX_MAX), hi = v3_make(FX_MIN, FX_MIN, FX_MIN);
  fx r = 0, lim = FX_INT(1024);
  int i, k;
  g->c = v3_make(0, 0, 0);
  g->r = FX_MAX;
  for (i = g->t0; i < g->t1; i++)
    for (k = 0; k < 3; k++) {
      v3 p = m->verts[m->tris[i].v[k]].p;
      if (fx_abs(p.x) >= lim || fx_abs(p.y) >= lim || fx_abs(p.z) >= lim) return;
      v3_grow(&lo, &hi, p);
    }
  g->c = v3_make(fx_sar(lo.x + hi.x, 1), fx_sar(lo.y + hi.y, 1), fx_sar(lo.z + hi.z, 1));
  r = cube_radius(m, g->t0, g->t1, CUBE_ANY, g->c, r, seen);
  if (seen) cube_unsee(m, g->t0, g->t1, seen);
  g->r = r + FX_ONE / 256;
}

static int run_starts(const tess_mesh *m, int i)
{
  return i == 0 || m->tris[i].prim != m->tris[i - 1].prim ||
         m->tris[i].refl != m->tris[i - 1].refl;
}

int cube_groups(tess_mesh *m)
{
  int i, n = 0, k, r, *s;
  m->grp = 0; m->ngrp = 0; m->rgrp = 0;
  for (i = 0; i < m->ntris; i++) n += run_starts(m, i);
  m->grp = (tess_grp *)plat_alloc((unsigned long)(n + 1) * sizeof(tess_grp));
  m->rgrp = (int *)plat_alloc((unsigned long)(m->nrefl + 1 + n) * sizeof(int));
  if (!m->grp || !m->rgrp) return 0;
  for (i = 0, k = -1; i < m->ntris; i++) {
    if (run_starts(m, i)) {
      k++;
      m->grp[k].t0 = i;
      m->grp[k].refl = m->tris[i].refl;
    }
    m->grp[k].t1 = i + 1;
  }
  m->ngrp = n;
  {
    /* a vertex a run's triangles share is measured once (none left: each
    ** of them, the same radius) */
    unsigned char *seen = (unsigned char *)plat_alloc((unsigned long)m->nverts / 8 + 1);
    if (seen) for (i = 0; i <= m->nverts / 8; i++) seen[i] = 0;
    for (k = 0; k < n; k++) run_sphere(m, &m->grp[k], seen);
    plat_free(seen);
  }
  /* reflector r's runs, in mesh order: a counting sort */
  s = m->rgrp;
  for (r = 0; r <= m->nrefl; r++) s[r] = 0;
  for (k = 0; k < n; k++)
    if (m->grp[k].refl >= 0 && m->grp[k].refl < m->nrefl) s[m->grp[k].refl + 1]++;
  s[0] = m->nrefl + 1;
  for (r = 0; r < m->nrefl; r++) s[r + 1] += s[r];
  for (k = 0; k < n; k++) {
    int g = m->grp[k].refl;
    if (g >= 0 && g < m->nrefl) s[s[g]++] = k;
  }
  /* each start moved to its reflector's end: one back */
  for (r = m->nrefl; r > 0; r--) s[r] = s[r - 1];
  s[0] = m->nrefl + 1;
  return 1;
}

int cube_sphere_out(const rast_view *v, const fx sl[4], v3 c, fx r)
{
  fx lim = FX_INT(1024);
  v3 p;
  if (v->face < 0 || r >= lim) return 0;
  p = rast_to_cam(v, c);
  if (fx_abs(p.x) >= lim || fx_abs(p.y) >= lim || fx_abs(p.z) >= lim) return 0;
  /* every point z <= p.z + r < near */
  if (p.z + r < v->near) return 1;
  /* x + s z <= p.x + s p.z + r sqrt(1 + s^2) < 0, and sqrt(1 + s^2) <=
  ** 1 + s; r's 1/256 covers fx_mul's floors */
  if (p.x + fx_mul(sl[0], p.z) + fx_mul(r, FX_ONE + sl[0]) < 0) return 1;
  if (p.x - fx_mul(sl[1], p.z) - fx_mul(r, FX_ONE + sl[1]) > 0) return 1;
  if (p.y + fx_mul(sl[2], p.z) + fx_mul(r, FX_ONE + sl[2]) < 0) return 1;
  if (p.y - fx_mul(sl[3], p.z) - fx_mul(r, FX_ONE + sl[3]) > 0) return 1;
  return 0;
}

/* Does the span of the sphere's x / z (p its camera-space centre; the
** same for y with k = 1) over [z0, z1] hold no pixel centre?  Then no
** triangle in the sphere covers a pixel centre, and rast_scan emits no
** span.  The margin m: proj snaps a vertex less than 1/16 pixel (towards
** the centre); fx_div truncates x / z by less than 2^-16 and fx_mul
** floors f times that by less than 2^-16, so the bounds are off by less
** than (f + 1) 2^-16 pixels, taken twice. */
static int no_centre(const rast_view *v, fx a, fx r, fx z0, fx z1, int k)
{
  fx c = k ? v->cy : v->cx, lo = a - r, hi = a + r, ul, uh;
  fx m = FX_ONE / 16 + 2 * (fx_sar(v->f, 16) + 2);
  ul = fx_div(lo, lo < 0 ? z0 : z1);
  uh = fx_div(hi, hi > 0 ? z0 : z1);
  lo = c + fx_mul(v->f, ul) - m - FX_HALF;
  hi = c + fx_mul(v->f, uh) + m - FX_HALF;
  /* an integer in [lo, hi]: floor(hi) >= ceil(lo) */
  return fx_sar(hi, 16) < fx_sar(lo + FX_ONE - 1, 16);
}

int cube_sphere_dark(const rast_view *v, v3 c, fx r)
{
  fx lim = FX_INT(1024), z0, z1;
  v3 p;
  if (v->face < 0 || r >= lim) return 0;
  p = rast_to_cam(v, c);
  if (fx_abs(p.x) >= lim || fx_abs(p.y) >= lim || fx_abs(p.z) >= lim) return 0;
  z0 = p.z - r; z1 = p.z + r;
  /* in front of the near plane, and no nearer than its radius: x / z
  ** stays small (the sphere is not outside the slopes) */
  if (z0 < v->near || z0 < r) return 0;
  if (fx_abs(p.x) + r > 8 * z0 || fx_abs(p.y) + r > 8 * z0) return 0;
  return no_centre(v, p.x, r, z0, z1, 0) || no_centre(v, p.y, r, z0, z1, 1);
}

void cube_slopes(const rast_view *v, fx sl[4])
{
  sl[0] = fx_div(v->cx + FX_ONE, v->f);
  sl[1] = fx_div(FX_INT(v->w) + FX_ONE - v->cx, v->f);
  sl[2] = fx_div(v->cy + FX_ONE, v->f);
  sl[3] = fx_div(FX_INT(v->h) + FX_ONE - v->cy, v->f);
}

/* The vertices of one scan as rast_tri sees them (rast_pv_set), a
** direct-mapped cache of CUBE_PV slots on the stack: slot v % CUBE_PV
** holds vertex v when its tag says so (a tess grid's triangles, in mesh
** order, use a band of two rows of vertices; a vertex pushed out is
** only set again).  No allocation, so nested scans (a span function
** that builds a map face) each keep their own. */
#define CUBE_PV 256
typedef struct pv_cache { int tag[CUBE_PV]; rast_pv pv[CUBE_PV]; } pv_cache;

static const rast_pv *vert_pv(const rast_view *v, const tess_mesh *m,
                              pv_cache *pc, int k)
{
  int s = k & (CUBE_PV - 1);
  if (pc->tag[s] != k) {
    rast_pv_set(v, m->verts[k].p, &pc->pv[s]);
    pc->tag[s] = k;
  }
  return &pc->pv[s];
}

/* The triangles of run g (cube_scan's loop body); pc: NULL, or the
** scan's vertices (vert_pv), which skip the triangles that would emit
** no span and save rast_tri the projections of the others. */
static unsigned long scan_run(rast_view *v, const zb_u32 *oc, int f,
                              const tess_mesh *m, const tess_grp *g,
                              cube_take_fn take, rast_span_fn fn, void *ctx,
                              const int *stop, pv_cache *pc)
{
  unsigned long n = 0;
  int i;
  for (i = g->t0; i < g->t1 && !(stop && *stop); i++) {
    const tess_tri *t = &m->tris[i];
    const rast_pv *a = 0, *b = 0, *c = 0;
    int v0 = t->v[0], v1 = t->v[1], v2 = t->v[2];
    if (oc && RAST_OC_OUT(oc[v0], oc[v1], oc[v2], f))
      continue;                       /* rast_tri would reject it */
    if (take && !take(ctx, t)) continue;
    /* two of its vertices in one slot: without the cache */
    if (pc && ((v0 ^ v1) & (CUBE_PV - 1)) && ((v0 ^ v2) & (CUBE_PV - 1)) &&
        ((v1 ^ v2) & (CUBE_PV - 1))) {
      a = vert_pv(v, m, pc, v0);
      b = vert_pv(v, m, pc, v1);
      c = vert_pv(v, m, pc, v2);
      if (rast_pv_none(v, a, b, c)) continue;
    }
    if (a)
      rast_tri_pv(v, a, b, c, m->verts[v0].p, m->verts[v1].p,
                  m->verts[v2].p, t->n, t->d, 0, fn, i, ctx);
    else
      rast_tri(v, m->verts[t->v[0]].p, m->verts[t->v[1]].p, m->verts[t->v[2]].p,
               t->n, t->d, 0, fn, i, ctx);
    n++;
  }
  return n;
}

unsigned long cube_scan_runs(rast_view *v, const zb_u32 *oc, int f,
                             const tess_mesh *m, int refl, cube_take_fn take,
                             rast_span_fn fn, void *ctx, const int *stop)
{
  unsigned long n = 0;
  int k, k0, k1;
  pv_cache pc;
  fx sl[4];
  if (!m->grp || !m->rgrp) return cube_scan(v, oc, f, m, 0, take, fn, ctx, stop);
  if (v->face >= 0) cube_slopes(v, sl);
  for (k = 0; k < CUBE_PV; k++) pc.tag[k] = -1;
  k0 = refl >= 0 ? m->rgrp[refl] : 0;
  k1 = refl >= 0 ? m->rgrp[refl + 1] : m->ngrp;
  for (k = k0; k < k1 && !(stop && *stop); k++) {
    const tess_grp *g = &m->grp[refl >= 0 ? m->rgrp[k] : k];
    if (refl < -1 && g->refl == -2 - refl) continue;
    if (cube_sphere_out(v, sl, g->c, g->r) || cube_sphere_dark(v, g->c, g->r)) continue;
    n += scan_run(v, oc, f, m, g, take, fn, ctx, stop, &pc);
  }
  return n;
}
