/*
** srf.c -- mirror triangles grouped into reflectors (see srf.h).
*/
#include "srf.h"
#include "plat.h"

typedef struct srf_work {
  int *up;              /* ntris: union-find parent, -1: not a mirror  */
  int *wid;             /* nverts: the first vertex at the same spot   */
  int *tab;             /* hash table, 0: free, else index + 1         */
  zb_u32 mask;          /* table size - 1 (a power of two)             */
  unsigned char *mesh;  /* ntris: 1 for mirror polygons and pp patches  */
} srf_work;

/* Reflector r joins several primitives (number counts them). */
#define JOINED(m, r) ((m)->refl_nprims[r] > 1)

static int root(int *up, int i)
{
  int r = i, n;
  while (up[r] != r) r = up[r];
  while (up[i] != r) { n = up[i]; up[i] = r; i = n; }  /* path halving */
  return r;
}

/* The smaller index becomes the root: a group's root is its first
** triangle. */
static void join(int *up, int a, int b)
{
  a = root(up, a);
  b = root(up, b);
  if (a < b) up[b] = a;
  else if (b < a) up[a] = b;
}

static zb_u32 mix(zb_u32 h, fx v)
{
  h = (h ^ ((zb_u32)v & 0xFFFFFFFFUL)) & 0xFFFFFFFFUL;
  return (h * 0x9E3779B1UL) & 0xFFFFFFFFUL;
}

static int same_pos(v3 a, v3 b)
{
  return a.x == b.x && a.y == b.y && a.z == b.z;
}

/* The same vertex to the bit: position, normal, shape operator. */
static int same_vert(const tess_vert *a, const tess_vert *b)
{
  int c;
  if (!same_pos(a->p, b->p) || !same_pos(a->n, b->n)) return 0;
  for (c = 0; c < 6; c++) if (a->k[c] != b->k[c]) return 0;
  return 1;
}

/* Smallest power of two >= 2 n (at least 16), as a mask. */
static zb_u32 table_mask(long n)
{
  zb_u32 s = 16;
  while ((long)s < 2 * n && s < 0x40000000UL) s <<= 1;
  return s - 1;
}

/* wid[v] = the first vertex of a mirror triangle whose position is v's
** (key also grp[v] when grp is given), for every vertex of a mirror
** polygon or pp triangle (mesh[t]: only they join others); -1 for the
** others. */
static void weld(const tess_mesh *m, srf_work *w, const int *grp)
{
  int i, k;
  zb_u32 j;
  for (j = 0; j <= w->mask; j++) w->tab[j] = 0;
  for (i = 0; i < m->nverts; i++) w->wid[i] = -1;
  for (i = 0; i < m->ntris; i++) {
    if (w->up[i] < 0 || !w->mesh[i]) continue;
    for (k = 0; k < 3; k++) {
      int v = m->tris[i].v[k];
      v3 p = m->verts[v].p;
      zb_u32 h = mix(mix(mix(grp ? (zb_u32)grp[v] : 0, p.x), p.y), p.z);
      if (w->wid[v] >= 0) continue;
      for (j = h & w->mask;; j = (j + 1) & w->mask) {
        int u = w->tab[j] - 1;
        if (u < 0) { w->tab[j] = v + 1; w->wid[v] = v; break; }
        if (same_pos(m->verts[u].p, p) && (!grp || grp[u] == grp[v])) {
          w->wid[v] = u;
          break;
        }
      }
    }
  }
}

/* Do mirror triangles a and b, which share the positions of welded
** vertices p and q, make one smooth surface there? */
static int smooth(const tess_mesh *m, const srf_work *w, int a, int b, int p,
                  int q)
{
  const tess_tri *t1 = &m->tris[a], *t2 = &m->tris[b];
  int k, l, ends = 0;
  if (t1->mat != t2->mat) return 0;
  for (k = 0; k < 3; k++) {
    int va = t1->v[k];
    if (w->wid[va] != p && w->wid[va] != q) continue;
    for (l = 0; l < 3; l++) {
      int vb = t2->v[l];
      if (w->wid[vb] != w->wid[va]) continue;
      if (v3_dot(m->verts[va].n, m->verts[vb].n) < SRF_COS) return 0;
      ends++;
    }
  }
  return ends == 2;
}

/* Edge pass: every edge of a mesh-kind mirror triangle (polygon, pp) is
** looked up by its two welded ends; a triangle that finds the edge's
** first owner joins it where the surface is smooth. */
static void join_edges(const tess_mesh *m, srf_work *w, int *ea, int *eb, int *et)
{
  int i, k;
  zb_u32 j;
  for (j = 0; j <= w->mask; j++) w->tab[j] = 0;
  for (i = 0; i < m->ntris; i++) {
    if (w->up[i] < 0 || !w->mesh[i]) continue;
    for (k = 0; k < 3; k++) {
      int p = w->wid[m->tris[i].v[k]], q = w->wid[m->tris[i].v[(k + 1) % 3]], t;
      zb_u32 h;
      if (p == q) continue;
      if (p > q) { t = p; p = q; q = t; }
      h = mix(mix(0, p), q);
      for (j = h & w->mask;; j = (j + 1) & w->mask) {
        int e = w->tab[j] - 1;
        if (e < 0) {
          e = (int)(j);
          w->tab[j] = e + 1;
          ea[e] = p; eb[e] = q; et[e] = i;
          break;
        }
        if (ea[e] == p && eb[e] == q) {
          if (smooth(m, w, et[e], i, p, q)) join(w->up, et[e], i);
          break;
        }
      }
    }
  }
}

/* The shape operator averaged at every position of each joined surface
** (vertices keyed by position and group).  Triangles of joined surfaces
** that now have curvature at a vertex are no longer flat.  Their corners
** that are now the same vertex as the first one at that position (to the
** bit: position, normal and K) take its index, so a joined surface is one
** mesh across its seams as a tessellated sphere is: the shadow test's walk
** over edge neighbours and its "touching P's triangle" (shd.c) cross the
** patches' seams instead of stopping there (balls_s1_tess lit points deep
** in the spheres' shadows along the seams). */
static int average_k(tess_mesh *m, srf_work *w)
{
  int i, k, c, *grp = (int *)plat_alloc((unsigned long)m->nverts * sizeof(int) + 1);
  int *cnt = (int *)plat_alloc((unsigned long)m->nverts * sizeof(int) + 1);
  fx *sum = (fx *)plat_alloc((unsigned long)m->nverts * 6 * sizeof(fx) + 1);
  if (!grp || !cnt || !sum) { plat_free(grp); plat_free(cnt); plat_free(sum); return 0; }
  for (i = 0; i < m->nverts; i++) {
    grp[i] = -1;
    cnt[i] = 0;
    for (c = 0; c < 6; c++) sum[i * 6 + c] = 0;
  }
  for (i = 0; i < m->ntris; i++)
    if (w->up[i] >= 0)
      for (k = 0; k < 3; k++) grp[m->tris[i].v[k]] = m->tris[i].refl;
  weld(m, w, grp);
  for (i = 0; i < m->nverts; i++) {
    int u = w->wid[i];
    if (u < 0 || !JOINED(m, grp[i])) continue;
    for (c = 0; c < 6; c++) sum[u * 6 + c] = fx_add(sum[u * 6 + c], m->verts[i].k[c]);
    cnt[u]++;
  }
  for (i = 0; i < m->nverts; i++) {
    int u = w->wid[i];
    if (u < 0 || !JOINED(m, grp[i]) || cnt[u] < 2) continue;
    for (c = 0; c < 6; c++) m->verts[i].k[c] = fx_div(sum[u * 6 + c], FX_INT(cnt[u]));
  }
  for (i = 0; i < m->ntris; i++) {
    tess_tri *t = &m->tris[i];
    if (t->refl >= 0 && JOINED(m, t->refl))
      for (k = 0; k < 3; k++) {
        int v = t->v[k], u = w->wid[v];
        if (u >= 0 && u != v && same_vert(&m->verts[u], &m->verts[v])) t->v[k] = u;
      }
    if (!(t->flags & TT_FLAT) || t->refl < 0 || !JOINED(m, t->refl)) continue;
    for (k = 0; k < 3; k++)
      for (c = 0; c < 6; c++)
        if (m->verts[t->v[k]].k[c]) t->flags &= ~TT_FLAT;
  }
  plat_free(grp); plat_free(cnt); plat_free(sum);
  return 1;
}

/* Reflector numbers in the order of each group's first triangle (its
** root); refl_prim, refl_nprims. */
static void number(tess_mesh *m, srf_work *w)
{
  int i;
  m->nrefl = 0;
  for (i = 0; i < m->ntris; i++) {
    tess_tri *t = &m->tris[i];
    int r;
    if (w->up[i] < 0) continue;
    t->flags |= TT_MIRROR;
    r = root(w->up, i);
    if (r == i) {
      m->refl_prim[m->nrefl] = t->prim;
      m->refl_nprims[m->nrefl] = 1;
      t->refl = m->nrefl++;
    } else {
      t->refl = m->tris[r].refl;
      /* a new primitive of this surface (a primitive's triangles are
      ** consecutive) */
      if (t->prim != m->tris[i - 1].prim) m->refl_nprims[t->refl]++;
    }
  }
}

int srf_group(const scn_scene *s, tess_mesh *m)
{
  srf_work w;
  int i, nm = 0, ok = 0, *ea = 0;
  m->refl_prim = (int *)plat_alloc((unsigned long)(s->nprims + 1) * 2 * sizeof(int));
  if (!m->refl_prim) return 0;
  m->refl_nprims = m->refl_prim + s->nprims + 1;
  for (i = 0; i < m->ntris; i++) if (s->mats[m->tris[i].mat].ks > 0) nm++;
  m->nrefl = 0;
  if (!nm) return 1;
  w.mask = table_mask(3L * nm);
  w.up = (int *)plat_alloc((unsigned long)m->ntris * sizeof(int));
  w.wid = (int *)plat_alloc((unsigned long)m->nverts * sizeof(int) + 1);
  w.tab = (int *)plat_alloc(((unsigned long)w.mask + 1) * sizeof(int));
  ea = (int *)plat_alloc(((unsigned long)w.mask + 1) * 3 * sizeof(int));
  w.mesh = (unsigned char *)plat_alloc((unsigned long)m->ntris);
  if (w.up && w.wid && w.tab && ea && w.mesh) {
    int nmesh = 0, k = 0;
    for (i = 0; i < m->ntris; i++) {
      int kind = s->prims[m->tris[i].prim].kind;
      w.up[i] = s->mats[m->tris[i].mat].ks > 0 ? i : -1;
      w.mesh[i] = (unsigned char)(w.up[i] >= 0 && (kind == SCN_POLY || kind == SCN_PATCH));
      nmesh += w.mesh[i];
      /* a primitive's triangles (consecutive) are one surface */
      if (w.up[i] >= 0 && i > 0 && w.up[i - 1] >= 0 && m->tris[i - 1].prim == m->tris[i].prim)
        join(w.up, i - 1, i);
    }
    if (nmesh > 1) {             /* only polygons and patches join others */
      weld(m, &w, 0);
      join_edges(m, &w, ea, ea + w.mask + 1, ea + 2 * (w.mask + 1));
    }
    number(m, &w);
    for (i = 0; i < m->nrefl; i++) k |= JOINED(m, i);
    ok = !k || average_k(m, &w);
  }
  plat_free(w.up); plat_free(w.wid); plat_free(w.tab); plat_free(ea);
  plat_free(w.mesh);
  return ok;
}
