/*
** zem.c -- Z-buffered environment maps (see zem.h).
*/
#include <string.h>
#include "zem.h"
#include "cube.h"
#include "plat.h"

#define CH_MASK (((zb_u32)1 << ZEM_CHUNK_LOG2) - 1)
#define T_FAR FX_INT(1024)              /* beyond the canonical box: a miss */
#define MU_MAX FX_INT(8192)             /* line parameter cap: mu + dmu < 2^31 */

zem_entry *zem_entry_at(const zem_map *z, zb_u32 i)
{
  return &z->chunk[i >> ZEM_CHUNK_LOG2][i & CH_MASK];
}

/* A pointer table of *cap entries, *n in use, grown to hold one more;
** 0 on out of memory. */
static int table_room(void ***t, zb_u32 n, zb_u32 *cap)
{
  zb_u32 nc, k;
  void **u;
  if (n < *cap) return 1;
  nc = *cap ? 2 * *cap : 16;
  u = (void **)plat_alloc((unsigned long)nc * sizeof(void *));
  if (!u) return 0;
  for (k = 0; k < n; k++) u[k] = (*t)[k];
  plat_free(*t);
  *t = u;
  *cap = nc;
  return 1;
}

/* Chunk c of a pool (a table of *n chunks of 2^ZEM_CHUNK_LOG2 items of
** size bytes, *cap slots) made when it is the next one: the table grows
** (doubling) and the chunk is allocated.  0 beyond ZEM_MAX_CHUNKS or on
** out of memory.  The entry and flux pools both grow this way. */
static int chunk_room(void ***t, zb_u32 c, zb_u32 *n, zb_u32 *cap,
                      unsigned long size)
{
  if (c >= ZEM_MAX_CHUNKS) return 0;
  if (c < *n) return 1;
  if (!table_room(t, *n, cap)) return 0;
  (*t)[c] = plat_alloc(((unsigned long)CH_MASK + 1) * size);
  if (!(*t)[c]) return 0;
  *n = c + 1;
  return 1;
}

fx *zem_flux_new(zem_map *z, zem_entry *en)
{
  zb_u32 i = z->nflux ? z->nflux : 1, c = i >> ZEM_CHUNK_LOG2;  /* 0: none */
  fx *f;
  void **t = (void **)z->fchunk;
  int ok = chunk_room(&t, c, &z->nfchunk, &z->capfchunk, 3 * sizeof(fx));
  z->fchunk = (fx **)t;
  if (!ok) { z->oom = 1; return 0; }
  z->nflux = i + 1;
  en->lit = i;
  f = z->fchunk[c] + 3 * (i & CH_MASK);
  f[0] = f[1] = f[2] = 0;
  return f;
}

void zem_acc_add(zem_acc *a, fx v)
{
  zb_u32 l;
  if (v <= 0) return;
  l = (a->lo + (zb_u32)v) & 0xFFFFFFFFUL;
  if (l < a->lo) a->hi++;
  a->lo = l;
}

fx zem_acc_ratio(const zem_acc *a, const zem_acc *b)
{
  zb_u32 ah = a->hi, al = a->lo, bh = b->hi, bl = b->lo;
  while (ah || bh || al >= 0x40000000UL || bl >= 0x40000000UL) {
    al = (al >> 1) | ((ah & 1U) << 31); ah >>= 1;
    bl = (bl >> 1) | ((bh & 1U) << 31); bh >>= 1;
  }
  if (bl == 0) return 0;
  return fx_muldiv((zb_i32)al, FX_ONE, (zb_i32)bl);
}

/* Reflector refl's triangles [t0, t1) of run k (or all of them, k -1:
** a mesh without runs): the loop zem_init's bounds take. */
static int refl_run(const tess_mesh *m, int refl, int k, int *t0, int *t1)
{
  if (!m->rgrp) { *t0 = 0; *t1 = m->ntris; return k < 0; }
  if (k < 0 || m->rgrp[refl] + k >= m->rgrp[refl + 1]) return 0;
  *t0 = m->grp[m->rgrp[m->rgrp[refl] + k]].t0;
  *t1 = m->grp[m->rgrp[m->rgrp[refl] + k]].t1;
  return 1;
}

void zem_init(zem_map *z, const tess_mesh *m, int refl, int n)
{
  v3 lo = v3_make(FX_MAX, FX_MAX, FX_MAX), hi = v3_make(FX_MIN, FX_MIN, FX_MIN);
  fx r = 0;
  int i, f, k, g, t0, t1;
  z->refl = refl;
  z->prim = m->refl_prim[refl];
  z->n = n;
  for (g = m->rgrp ? 0 : -1; refl_run(m, refl, g, &t0, &t1); g++)
    for (i = t0; i < t1; i++) {
      const tess_tri *t = &m->tris[i];
      if (t->refl != refl) continue;
      for (k = 0; k < 3; k++) v3_grow(&lo, &hi, m->verts[t->v[k]].p);
    }
  z->c = v3_make(fx_sar(lo.x, 1) + fx_sar(hi.x, 1), fx_sar(lo.y, 1) + fx_sar(hi.y, 1),
                 fx_sar(lo.z, 1) + fx_sar(hi.z, 1));
  {
    /* each vertex once (out of memory: each triangle's, the same r) */
    unsigned char *seen = (unsigned char *)plat_alloc((unsigned long)m->nverts / 8 + 1);
    if (seen) memset(seen, 0, (size_t)m->nverts / 8 + 1);
    for (g = m->rgrp ? 0 : -1; refl_run(m, refl, g, &t0, &t1); g++)
      r = cube_radius(m, t0, t1, refl, z->c, r, seen);
    plat_free(seen);
  }
  z->radius = r;
  /* near plane: inside the reflector's own sphere (r/4), at most 1/64 as
  ** the shadow faces', at least 1/4096 so that q = near/zeta keeps bits
  ** at the far side of the canonical box */
  z->near = r / 4 < FX_ONE / 64 ? r / 4 : FX_ONE / 64;
  if (z->near < FX_ONE / 4096) z->near = FX_ONE / 4096;
  z->facemask = 0;
  z->finalized = 0;
  z->oom = 0;
  z->planar = 0;
  z->lean = 0;
  z->compact = 0;
  z->nkept = 0;
  for (f = 0; f < 6; f++) {
    z->head[f] = 0;
    z->bmax[f] = 0;
    rast_cube_face(&z->face[f], z->c, f, n, z->near);
  }
  z->chunk = 0; z->nchunk = z->capchunk = 0;
  z->fchunk = 0; z->nflux = z->nfchunk = z->capfchunk = 0;
  z->cull = 0; z->ncull = -1;
  for (k = 0; k < ZEM_PRIM_LIT / 8; k++) z->prim_lit[k] = 0;
  z->nent = 0;
  z->maxlist = z->traces = z->steps = z->hits = 0;
  z->texels = z->used = 0;
  z->lit = z->deposits = z->lost = z->hidden = 0;
  for (k = 0; k < 3; k++) {
    z->flux_in[k].hi = z->flux_in[k].lo = 0;
    z->flux_dep[k].hi = z->flux_dep[k].lo = 0;
  }
}

static zb_u32 new_entry(zem_map *z)
{
  zb_u32 i = z->nent, c = i >> ZEM_CHUNK_LOG2;
  void **t;
  int ok;
  if (c < z->nchunk) return z->nent++;         /* room in the last chunk */
  t = (void **)z->chunk;
  ok = chunk_room(&t, c, &z->nchunk, &z->capchunk, sizeof(zem_entry));
  z->chunk = (zem_entry **)t;
  if (!ok) return 0;
  z->nent++;
  return i;
}

/* (zem.h) A one-sided surface's (TT_CULL: spheres, cones; the camera
** does not see their backs either). */
int zem_away(const zem_map *z, const tess_tri *t)
{
  return (t->flags & TT_CULL) && t->refl != z->refl &&
         fx_add(fx_sub(v3_dot(t->n, z->c), t->d), fx_add(z->radius, FX_ONE / 256)) < 0;
}

/* The triangles that face away (z->ncull of them), as a bit per triangle
** (z->cull).  A lean map keeps no bits and asks zem_away() of each
** triangle a scan meets: ncull 1 says "some may", without a pass over the whole
** mesh (a map of balls_s3 asks for a few hundred of its 37,286). */
static int cull_set(zem_map *z, const tess_mesh *m)
{
  int i;
  z->ncull = 0;
  if (z->lean) { z->ncull = 1; return 1; }
  z->cull = (unsigned char *)plat_alloc((unsigned long)m->ntris / 8 + 1);
  if (!z->cull) return 0;
  for (i = 0; i <= m->ntris / 8; i++) z->cull[i] = 0;
  for (i = 0; i < m->ntris; i++)
    if (zem_away(z, &m->tris[i])) {
      z->cull[i >> 3] |= (unsigned char)(1U << (i & 7));
      z->ncull++;
    }
  return 1;
}

static int culled(const zem_map *z, const tess_mesh *m, int t)
{
  if (z->ncull <= 0) return 0;
  return z->cull ? z->cull[t >> 3] >> (t & 7) & 1 : zem_away(z, &m->tris[t]);
}

typedef struct build_ctx {
  zem_map *z;
  const tess_mesh *m;
  int face, oom;
} build_ctx;

/* Not the map's own reflector (cube_scan's take). */
static int not_own(const void *ctx, const tess_tri *t)
{
  const zem_map *z = ((const build_ctx *)ctx)->z;
  const tess_mesh *m = ((const build_ctx *)ctx)->m;
  return t->refl != z->refl && !culled(z, m, (int)(t - m->tris));
}

/* Every fragment enters its texel's list, kept sorted nearest first
** (largest q).  Lists are short (a few surfaces a direction). */
static void zem_span(const rast_poly *p, int y, int x0, int x1)
{
  build_ctx *b = (build_ctx *)p->ctx;
  zem_map *z = b->z;
  zb_u32 *head = z->head[b->face] + (long)y * z->n;
  zb_i32 q, qc;
  int x;
  for (x = x0, q = rast_q(p, x0, y);; q += p->dq) {
    zb_u32 prev = 0, cur = head[x], e = new_entry(z);
    zem_entry *ne;
    unsigned long len = 1;
    if (!e) { b->oom = 1; return; }
    /* q steps within rast_q's slack; entries keep q in [0, 2^30] */
    ZB_CHECK(q >= -RAST_QSLACK && q <= RAST_QMAX + RAST_QSLACK);
    qc = q < 0 ? 0 : q > RAST_QMAX ? RAST_QMAX : q;
    while (cur && zem_entry_at(z, cur)->q > qc) {
      prev = cur;
      cur = zem_entry_at(z, cur)->next;
      len++;
    }
    ne = zem_entry_at(z, e);
    ZB_CHECK(!prev || zem_entry_at(z, prev)->q >= qc);
    ZB_CHECK(!cur || zem_entry_at(z, cur)->q <= qc);
    ne->q = qc; ne->tri = p->tri; ne->next = cur;
    ne->lit = 0;
    if (prev) zem_entry_at(z, prev)->next = e;
    else head[x] = e;
    while (cur) { len++; cur = zem_entry_at(z, cur)->next; }
    if (len > z->maxlist) z->maxlist = len;
    if (++x >= x1) break;
  }
}

int zem_build(zem_map *z, const tess_mesh *m, int facemask)
{
  int f;
  long nn = (long)z->n * z->n;
  ZB_CHECK(!z->compact);
  if (z->nent == 0) {                          /* entry 0: the null one */
    new_entry(z);
    if (!z->nchunk) return 0;
  }

  if (z->ncull < 0 && !cull_set(z, m)) return 0;
  for (f = 0; f < 6; f++) {
    build_ctx b;
    if (!(facemask & (1 << f)) || z->head[f]) continue;
    z->head[f] = (zb_u32 *)plat_alloc((unsigned long)nn * sizeof(zb_u32));
    if (!z->head[f]) return 0;
    memset(z->head[f], 0, (size_t)nn * sizeof(zb_u32));
    b.z = z; b.m = m; b.face = f; b.oom = 0;
    /* no outcode table: the runs outside the face are skipped whole,
    ** and rast_tri rejects the rest itself */
    cube_scan_runs(&z->face[f], 0, f, m, CUBE_ALL_BUT(z->refl), not_own,
                   zem_span, &b, &b.oom);
    if (b.oom) return 0;
    /* per 8x8 block the nearest depth (largest q) of any entry: the DDA
    ** skips the lists of blocks that hold nothing as near as the ray */
    {
      int nb = ZEM_NBLK(z->n), bi, bj;
      zb_i32 *bm = (zb_i32 *)plat_alloc((unsigned long)nb * nb * 2 * sizeof(zb_i32));
      if (!bm) return 0;
      memset(bm, 0, (size_t)nb * nb * 2 * sizeof(zb_i32));
      for (bj = 0; bj < z->n; bj++)
        for (bi = 0; bi < z->n; bi++) {
          zb_u32 e = z->head[f][(long)bj * z->n + bi];
          zb_i32 *t = &bm[(long)(bj >> ZEM_BLK_LOG2) * nb + (bi >> ZEM_BLK_LOG2)];
          if (e && zem_entry_at(z, e)->q > *t) *t = zem_entry_at(z, e)->q;
          if (e) z->used++;
        }
      z->bmax[f] = bm;
    }
    z->facemask |= 1 << f;
    z->texels += (unsigned long)nn;
  }
  return 1;
}

void zem_free(zem_map *z)
{
  int f, k;
  for (f = 0; f < 6; f++) {
    plat_free(z->head[f]); z->head[f] = 0;
    plat_free(z->bmax[f]); z->bmax[f] = 0;
  }
  for (k = 0; k < (int)z->nchunk; k++) plat_free(z->chunk[k]);
  plat_free(z->chunk);
  z->chunk = 0; z->nchunk = z->capchunk = 0;
  for (k = 0; k < (int)z->nfchunk; k++) plat_free(z->fchunk[k]);
  plat_free(z->fchunk);
  z->fchunk = 0; z->nflux = z->nfchunk = z->capfchunk = 0;
  plat_free(z->cull);
  z->cull = 0; z->ncull = -1;
  for (k = 0; k < ZEM_PRIM_LIT / 8; k++) z->prim_lit[k] = 0;
  z->nent = 0;
  z->facemask = 0;
}

void zem_release(zem_map *z)
{
  zb_u32 ne = z->nent;
  zem_free(z);
  z->nent = ne;                 /* a counter now: no entry is left */
}

int zem_texel(const zem_map *z, v3 P, fx *u, fx *v)
{
  v3 cam;
  int f = rast_cube_dir(v3_sub(P, z->c), &cam);
  const rast_view *w = &z->face[f];
  if (cam.z <= 0) { *u = w->cx; *v = w->cy; return f; }
  rast_cube_uv(w, cam, u, v);
  return f;
}

/* Texel centre direction (face-axis component 1) of texel (i, j) of face
** f; a texel beyond the face's edge becomes the texel of the neighbouring
** face that the same direction falls in (splats and filters cross the
** seams).  0 if it falls nowhere. */
static int texel_dir(const zem_map *z, int *f, int *i, int *j, v3 *d)
{
  *d = rast_cube_ray(&z->face[*f], 2 * *i + 1, 2 * *j + 1);
  if (*i < 0 || *j < 0 || *i >= z->n || *j >= z->n) {
    v3 cam;
    fx u, v;
    *f = rast_cube_dir(*d, &cam);
    if (cam.z <= 0) return 0;
    rast_cube_uv(&z->face[*f], cam, &u, &v);
    *i = (int)fx_floor(u);
    *j = (int)fx_floor(v);
    if (*i < 0 || *j < 0 || *i >= z->n || *j >= z->n) return 0;
    *d = rast_cube_ray(&z->face[*f], 2 * *i + 1, 2 * *j + 1);
  }
  return z->head[*f] != 0;
}

/* Depth q (2.30) and irradiance factor g = |n.d| / zeta^2 of the plane of
** triangle t along direction d from C; 0 if the plane is not ahead. */
static int plane_at(const zem_map *z, const tess_tri *t, v3 d, zb_i32 *q, fx *g)
{
  fx den = v3_dot(t->n, d), zeta;
  if (den == 0) return 0;
  zeta = fx_div(fx_sub(t->d, v3_dot(t->n, z->c)), den);
  if (zeta <= z->near) return 0;
  if (q) *q = fx_qinv(z->near, zeta);
  if (g) *g = fx_div(fx_abs(den), fx_mul(zeta, zeta));
  return 1;
}

/* The last entry of surface prim (TESS_SURF) in texel (i, j) (inside
** built face f), 0 if none; *cnt: how many it holds. */
static zb_u32 prim_entry(const zem_map *z, const tess_mesh *m, int f, int i,
                         int j, int prim, int *cnt)
{
  zb_u32 e, one = 0;
  *cnt = 0;
  for (e = z->head[f][(long)j * z->n + i]; e; e = zem_entry_at(z, e)->next)
    if (TESS_SURF(m, &m->tris[zem_entry_at(z, e)->tri]) == prim) { one = e; ++*cnt; }
  return one;
}

/* The entry of triangle tri's surface (TESS_SURF: its primitive, or its
** reflector's joined surface) in texel (i, j) of
** face f.  Most texels hold one fragment of a primitive: that one is it;
** when there are several (the far side of a sphere), the one nearest to
** the depth of tri's plane along the texel's centre ray. */
zb_u32 zem_find_plane(const zem_map *z, const tess_mesh *m, int f, int i,
                      int j, int tri)
{
  return zem_find_surf(z, m, f, i, j, tri, TESS_SURF(m, &m->tris[tri]));
}

zb_u32 zem_find_surf(const zem_map *z, const tess_mesh *m, int f, int i,
                     int j, int tri, int prim)
{
  int cnt;
  zb_u32 one;
  zb_i32 q;
  v3 d;
  if (i >= 0 && j >= 0 && i < z->n && j < z->n) {
    if (!z->head[f]) return 0;
  } else if (!texel_dir(z, &f, &i, &j, &d)) return 0;
  one = prim_entry(z, m, f, i, j, prim, &cnt);
  if (cnt <= 1) return one;
  if (!texel_dir(z, &f, &i, &j, &d) || !plane_at(z, &m->tris[tri], d, &q, 0))
    return one;
  return zem_find(z, m, f, i, j, prim, q);
}

/* After the light passes: every entry's flux becomes the irradiance of its
** own patch, E = flux |n.d| / zeta^2 (zem.h), so lookups only filter. */
void zem_finalize(zem_map *z, const tess_mesh *m)
{
  int f, i, j, c, nb = ZEM_NBLK(z->n);
  if (z->finalized) return;
  z->finalized = 1;
  for (f = 0; f < 6; f++) {
    const rast_view *w = &z->face[f];
    if (!z->head[f]) continue;
    for (j = 0; j < z->n; j++) {
      /* the texel centre ray, rast_cube_ray's sums in its order (as
      ** texel_dir gives it inside a built face): the row's part once */
      v3 dn = v3_scale(w->down, fx_div(FX_INT(2 * j + 1 - w->h), FX_INT(w->h)));
      for (i = 0; i < z->n; i++) {
        zb_u32 e;
        int have = 0;
        v3 d;
        for (e = z->head[f][(long)j * z->n + i]; e; e = zem_entry_at(z, e)->next) {
          zem_entry *en = zem_entry_at(z, e);
          fx g, *fl;
          /* every list sorted nearest first, q in [0, 2^30] */
          ZB_CHECK(en->q >= 0 && en->q <= RAST_QMAX);
          ZB_CHECK(!en->next || zem_entry_at(z, en->next)->q <= en->q);
          if (!en->lit) continue;
          fl = zem_flux_at(z, en->lit);
          if (!(fl[0] | fl[1] | fl[2])) continue;
          if (!have) {
            d = v3_add(w->fwd, v3_add(v3_scale(w->right, fx_div(FX_INT(2 * i + 1 - w->w),
                                                                FX_INT(w->w))), dn));
            have = 1;
          }
          {
            int p = TESS_SURF(m, &m->tris[en->tri]);
            if (p < ZEM_PRIM_LIT) z->prim_lit[p >> 3] |= (unsigned char)(1U << (p & 7));
            z->bmax[f][(long)nb * nb + (long)(j >> ZEM_BLK_LOG2) * nb + (i >> ZEM_BLK_LOG2)] |=
              ZEM_PRIM_BIT(p);
          }
          if (!plane_at(z, &m->tris[en->tri], d, 0, &g)) g = 0;
          for (c = 0; c < 3; c++) fl[c] = fx_mul(fl[c], g);
        }
      }
    }
  }
}

zb_u32 zem_find(const zem_map *z, const tess_mesh *m, int f, int i, int j,
                int prim, zb_i32 q)
{
  zb_u32 e, best = 0;
  zb_i32 bd = 0, tol = q / 8;                  /* same surface: within 12% */
  if (!z->head[f] || i < 0 || j < 0 || i >= z->n || j >= z->n) return 0;
  for (e = z->head[f][(long)j * z->n + i]; e; e = zem_entry_at(z, e)->next) {
    const zem_entry *en = zem_entry_at(z, e);
    zb_i32 d;
    if (TESS_SURF(m, &m->tris[en->tri]) != prim) continue;
    d = en->q > q ? en->q - q : q - en->q;
    if (d <= tol && (!best || d < bd)) { best = e; bd = d; }
  }
  return best;
}

#define Q_LIM FX_Q_ONE       /* 2^30: q, steps and windows stay within */

/* a + b and a / b capped at +-2^30 without touching the overflow
** count: in the DDA, "beyond the face" and "radial ray" are where these
** are unbounded, and only their order matters. */
static zb_i32 sadd(zb_i32 a, zb_i32 b)
{
  if (b > 0 && a > Q_LIM - b) return Q_LIM;
  if (b < 0 && a < -Q_LIM - b) return -Q_LIM;
  return a + b;
}

static zb_i32 smulq(zb_i32 a, fx b)         /* a * b / 2^16, capped */
{
  zb_u32 h, l;
  fx_mul64(a, b, &h, &l);
  if (fx_s32(h) >= 0x4000 || fx_s32(h) < -0x4000) {
    int neg = (a < 0) != (b < 0);
    return neg ? -Q_LIM : Q_LIM;
  }
  return fx_mulshift(a, b, 16);
}

FX_INL fx cdiv(fx a, fx b)
{
  fx ua = fx_abs(a), ub = fx_abs(b);
  int neg = (a < 0) != (b < 0);
  if (ub == 0 || ua / 16384 >= ub) return neg ? -FX_INT(16384) : FX_INT(16384);
  return fx_div(a, b);
}

fx zem_plane_t(const tess_tri *t, v3 W, v3 r)
{
  fx den = v3_dot(t->n, r);
  return den == 0 ? -FX_ONE : cdiv(fx_sub(t->d, v3_dot(t->n, W)), den);
}

/* Ray parameter at line parameter mu of a face segment that starts at
** t0 with face-camera start depth z0 and direction depth component rz:
** t = t0 + mu z0 / (1 - mu rz). */
FX_INL fx seg_t(fx t0, fx z0, fx rz, fx mu)
{
  fx den, num;
  /* beyond the box, or a ray all but parallel to its direction seen from
  ** C (1 - mu rz below 2^-12): no finite point here */
  if (mu >= FX_INT(1024) || z0 >= FX_INT(1024)) return T_FAR;
  den = FX_ONE - fx_mul(mu, rz);                /* |mu rz| < 2^15: fits */
  if (den <= FX_ONE / 4096) return T_FAR;
  num = fx_mul(mu, z0);                         /* < 2^20 / 2^16 units  */
  num = cdiv(num, den);
  return num >= T_FAR - t0 ? T_FAR : t0 + num;
}

#define ZEM_NCACHE 32         /* planes cached a trace (a power of 2, at
                                 most 32: cvalid's bits) */
typedef struct hit_state {
  const zem_map *z;
  const tess_mesh *m;
  v3 W, r;
  fx tmin;
  fx tc, z0, rz, mu, dmu;   /* the segment and step, for the t window */
  int range;                /* bits 1, 2: tlo, thi hold this step's    */
                            /* accepted range (its near, far end)    */
  fx tlo, thi;
  fx best;
  int tri;
  int ctri[ZEM_NCACHE];     /* planes met so far (cvalid: which): triangle, */
  fx cth[ZEM_NCACHE];       /* ray distance; slot tri mod ZEM_NCACHE */
  zb_u32 cvalid;            /* bit c: slot c holds a plane           */
  int behind;               /* a triangle whose plane is not beyond  */
                            /* tmin (-1: none yet): never a hit      */
  zem_accept_fn acc;        /* the caller's test of a hit (0: none)  */
  void *actx;
} hit_state;


/* Depth window of a step at q: two steps of q (tdq) either side, plus
** 8/n of the depth for slanted surfaces whose depth changes across the
** texel (n = 2^nsh, or nsh < 0).  Non-decreasing in q; <= 2^30. */
static zb_i32 window(zb_i32 q, zb_i32 tdq, int n, int nsh)
{
  zb_i32 t2 = q <= 0 ? 0 : nsh >= 0 ? q >> nsh : q / n;
  t2 = t2 >= Q_LIM / 8 ? Q_LIM : t2 * 8;       /* n < 8 (zem=1..7) */
  return t2 >= Q_LIM - tdq ? Q_LIM : tdq + t2;
}

/* Steps the DDA takes at once where the map is dark; steps it takes one
** by one after a run that was not dark before it asks again (measured,
** i386 instructions of every scene in scenes/: a run that was not dark is
** near a surface, so asking again soon rarely pays; 16 beats 4, 8, 12
** and 32 on all but cup.nff, where 12 is 0.1% better). */
#define ZEM_RUN 8
#define ZEM_BACKOFF 16

/* Would the next ZEM_RUN steps (from X, Y, q; the previous texel
** (pi, pj), pi < 0: none) look at no texel?  Every texel they look at
** (samples and corners) lies in the box of their first and last samples
** and the previous texel; every window's low edge q - tol is at least
** min(q) - window(max(q)) (q is monotone along the run, the window
** non-decreasing in q).  Yes when no block under the box holds an entry
** that near: then the steps one by one would visit nothing.  (Exact:
** this only skips work.) */
/* (rX, rY, rq: ZEM_RUN - 1 steps of X, Y and q; the caller asks only
** when n >= 8 and |dq| <= 2^27) */
static int dark_run(const zb_i32 *bm, int n, int nsh, fx X, fx Y, fx rX,
                    fx rY, zb_i32 q, zb_i32 rq, zb_i32 tdq, int pi, int pj)
{
  int i0 = (int)fx_floor(X), i1 = (int)fx_floor(X + rX);
  int j0 = (int)fx_floor(Y), j1 = (int)fx_floor(Y + rY);
  int t, bw = ZEM_NBLK(n), bi, bj;
  zb_i32 qe, lo, hi, low;
  if (i0 > i1) { t = i0; i0 = i1; i1 = t; }
  if (j0 > j1) { t = j0; j0 = j1; j1 = t; }
  if (pi >= 0) {
    if (pi < i0) i0 = pi;
    if (pi > i1) i1 = pi;
    if (pj < j0) j0 = pj;
    if (pj > j1) j1 = pj;
  }
  if (i0 < 0) i0 = 0;
  if (j0 < 0) j0 = 0;
  if (i1 >= n) i1 = n - 1;
  if (j1 >= n) j1 = n - 1;
  if (i0 > i1 || j0 > j1) return 1;             /* all outside the face */
  qe = q + rq;                                  /* |dq| <= 2^27: no wrap */
  if (qe > Q_LIM) qe = Q_LIM;                   /* sadd's caps, step by step */
  if (qe < -Q_LIM) qe = -Q_LIM;
  lo = q < qe ? q : qe;
  hi = q < qe ? qe : q;
  low = lo - window(hi, tdq, n, nsh);
  i0 >>= ZEM_BLK_LOG2; i1 >>= ZEM_BLK_LOG2;
  j1 >>= ZEM_BLK_LOG2;
  for (bm += (long)(j0 >> ZEM_BLK_LOG2) * bw + i0, bj = j0 >> ZEM_BLK_LOG2; bj <= j1;
       bj++, bm += bw)
    for (bi = 0; bi <= i1 - i0; bi++)
      if (bm[bi] >= low) return 0;
  return 1;
}

/* Entry en, whose depth lies in the step's window: refined on its
** triangle's plane; the nearest accepted hit is kept. */
static void consider(hit_state *h, const zem_entry *en)
{
  fx th;
  int tri;
  {
    /* the ray meets a triangle's plane at one distance: cache it (direct
    ** mapped: one compare; the distance is the same whichever is kept) */
    int c = (int)((zb_u32)en->tri & (ZEM_NCACHE - 1));
    if ((h->cvalid >> c & 1U) && h->ctri[c] == en->tri) th = h->cth[c];
    else {
      th = zem_plane_t(&h->m->tris[en->tri], h->W, h->r);
      h->cvalid |= (zb_u32)1 << c;
      h->ctri[c] = en->tri;
      h->cth[c] = th;
    }
  }
  if (th <= h->tmin) { h->behind = en->tri; return; }
  /* accept hits within three steps of this one (in ray distance); each
  ** end once a step, for every texel and entry it looks at, and the near
  ** one only for a hit not beyond the far one */
  if (!(h->range & 2)) {
    h->thi = seg_t(h->tc, h->z0, h->rz, h->mu + 3 * h->dmu);
    h->range |= 2;
  }
  if (th > h->thi + h->z->near) return;
  if (!(h->range & 1)) {
    fx ma = h->mu - 3 * h->dmu;
    /* mu = 0 only at a segment's first step (steps add dmu > 0) */
    h->tlo = h->mu == 0 ? h->tc : seg_t(h->tc, h->z0, h->rz, ma < 0 ? 0 : ma);
    h->range |= 1;
  }
  if (th < h->tlo - h->z->near) return;
  tri = en->tri;
  if (h->acc && (!h->acc(h->actx, &tri, &th) || th <= h->tmin)) return;
  if (h->tri < 0 || th < h->best) { h->best = th; h->tri = tri; }
}

/* Candidates of a texel whose list starts at en (its q at least qlo:
** head_near): entries whose depth lies in the window [qlo, qhi] are
** considered. */
static void visit(hit_state *h, const zem_entry *en, zb_i32 qlo, zb_i32 qhi)
{
  const zem_map *z = h->z;
  for (;;) {
    if (en->q <= qhi) consider(h, en);
    if (!en->next) break;
    en = zem_entry_at(z, en->next);
    if (en->q < qlo) break;                    /* sorted: the rest is farther */
  }
}

/* A texel's list, head e, holds an entry at q >= qlo (sorted: the first
** does); *en: that entry. */
static int head_near(const zem_map *z, zb_u32 e, zb_i32 qlo, const zem_entry **en)
{
  return e && (*en = zem_entry_at(z, e))->q >= qlo;
}

/* The ray seen from C, on one cube face, is the line P0 + mu delta of
** the face plane (P0 = start direction, delta = r_xy - r_z P0), and its
** reciprocal depth is q0 (1 - mu r_z): both linear in mu.  The DDA steps
** mu by one texel along the major axis: three adds a step, then a
** compare with the texel's list.  A face's segment of the ray: its
** set-up (dda_setup) apart from its walk (dda_walk), as Doom keeps a
** span's set-up apart from R_DrawSpan. */
typedef struct dda {
  int f;                    /* the face                                 */
  fx mex;                   /* the segment ends at mu = mex              */
  int ends;                 /* ... because the ray's direction is there  */
  int jump;                 /* ... because it passes near C: jump past   */
  int K;                    /* steps at most                             */
  fx X, Y, ddX, ddY;        /* texel coordinates at mu = 0, and a step   */
  zb_i32 q0, dq, tdq;       /* q at mu = 0, a step of it, two (capped)   */
} dda;

/* The segment of the ray that starts at ray distance tc (from a, the
** start relative to C) on the face it is in; fills d and the segment
** fields of h.  0: no segment (far outside the box, or out of memory for
** the face, z->oom). */
static int dda_setup(hit_state *h, zem_map *z, v3 a, fx tc, int pass,
                     fx tstar, dda *d)
{
  v3 p = v3_add(a, v3_scale(h->r, tc)), pc, rc;
  int f = rast_cube_dir(p, &pc);
  const rast_view *w = &z->face[f];
  fx p0x, p0y, dx, dy, mex = MU_MAX, mend, D, dmu;
  zb_i32 dq;
  if (v3_maxabs(p) > FX_INT(256) || pc.z <= 0) return 0;  /* far outside the box */
  /* faces are built when a ray first enters them: a face no reflected
  ** ray reaches costs nothing */
  if (!z->head[f] && !zem_build(z, h->m, 1 << f)) { z->oom = 1; return 0; }
  rc = rast_face_vec(f, h->r);
  p0x = fx_div(pc.x, pc.z);
  p0y = fx_div(pc.y, pc.z);
  dx = rc.x - fx_mul(rc.z, p0x);
  dy = rc.y - fx_mul(rc.z, p0y);
  /* the line reaches the ray's own direction at mu = 1/rz; a direction
  ** (almost) parallel to the face never does (2 MU_MAX: beyond any exit,
  ** so the ray goes on to the next face) */
  mend = rc.z > FX_ONE / 16384 ? fx_recip(rc.z) : 2 * MU_MAX;
  if (dx > 0) { fx e = cdiv(FX_ONE - p0x, dx); if (e < mex) mex = e; }
  if (dx < 0) { fx e = cdiv(-FX_ONE - p0x, dx); if (e < mex) mex = e; }
  if (dy > 0) { fx e = cdiv(FX_ONE - p0y, dy); if (e < mex) mex = e; }
  if (dy < 0) { fx e = cdiv(-FX_ONE - p0y, dy); if (e < mex) mex = e; }
  d->ends = d->jump = 0;
  if (mend <= mex) { mex = mend; d->ends = 1; }
  if (pass && tstar > tc) {
    /* the ray passes within a few near-plane distances of C: run this
    ** face up to just before, then jump past C (the map's projection is
    ** singular there) */
    fx sl = tstar - 2 * z->near - tc, den = pc.z + fx_mul(sl, rc.z);
    fx mc = sl <= 0 ? 0 : den > 0 ? cdiv(sl, den) : mex;
    if (mc < mex) { mex = mc; d->ends = 0; d->jump = 1; }
  }
  if (mex < 0) mex = 0;
  D = fx_mul(fx_abs(dx) > fx_abs(dy) ? fx_abs(dx) : fx_abs(dy), w->f);
  /* one texel a step; a line that moves less than 1/4096 texel per unit
  ** of mu is covered by one step */
  dmu = D > FX_ONE / 4096 ? fx_recip(D) : mex;
  if (dmu > mex || dmu <= 0) dmu = mex > 0 ? mex : 1;
  d->K = (int)fx_floor(fx_div(mex, dmu)) + 1;
  if (d->K > 4 * z->n) d->K = 4 * z->n;
  ZB_CHECK(d->K >= 1 && d->K <= 4 * z->n && dmu > 0 && mex >= 0);
  /* start nearer than the near plane (a light or eye inside the map's
  ** sphere): the depth scale saturates at the near plane */
  d->q0 = pc.z <= z->near ? FX_Q_ONE : fx_qinv(z->near, pc.z);
  d->dq = dq = -smulq(smulq(d->q0, dmu), rc.z);
  d->X = w->cx + fx_mul(w->f, p0x);
  d->Y = w->cy + fx_mul(w->f, p0y);
  d->ddX = fx_mul(fx_mul(dmu, dx), w->f);
  d->ddY = fx_mul(fx_mul(dmu, dy), w->f);
  d->f = f;
  d->mex = mex;
  h->tc = tc; h->z0 = pc.z; h->rz = rc.z; h->dmu = dmu;
  d->tdq = sadd(dq < 0 ? -dq : dq, dq < 0 ? -dq : dq);   /* two steps of q */
  return 1;
}

/* The walk of segment d: at most d->K + 1 steps, or to mu > mex.  A
** step visits the texel at its sample and, when both coordinates changed,
** the two corner texels; a texel is looked at when it is inside the face
** and holds something as near as the window (runs of steps are skipped
** where no 8x8 block under them does: dark_run).  Returns 1 on
** a hit (h->tri, h->best); *steps: the steps taken. */
static int dda_walk(hit_state *h, const dda *d, int nsh, int *steps)
{
  const zem_map *z = h->z;
  int n = z->n, f = d->f, K = d->K, k, kr, pi = -1, pj = -1;
  const zb_i32 *bm = z->bmax[f];
  const zb_u32 *hd = z->head[f];
  const zem_entry *en = 0;
  fx X = d->X, Y = d->Y, ddX = d->ddX, ddY = d->ddY, mu = 0, dmu = h->dmu, mex = d->mex;
  zb_i32 q = d->q0, dq = d->dq, tdq = d->tdq, tol, qlo, qhi, rq = 0;
  fx rX = (ZEM_RUN - 1) * ddX, rY = (ZEM_RUN - 1) * ddY;
  /* q, dq, tdq lie in [-2^30, 2^30] (capped): q - tol cannot wrap, and
  ** a window edge beyond +-2^30 compares as the cap would (entries'
  ** q lie in [0, 2^30]). */
  /* A texel is visited when it is inside the face and its nearest entry
  ** is as near as the window (else visit would stop at it: the call is
  ** saved; the block's bound, a cheaper test of the same, filters little
  ** once a run of steps was not dark: cup.nff -3.8 M i386 instructions
  ** without it, dish_focus +0.9 M) */
#define ZEM_NEED(i, j) ((unsigned)(i) < (unsigned)n && (unsigned)(j) < (unsigned)n \
                        && head_near(z, hd[(long)(j) * n + (i)], qlo, &en) \
                        && (en->tri != h->behind || en->next))
  /* dark runs only where dark_run's bounds hold (else never asked) */
  kr = n >= 8 && dq <= Q_LIM / 8 && dq >= -Q_LIM / 8 ? 0 : K + 1;
  if (!kr) rq = (ZEM_RUN - 1) * dq;
  for (k = 0; k <= K; ) {
    int i, j;
    if (k >= kr && k + ZEM_RUN - 1 <= K) {
      if (dark_run(bm, n, nsh, X, Y, rX, rY, q, rq, tdq, pi, pj)) {
        /* the next ZEM_RUN steps look at no texel: only step (at once
        ** when the line does not end within them; dark_run holds |dq|
        ** <= 2^27, so the capped sum is that of the steps) */
        int st;
        if (mu + ZEM_RUN * dmu <= mex) {
          pi = (int)fx_floor(X + (ZEM_RUN - 1) * ddX);
          pj = (int)fx_floor(Y + (ZEM_RUN - 1) * ddY);
          X += ZEM_RUN * ddX; Y += ZEM_RUN * ddY; mu += ZEM_RUN * dmu;
          q = sadd(q, ZEM_RUN * dq);
          k += ZEM_RUN;
          continue;
        }
        for (st = 0; st < ZEM_RUN; st++) {
          if (st == ZEM_RUN - 1) { pi = (int)fx_floor(X); pj = (int)fx_floor(Y); }
          X += ddX; Y += ddY; mu += dmu;
          q = sadd(q, dq);
          k++;
          if (mu > mex) break;
        }
        if (mu > mex) break;
        continue;
      }
      kr = k + ZEM_BACKOFF;        /* not dark: ask again a few steps on */
    }
    i = (int)fx_floor(X); j = (int)fx_floor(Y);
    tol = window(q, tdq, n, nsh);
    h->mu = mu;
    h->range = 0;
    qlo = q - tol;
    qhi = tol >= Q_LIM - q ? Q_LIM : q + tol;
    if (ZEM_NEED(i, j)) visit(h, en, qlo, qhi);
    if (pi >= 0 && i != pi && j != pj) {
      if (ZEM_NEED(pi, j)) visit(h, en, qlo, qhi);
      if (ZEM_NEED(i, pj)) visit(h, en, qlo, qhi);
    }
    k++;
    if (h->tri >= 0) { *steps = k; return 1; }
    pi = i; pj = j;
    /* |ddX|, |ddY| <= one texel and K <= 4n steps: X, Y, mu stay small */
    X += ddX; Y += ddY; mu += dmu;
    q = sadd(q, dq);
    if (mu > mex) break;
  }
#undef ZEM_NEED
  *steps = k;
  return 0;
}

int zem_trace(zem_map *z, const tess_mesh *m, v3 W, v3 r, fx tmin, fx *tout)
{
  return zem_trace_acc(z, m, W, r, tmin, tout, 0, 0);
}

int zem_trace_acc(zem_map *z, const tess_mesh *m, v3 W, v3 r, fx tmin,
                  fx *tout, zem_accept_fn acc, void *actx)
{
  hit_state h;
  dda d;
  v3 a = v3_sub(W, z->c);
  fx tc = 0, tstar;
  int seg, pass, n = z->n, nsh = -1, k;
  while (++nsh < 16 && (1 << nsh) != n) {}     /* n = 2^nsh, else -1 */
  if (nsh >= 16) nsh = -1;
  h.z = z; h.m = m; h.W = W; h.r = r; h.tmin = tmin; h.tri = -1; h.best = 0;
  h.cvalid = 0;
  h.behind = -1;
  h.tlo = h.thi = 0;            /* (set before use: range; for the compiler) */
  h.acc = acc; h.actx = actx;
  z->traces++;
  /* closest approach to the centre: t* = -a.r, at distance |a + t* r| */
  tstar = fx_sub(0, v3_dot(a, r));             /* a.r may saturate to FX_MIN */
  pass = 0;
  if (tstar > 0) {
    /* a component of 8 near or more: the length is 4 near or more
    ** (v3_len is within 2^-14 of it), no root needed */
    v3 ca = v3_add(a, v3_scale(r, tstar));
    fx e = 8 * z->near;
    if (ca.x < e && ca.x > -e && ca.y < e && ca.y > -e && ca.z < e && ca.z > -e)
      pass = v3_len(ca) < 4 * z->near;
  }
  if (v3_maxabs(a) < z->near) {                /* start off the centre */
    tc = z->near;
    a = v3_add(a, v3_scale(r, tc));
  }
  for (seg = 0; seg < 8; seg++) {
    if (!dda_setup(&h, z, a, tc, pass, tstar, &d)) break;
    if (dda_walk(&h, &d, nsh, &k)) {
      z->steps += k; z->hits++; *tout = h.best; return h.tri;
    }
    z->steps += k;
    if (d.ends) break;
    if (d.jump) { tc = tstar + 2 * z->near; pass = 0; continue; }
    if (d.mex >= MU_MAX && h.rz < 0) {
      /* a ray towards C that never leaves this face: past C */
      fx tz = cdiv(h.z0, -h.rz);
      if (tz >= T_FAR - tc) break;
      tc += tz + z->near;
    } else
      tc = seg_t(tc, h.z0, h.rz, d.mex + d.mex / 256 + 16);  /* onto the next face */
    if (tc >= T_FAR) break;
  }
  return -1;
}

void zem_irradiance(const zem_map *z, const tess_mesh *m, int tri,
                    const v3 *P, int k, fx *E)
{
  fx u, v, wsum = 0, acc[3], wx[16], wy[16];
  int f, i, j, c, prim = TESS_SURF(m, &m->tris[tri]);
  int i0, j0, ni, nj, inside;
  /* a triangle that faces away from the reflector gets none of its light */
  if (culled(z, m, tri)) return;
  /* only entries of the same primitive count: none of them lit, nothing */
  if (prim < ZEM_PRIM_LIT && !(z->prim_lit[prim >> 3] & (1U << (prim & 7)))) return;
  f = zem_texel(z, *P, &u, &v);
  if (!z->head[f]) return;
  /* k = 1 is the bilinear 2 x 2, the least a lookup between texel centres
  ** needs, so filter=0 reads as 1; at most 8: the 16-entry weight rows */
  if (k < 1) k = 1;
  if (k > 8) k = 8;
  acc[0] = acc[1] = acc[2] = 0;
  /* separable tent weights over the 2k x 2k texel centres around (u, v) */
  i0 = (int)fx_floor(u - FX_INT(k) + FX_HALF);
  j0 = (int)fx_floor(v - FX_INT(k) + FX_HALF);
  ni = nj = 2 * k;
  inside = i0 >= 0 && j0 >= 0 && i0 + ni <= z->n && j0 + nj <= z->n;
  if (inside) {
    /* no block under the filter holds light on prim (only its entries
    ** count): nothing to add */
    int nb = ZEM_NBLK(z->n), bi, bj, bi0 = i0 >> ZEM_BLK_LOG2;
    int bi1 = (i0 + ni - 1) >> ZEM_BLK_LOG2, bj1 = (j0 + nj - 1) >> ZEM_BLK_LOG2;
    zb_i32 lit = 0;
    const zb_i32 *bl = z->bmax[f] + (long)nb * nb + (long)(j0 >> ZEM_BLK_LOG2) * nb;
    for (bj = j0 >> ZEM_BLK_LOG2; bj <= bj1; bj++, bl += nb)
      for (bi = bi0; bi <= bi1; bi++) lit |= bl[bi];
    if (!(lit & ZEM_PRIM_BIT(prim))) return;
  }
  for (i = 0; i < ni; i++) wx[i] = FX_INT(k) - fx_abs(u - FX_INT(i0 + i) - FX_HALF);
  for (j = 0; j < nj; j++) wy[j] = FX_INT(k) - fx_abs(v - FX_INT(j0 + j) - FX_HALF);
  for (j = 0; j < nj; j++) {
    if (wy[j] <= 0) continue;
    for (i = 0; i < ni; i++) {
      fx w;
      const fx *fl;
      zb_u32 e;
      const zem_entry *en;
      if (wx[i] <= 0) continue;
      if (inside) {
        /* the common case, without a call: one fragment of the primitive */
        int cnt;
        e = prim_entry(z, m, f, i0 + i, j0 + j, prim, &cnt);
        if (cnt > 1) e = zem_find_surf(z, m, f, i0 + i, j0 + j, tri, prim);
      } else e = zem_find_surf(z, m, f, i0 + i, j0 + j, tri, prim);
      if (!e) continue;
      w = fx_mul(wx[i], wy[j]);
      wsum += w;
      en = zem_entry_at(z, e);
      if (!en->lit) continue;                  /* most entries: no light */
      fl = zem_flux_at(z, en->lit);
      for (c = 0; c < 3; c++) acc[c] = fx_add(acc[c], fx_mul(fl[c], w));
    }
  }
  if (wsum <= 0) return;
  for (c = 0; c < 3; c++) E[c] = fx_add(E[c], fx_div(acc[c], wsum));
}
