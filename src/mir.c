/*
** mir.c -- the mirror pixels of curved mirrors (see mir.h).
*/
#include "mir.h"
#include "pm.h"
#include "shade.h"
#include "plat.h"
#include "shd.h"

/* A grid corner's trace: its reflector (-1: no curved mirror there) and
** the triangle its reflected ray hit (-1: none, or left the scene). */
typedef struct mir_cn { int refl, tri; } mir_cn;

/* The reflector of curved mirror shown at pixel o, -1: none (not a
** mirror, or a flat one of pm.c's). */
static int mir_refl(const rnd_ctx *r, long o)
{
  int t = r->ztri[o], k;
  if (t < 0 || (k = r->mesh.tris[t].refl) < 0 || r->maps[k].planar) return -1;
  return k;
}

/* The mirror point of pixel (x, y) and the unit reflected eye ray, from
** the pixel's geometry (shade_geom: the normal turned towards the eye). */
static void mir_ray(const rnd_ctx *r, const v3 *col, const v3 *row, int x,
                    int y, v3 *P, v3 *rv)
{
  shade_pix g;
  shade_geom(r, col, row, x, y, &g, 1);
  *P = g.P;
  *rv = v3_unit(v3_sub(v3_scale(g.n, 2 * v3_dot(g.n, g.v)), g.v));
}

/* Barycentric slack of mir_accept's test: 2^-12 (rounding of g1, g2) */
#define MIR_BEPS (FX_ONE / 4096)

/* Are barycentric weights b1, b2 (b0 = 1 - b1 - b2, *b0 set) of a point
** inside its triangle, edges included, each down to -eps?  (b1, b2 may
** saturate: fx_sub.  At eps 0 the same as b1 >= 0, b2 >= 0, b1 + b2 <= 1.) */
static int mir_inside(fx b1, fx b2, fx eps, fx *b0)
{
  *b0 = fx_sub(fx_sub(FX_ONE, b1), b2);
  return *b0 >= -eps && b1 >= -eps && b2 >= -eps;
}

/* Does the ray P + t rv meet triangle T beyond ZEM_TMIN inside it
** (mir_inside with eps)?  *th: the distance. */
static int mir_on_tri(const tess_mesh *m, const tess_tri *T, v3 P, v3 rv,
                      fx *th, fx eps)
{
  fx b0, b1, b2;
  v3 H;
  if (T->flags & TT_SLIVER) return 0;
  *th = zem_plane_t(T, P, rv);
  if (*th <= ZEM_TMIN) return 0;
  H = v3_add(P, v3_scale(rv, *th));
  tess_bary(m, T, &H, &b1, &b2);
  return mir_inside(b1, b2, eps, &b0);
}

/* Could the ray P + t rv (rv unit) meet sphere (c, rad) at some t in
** (0, tmax]?  Not when the sphere lies wholly before P or beyond tmax
** along rv (w . rv + rad <= 0, or w . rv - rad > tmax, w = c - P), nor
** when its centre is further than rad from the line: |w x rv| > rad,
** tried on each component first, then (rad < 100: the squares do not
** overflow) on their sum of squares.  0: a sure miss; 1 may be loose
** by fx_mul's roundings, never wrong beyond them. */
static int mir_ball(v3 P, v3 rv, v3 c, fx rad, fx tmax)
{
  v3 w, x;
  /* below 2^10 a side: w . rv and the cross products stay below 2^11 */
  fx lim = FX_INT(1024), tc;
  if (rad >= lim) return 1;
  w = v3_sub(c, P);
  if (fx_abs(w.x) >= lim || fx_abs(w.y) >= lim || fx_abs(w.z) >= lim) return 1;
  tc = v3_dot(w, rv);
  if (tc + rad <= 0 || tc - rad > tmax) return 0;
  x.x = fx_mul(w.y, rv.z) - fx_mul(w.z, rv.y);
  x.y = fx_mul(w.z, rv.x) - fx_mul(w.x, rv.z);
  x.z = fx_mul(w.x, rv.y) - fx_mul(w.y, rv.x);
  if (fx_abs(x.x) > rad || fx_abs(x.y) > rad || fx_abs(x.z) > rad) return 0;
  if (rad >= FX_INT(100)) return 1;
  /* each |x_i| <= rad < 100: a sum below 30000; 2^-14 for the floors */
  return fx_mul(x.x, x.x) + fx_mul(x.y, x.y) + fx_mul(x.z, x.z) <=
         fx_mul(rad, rad) + fx_mul(rad, FX_ONE / 4096) + FX_ONE / 16384;
}

/* The nearest triangle the ray P + t rv meets beyond ZEM_TMIN (-1:
** none) of those map z holds: not its reflector's, nor one facing away
** from all of it (zem_away); *th its distance.  The mesh's runs (their
** spheres: mir_ball) stand in for the map. */
static void mir_cast_run(const tess_mesh *m, const zem_map *z, const tess_grp *G,
                         v3 P, v3 rv, int *best, fx *th)
{
  int i;
  fx t, b0, b1, b2;
  v3 H, w;
  for (i = G->t0; i < G->t1; i++) {
    const tess_tri *T = &m->tris[i];
    if (zem_away(z, T) || (T->flags & TT_SLIVER)) continue;
    t = zem_plane_t(T, P, rv);
    if (t <= ZEM_TMIN || (*best >= 0 && t >= *th)) continue;
    H = v3_add(P, v3_scale(rv, t));
    /* outside the run's sphere: in none of its triangles (and far off a
    ** triangle its barycentrics would saturate, counted as overflows) */
    w = v3_sub(H, G->c);
    if (fx_abs(w.x) > G->r || fx_abs(w.y) > G->r || fx_abs(w.z) > G->r) continue;
    tess_bary(m, T, &H, &b1, &b2);
    /* with mir_accept's slack: a grazing hit at a surface's edge stays */
    if (mir_inside(b1, b2, MIR_BEPS, &b0)) { *best = i; *th = t; }
  }
}

static int mir_cast(const tess_mesh *m, const zem_map *z, v3 P, v3 rv, fx *th)
{
  int g, best = -1;
  for (g = 0; g < m->ngrp; g++) {
    const tess_grp *G = &m->grp[g];
    if (G->refl == z->refl || !mir_ball(P, rv, G->c, G->r, best < 0 ? FX_MAX : *th))
      continue;
    mir_cast_run(m, z, G, P, rv, &best, th);
  }
  return best;
}

/* How much of the directions around reflector z run g's sphere fills,
** in 16.16: the cap of a sphere of radius rr (g's grown by z's) seen at
** distance d, (1 - cos a) / 2 with sin a = rr / d, taken as (rr / d)^2 /
** 2: twice the small cap's (rr / d)^2 / 4, the truth's 1/2 at a = 90
** degrees -- an over-estimate, so the mesh is chosen the less often;
** 1 when z's centre lies within rr, or a coordinate is 100 or more (the
** squares' bound). */
static fx mir_frac(const zem_map *z, const tess_grp *g)
{
  v3 w = v3_sub(g->c, z->c);
  fx rr, lim = FX_INT(100), d2, r2;
  if (g->r >= lim || z->radius >= lim) return FX_ONE;
  rr = g->r + z->radius;
  if (fx_abs(w.x) >= lim || fx_abs(w.y) >= lim || fx_abs(w.z) >= lim || rr >= lim)
    return FX_ONE;
  d2 = fx_mul(w.x, w.x) + fx_mul(w.y, w.y) + fx_mul(w.z, w.z);
  r2 = fx_mul(rr, rr);
  if (d2 <= r2 || d2 <= 0) return FX_ONE;
  return fx_div(r2, d2) / 2;                /* r2 / d2 < 1 */
}

/* Are reflector z's npix mirror pixels cheaper traced on the mesh
** (mir_cast) than through its map?  In triangle tests: a ray tests every
** run's sphere (MIR_RUN_COST of a triangle test each) and the
** triangles of the runs its line meets, on average those of each run
** times the share of directions its sphere fills (mir_frac); the map
** costs MIR_MAP_COST triangle tests a triangle of the mesh (its faces'
** builds: i386 instructions measured on bench/scenes/spd/balls_s3.nff,
** see MIR_RUN_COST), not counting its walks. */
static int mir_cheaper(const tess_mesh *m, const zem_map *z, long npix)
{
  unsigned long ray = (unsigned long)m->ngrp / MIR_RUN_COST, lim;
  int g;
  if (npix <= 0 || !m->grp) return 0;
  lim = (unsigned long)m->ntris * MIR_MAP_COST / (unsigned long)npix;
  for (g = 0; g < m->ngrp && ray < lim; g++) {
    unsigned long n = (unsigned long)(m->grp[g].t1 - m->grp[g].t0), f;
    if (m->grp[g].refl == z->refl) continue;
    f = (unsigned long)mir_frac(z, &m->grp[g]);
    /* n (f / 2^16), its product below 2^32 (a run of 2^19 or more
    ** triangles counted whole) */
    ray += n >= 1UL << 19 || f >= FX_ONE ? n : n * (f >> 4) >> 12;
  }
  return ray < lim;
}

/* The reflected ray and the mesh's edge neighbours, for mir_accept. */
typedef struct mir_ray_t { const tess_mesh *m; int *adj; v3 P, rv; } mir_ray_t;

#define MIR_HOPS 3

/* The walk's hit tested on its triangle (zem_accept_fn): a map texel
** holds every triangle seen through any part of it, so the walk accepts
** a plane the ray meets up to a few texels beyond its triangle.  Inside
** (edges included): taken.  Else across the edge it left by: the
** neighbour there, up to MIR_HOPS times; no neighbour (the surface's
** boundary, the silhouette of what the mirror shows): rejected, so the
** walk goes on to what lies beyond.  Slivers and hits not resolved
** within MIR_HOPS keep the walk's answer. */
static int mir_accept(void *ctx, int *tri, fx *th)
{
  const mir_ray_t *a = (const mir_ray_t *)ctx;
  int t = *tri, hop, e;
  fx tt = *th, b0, b1, b2;
  for (hop = 0; hop <= MIR_HOPS; hop++) {
    const tess_tri *T = &a->m->tris[t];
    v3 H;
    if (T->flags & TT_SLIVER) return 1;
    H = v3_add(a->P, v3_scale(a->rv, tt));
    tess_bary(a->m, T, &H, &b1, &b2);
    if (mir_inside(b1, b2, MIR_BEPS, &b0)) {
      *tri = t; *th = tt;
      return 1;
    }
    if (hop == MIR_HOPS) break;
    /* the edge opposite the most negative weight: v[k + 1] v[k + 2] */
    e = b0 <= b1 && b0 <= b2 ? 1 : b1 <= b2 ? 2 : 0;
    if ((t = shd_neighbour(a->m, a->adj, t, e)) < 0) return 0;
    tt = zem_plane_t(&a->m->tris[t], a->P, a->rv);
  }
  return 1;
}

/* Mirror pixel (x, y) of reflector k into the next record: its reflected
** ray tried first on the nT triangles T[] (its block's corners' hits: one,
** or up to four of one plane), else walked through k's map.  Returns the
** triangle hit (-1: it left the scene), -2 on out of memory. */
static int mir_pixel(rnd_ctx *r, const v3 *col, const v3 *row, int x, int y,
                     int k, const int *T, int nT, int cast)
{
  long o = (long)y * r->o.w + x;
  rnd_mirror *mp = &r->mir[r->nmir++];
  v3 P, rv;
  fx th;
  int i;
  mir_ray(r, col, row, x, y, &P, &rv);
  mp->o = o;
  mp->ks = r->s->mats[r->mesh.tris[r->ztri[o]].mat].ks;
  mp->E[0] = mp->E[1] = mp->E[2] = 0;
  r->st.mirror_pixels++;
  for (i = 0; i < nT; i++)
    if (mir_on_tri(&r->mesh, &r->mesh.tris[T[i]], P, rv, &th, 0)) break;
  if (i < nT) {
    mp->tri = T[i];
    r->st.mirror_fast++;
  } else if (cast) {
    mp->tri = mir_cast(&r->mesh, &r->maps[k], P, rv, &th);
    r->st.mirror_cast++;
  } else {
    mir_ray_t a;
    if (!r->tadj && !(r->tadj = shd_adjacency(&r->mesh))) return -2;
    a.m = &r->mesh; a.adj = r->tadj; a.P = P; a.rv = rv;
    mp->tri = zem_trace_acc(&r->maps[k], &r->mesh, P, rv, ZEM_TMIN, &th, mir_accept, &a);
    if (r->maps[k].oom) return -2;
  }
  if (mp->tri < 0) { r->st.mirror_misses++; return -1; }
  mp->H = v3_add(P, v3_scale(rv, th));
  tess_interp(&r->mesh, &r->mesh.tris[mp->tri], &mp->H, 1, &mp->nh, 0);
  if (v3_dot(r->mesh.tris[mp->tri].n, rv) > 0) mp->nh = v3_neg(mp->nh);
  return mp->tri;
}

/* The triangles a pixel of reflector k tries first, given its block's
** four corners c: into T, their number returned.  When every corner shows
** k and its ray hit a triangle, either all the same one (T its one), or
** triangles of one plane (the same n and d: the distinct ones), the
** plane every corner's ray met; else none. */
static int mir_cands(const tess_mesh *m, const mir_cn *const *c, int k, int *T)
{
  int i, j, n = 1;
  const tess_tri *t0;
  for (i = 0; i < 4; i++) if (c[i]->refl != k || c[i]->tri < 0) return 0;
  T[0] = c[0]->tri;
  t0 = &m->tris[T[0]];
  for (i = 1; i < 4; i++) {
    const tess_tri *t = &m->tris[c[i]->tri];
    for (j = 0; j < n && T[j] != c[i]->tri; j++) {}
    if (j < n) continue;
    if (t->d != t0->d || t->n.x != t0->n.x || t->n.y != t0->n.y || t->n.z != t0->n.z)
      return 0;
    T[n++] = c[i]->tri;
  }
  return n;
}

/* The box of the picture that holds every curved mirror's pixel:
** columns x0..x1, rows y0..y1 (x1 < x0: none) -- of every reflector, so
** that a batch's grid is the one all of them at once have -- and the
** reflectors k0..k1 - 1 traced now. */
typedef struct mir_box { int x0, y0, x1, y1, k0, k1; unsigned char *cast; } mir_box;

enum { MIR_ALL, MIR_CORNERS, MIR_BAND };

/* Row y of the box, by mode: MIR_ALL every pixel by its walk;
** MIR_CORNERS the grid corners (columns x0, x0 + 4, ... and x1) into
** bot[0..gx], each by its walk; MIR_BAND every pixel but the corners of a
** corner row (crow), each trying first its block's corners' triangles
** (mir_cands; corner rows top and bot).  0 on out of memory.  (One
** function, called from one place, so that the DOS image holds one copy:
** src/dos/pm.ld's 448 KB.) */
static int mir_line(rnd_ctx *r, const v3 *col, const v3 *row, const mir_box *bx,
                    int y, int mode, int crow, const mir_cn *top, mir_cn *bot,
                    int gx)
{
  int x, k, i = 0, T[4], nT, t;
  for (x = bx->x0; x <= bx->x1;
       x = mode != MIR_CORNERS ? x + 1 : x < bx->x1 && x + 4 > bx->x1 ? bx->x1 : x + 4) {
    int u = x - bx->x0;
    k = mir_refl(r, (long)y * r->o.w + x);
    if (k >= 0 && (k < bx->k0 || k >= bx->k1)) k = -1;   /* another batch's */
    nT = 0;
    if (mode == MIR_CORNERS) {
      i = (u + 3) / 4;
      bot[i].refl = k;
      bot[i].tri = -1;
    } else if (mode == MIR_BAND && k >= 0) {
      const mir_cn *c[4];
      if (crow && (u % 4 == 0 || x == bx->x1)) continue;
      i = u / 4 < gx ? u / 4 : gx - 1;
      c[0] = top + i; c[1] = top + i + 1; c[2] = bot + i; c[3] = bot + i + 1;
      nT = mir_cands(&r->mesh, c, k, T);
    }
    if (k < 0) continue;
    if ((t = mir_pixel(r, col, row, x, y, k, T, nT, bx->cast && bx->cast[k])) < -1)
      return 0;
    if (mode == MIR_CORNERS) bot[i].tri = t;
  }
  return 1;
}

/* Which of reflectors k0..k1 - 1 trace their pixels on the mesh
** (mir_cheaper, by their mirror pixels' count): a flag a reflector, NULL
** on out of memory. */
static unsigned char *mir_choose(rnd_ctx *r, int k0, int k1)
{
  long *np = (long *)plat_alloc((unsigned long)(r->mesh.nrefl + 1) * sizeof(long)), o;
  unsigned char *c = (unsigned char *)plat_alloc((unsigned long)r->mesh.nrefl + 1);
  int k;
  if (!np || !c) { plat_free(np); plat_free(c); return 0; }
  for (k = 0; k < r->mesh.nrefl; k++) { np[k] = 0; c[k] = 0; }
  for (o = 0; o < (long)r->o.w * r->o.h; o++)
    if ((k = mir_refl(r, o)) >= 0) np[k]++;
  for (k = k0; k < k1; k++) {
    c[k] = (unsigned char)(!r->maps[k].planar && mir_cheaper(&r->mesh, &r->maps[k], np[k]));
    r->st.mirror_cast_refl += c[k];
  }
  plat_free(np);
  return c;
}

int mir_trace(rnd_ctx *r, const v3 *col, const v3 *row, int k0, int k1)
{
  long n = 0;
  int x, y, yb = 0, gx, grid, ok = 1, own_adj = !r->tadj;
  mir_box bx;
  mir_cn *a = 0, *c = 0, *keep;
  bx.x0 = r->o.w; bx.y0 = r->o.h; bx.x1 = bx.y1 = -1;
  for (y = 0; y < r->o.h; y++)
    for (x = 0; x < r->o.w; x++) {
      long o = (long)y * r->o.w + x;
      if (r->ztri[o] < 0 || r->mesh.tris[r->ztri[o]].refl < 0) continue;
      n++;
      if (mir_refl(r, o) < 0) continue;
      if (x < bx.x0) bx.x0 = x;
      if (x > bx.x1) bx.x1 = x;
      if (y < bx.y0) bx.y0 = y;
      bx.y1 = y;
    }
  if (!n) return 1;
  bx.k0 = k0; bx.k1 = k1;
  if (!r->mir) {                         /* the first batch */
    r->mir = (rnd_mirror *)plat_alloc((unsigned long)n * sizeof(rnd_mirror));
    if (!r->mir) return 0;
    if (!pm_eye(r, col, row)) return 0;  /* flat mirrors: their own pass */
  }
  bx.cast = 0;
  if (r->o.q.mirtrace && !(bx.cast = mir_choose(r, k0, k1))) return 0;
  /* a box one pixel thin (or none) has no block: every pixel walks */
  grid = r->o.q.mirgrid && bx.x1 > bx.x0 && bx.y1 > bx.y0;
  gx = (bx.x1 - bx.x0 + 3) / 4;          /* blocks across */
  if (grid && !(a = (mir_cn *)plat_alloc(2 * (unsigned long)(gx + 1) * sizeof(mir_cn)))) {
    plat_free(bx.cast);
    return 0;
  }
  keep = a;
  if (grid) c = a + gx + 1;
  /* bands of 4 rows between corner rows y0, y0 + 4, ... and y1: at a
  ** band's first row its corner rows are traced (the top one only for
  ** the first band: the others' is the band above's bottom, a), then
  ** its rows pixel by pixel */
  for (y = bx.y0; ok && y <= bx.y1; y++) {
    int v = y - bx.y0, start = grid && v % 4 == 0 && y < bx.y1, m;
    if (start) {
      mir_cn *t = a;
      if (v > 0) { a = c; c = t; }
      yb = y + 4 < bx.y1 ? y + 4 : bx.y1;
    }
    for (m = start ? v > 0 : 2; ok && m < 3; m++)
      ok = mir_line(r, col, row, &bx, m == 1 ? yb : y,
                    m < 2 ? MIR_CORNERS : grid ? MIR_BAND : MIR_ALL,
                    v % 4 == 0 || y == bx.y1, a, m == 0 ? a : c, gx);
  }
  plat_free(keep);
  plat_free(bx.cast);
  /* the edge neighbours mir_accept asked for: freed unless the shadow
  ** tests had them already (they are made again if those ask: the
  ** light passes' peak does not hold them) */
  if (own_adj) { plat_free(r->tadj); r->tadj = 0; }
  return ok;
}

void mir_shade(rnd_ctx *r)
{
  const scn_scene *s = r->s;
  int c;
  long q;
  for (q = 0; q < r->nmir; q++) {
    rnd_mirror *mp = &r->mir[q];
    if (mp->tri < 0) {
      for (c = 0; c < 3; c++)
        r->rgb[mp->o * 3 + c] = fx_add(r->rgb[mp->o * 3 + c], fx_mul(mp->ks, s->bg[c]));
      continue;
    }
    shade_gather(r, mp->tri, &mp->H, mp->E);   /* every map's reflected light */
    for (c = 0; c < 3; c++) {
      fx L = fx_mul(r->kdpi[r->mesh.tris[mp->tri].mat * 3 + c], fx_add(mp->E[c], s->ambient[c]));
      r->rgb[mp->o * 3 + c] = fx_add(r->rgb[mp->o * 3 + c], fx_mul(mp->ks, L));
    }
  }
}
