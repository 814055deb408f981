/*
** zem.c -- Z-buffered environment maps (see zem.h).
*/
#include "zem.h"
#include "plat.h"

#define CH_MASK (((zb_u32)1 << ZEM_CHUNK_LOG2) - 1)
#define T_FAR FX_INT(1024)              /* beyond the canonical box: a miss */

zem_entry *zem_entry_at(const zem_map *z, zb_u32 i)
{
  return &z->chunk[i >> ZEM_CHUNK_LOG2][i & CH_MASK];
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

void zem_init(zem_map *z, const tess_mesh *m, int refl, int n)
{
  v3 lo = v3_make(FX_MAX, FX_MAX, FX_MAX), hi = v3_make(FX_MIN, FX_MIN, FX_MIN);
  fx r = 0;
  int i, f, k;
  z->refl = refl;
  z->prim = m->refl_prim[refl];
  z->n = n;
  for (i = 0; i < m->ntris; i++) {
    const tess_tri *t = &m->tris[i];
    if (t->refl != refl) continue;
    for (k = 0; k < 3; k++) {
      v3 p = m->verts[t->v[k]].p;
      if (p.x < lo.x) lo.x = p.x;
      if (p.y < lo.y) lo.y = p.y;
      if (p.z < lo.z) lo.z = p.z;
      if (p.x > hi.x) hi.x = p.x;
      if (p.y > hi.y) hi.y = p.y;
      if (p.z > hi.z) hi.z = p.z;
    }
  }
  z->c = v3_make(fx_sar(lo.x, 1) + fx_sar(hi.x, 1), fx_sar(lo.y, 1) + fx_sar(hi.y, 1),
                 fx_sar(lo.z, 1) + fx_sar(hi.z, 1));
  for (i = 0; i < m->ntris; i++) {
    const tess_tri *t = &m->tris[i];
    if (t->refl != refl) continue;
    for (k = 0; k < 3; k++) {
      fx d = v3_len(v3_sub(m->verts[t->v[k]].p, z->c));
      if (d > r) r = d;
    }
  }
  z->radius = r;
  /* near plane: inside the reflector's own sphere, never tiny */
  z->near = r / 4 < FX_ONE / 64 ? r / 4 : FX_ONE / 64;
  if (z->near < FX_ONE / 4096) z->near = FX_ONE / 4096;
  z->facemask = 0;
  for (f = 0; f < 6; f++) {
    z->head[f] = 0;
    rast_cube_face(&z->face[f], z->c, f, n, z->near);
  }
  for (k = 0; k < ZEM_MAX_CHUNKS; k++) z->chunk[k] = 0;
  z->nent = 0;
  z->maxlist = z->traces = z->steps = z->hits = 0;
  z->lit = z->deposits = z->lost = 0;
  for (k = 0; k < 3; k++) {
    z->flux_in[k].hi = z->flux_in[k].lo = 0;
    z->flux_dep[k].hi = z->flux_dep[k].lo = 0;
  }
}

static zb_u32 new_entry(zem_map *z)
{
  zb_u32 i = z->nent, c = i >> ZEM_CHUNK_LOG2;
  if (c >= ZEM_MAX_CHUNKS) return 0;
  if (!z->chunk[c]) {
    z->chunk[c] = (zem_entry *)plat_alloc(((unsigned long)CH_MASK + 1) * sizeof(zem_entry));
    if (!z->chunk[c]) return 0;
  }
  z->nent++;
  return i;
}

typedef struct build_ctx { zem_map *z; int face; int oom; } build_ctx;

/* ** Every fragment enters its texel's list, kept sorted nearest first
** (largest q).  Lists are short (a few surfaces a direction). */
static void zem_span(const rast_poly *p, int y, int x0, int x1)
{
  build_ctx *b = (build_ctx *)p->ctx;
  zem_map *z = b->z;
  zb_u32 *head = z->head[b->face] + (long)y * z->n;
  zb_i32 q = rast_q(p, x0, y);
  int x;
  for (x = x0; x < x1; x++, q += p->dq) {
    zb_u32 prev = 0, cur = head[x], e = new_entry(z);
    zem_entry *ne;
    unsigned long len = 1;
    if (!e) { b->oom = 1; return; }
    while (cur && zem_entry_at(z, cur)->q > q) {
      prev = cur;
      cur = zem_entry_at(z, cur)->next;
      len++;
    }
    ne = zem_entry_at(z, e);
    ne->q = q; ne->tri = p->tri; ne->next = cur;
    ne->flux[0] = ne->flux[1] = ne->flux[2] = 0;
    if (prev) zem_entry_at(z, prev)->next = e;
    else head[x] = e;
    while (cur) { len++; cur = zem_entry_at(z, cur)->next; }
    if (len > z->maxlist) z->maxlist = len;
  }
}

int zem_build(zem_map *z, const tess_mesh *m, int facemask)
{
  int f, i;
  long k, nn = (long)z->n * z->n;
  if (z->nent == 0) {                          /* entry 0: the null one */
    new_entry(z);
    if (!z->chunk[0]) return 0;
  }
  for (f = 0; f < 6; f++) {
    build_ctx b;
    if (!(facemask & (1 << f)) || z->head[f]) continue;
    z->head[f] = (zb_u32 *)plat_alloc((unsigned long)nn * sizeof(zb_u32));
    if (!z->head[f]) return 0;
    for (k = 0; k < nn; k++) z->head[f][k] = 0;
    b.z = z; b.face = f; b.oom = 0;
    for (i = 0; i < m->ntris && !b.oom; i++) {
      const tess_tri *t = &m->tris[i];
      if (t->refl == z->refl) continue;          /* not in its own map */
      rast_tri(&z->face[f], m->verts[t->v[0]].p, m->verts[t->v[1]].p,
               m->verts[t->v[2]].p, t->n, t->d, 0, zem_span, i, &b);
    }
    if (b.oom) return 0;
    z->facemask |= 1 << f;
  }
  return 1;
}

void zem_free(zem_map *z)
{
  int f, k;
  for (f = 0; f < 6; f++) { plat_free(z->head[f]); z->head[f] = 0; }
  for (k = 0; k < ZEM_MAX_CHUNKS; k++) { plat_free(z->chunk[k]); z->chunk[k] = 0; }
  z->nent = 0;
  z->facemask = 0;
}

int zem_texel(const zem_map *z, v3 P, fx *u, fx *v)
{
  v3 cam;
  int f = rast_cube_dir(v3_sub(P, z->c), &cam);
  const rast_view *w = &z->face[f];
  if (cam.z <= 0) { *u = w->cx; *v = w->cy; return f; }
  *u = w->cx + fx_muldiv(w->f, cam.x, cam.z);
  *v = w->cy + fx_muldiv(w->f, cam.y, cam.z);
  return f;
}

zb_i32 zem_q(const zem_map *z, int f, v3 P)
{
  v3 cam = rast_face_vec(f, v3_sub(P, z->c));
  if (cam.z <= z->near / 2) return ZB_I32_MAX;      /* nearer than near */
  return fx_muldiv(z->near, (zb_i32)1 << 30, cam.z);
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
    if (m->tris[en->tri].prim != prim) continue;
    d = en->q > q ? en->q - q : q - en->q;
    if (d <= tol && (!best || d < bd)) { best = e; bd = d; }
  }
  return best;
}

/* ** Ray parameter at line parameter mu of a face segment that starts at
** t0 with face-camera start depth z0 and direction depth component rz:
** t = t0 + mu z0 / (1 - mu rz). */
static fx seg_t(fx t0, fx z0, fx rz, fx mu)
{
  fx den = FX_ONE - fx_mul(mu, rz);
  if (den <= FX_ONE / 4096) return T_FAR;
  return fx_add(t0, fx_div(fx_mul(mu, z0), den));
}

typedef struct hit_state {
  const zem_map *z;
  const tess_mesh *m;
  v3 W, r;
  fx tmin, tlo, thi;        /* acceptance window of the current step */
  fx best;
  int tri;
} hit_state;

/* ** Candidates of one texel: entries whose depth lies in [qlo, qhi] are
** refined on their triangle's plane; the nearest accepted hit is kept. */
static void visit(hit_state *h, int f, int i, int j, zb_i32 qlo, zb_i32 qhi)
{
  const zem_map *z = h->z;
  zb_u32 e;
  if (i < 0 || j < 0 || i >= z->n || j >= z->n) return;
  for (e = z->head[f][(long)j * z->n + i]; e; e = zem_entry_at(z, e)->next) {
    const zem_entry *en = zem_entry_at(z, e);
    const tess_tri *t;
    fx den, th;
    if (en->q < qlo) break;                    /* sorted: the rest is farther */
    if (en->q > qhi) continue;
    t = &h->m->tris[en->tri];
    den = v3_dot(t->n, h->r);
    if (den == 0) continue;
    th = fx_div(fx_sub(t->d, v3_dot(t->n, h->W)), den);
    if (th <= h->tmin || th < h->tlo || th > h->thi) continue;
    if (h->tri < 0 || th < h->best) { h->best = th; h->tri = en->tri; }
  }
}

/* ** The ray seen from C, on one cube face, is the line P0 + mu delta of
** the face plane (P0 = start direction, delta = r_xy - r_z P0), and its
** reciprocal depth is q0 (1 - mu r_z): both linear in mu.  The DDA steps
** mu by one texel along the major axis: three adds a step, then a
** compare with the texel's list.  A step visits the texel at its sample
** and, when both coordinates changed, the two corner texels. */
int zem_trace(zem_map *z, const tess_mesh *m, v3 W, v3 r, fx tmin, fx *tout)
{
  hit_state h;
  v3 a = v3_sub(W, z->c);
  fx tc = 0;
  int seg;
  h.z = z; h.m = m; h.W = W; h.r = r; h.tmin = tmin; h.tri = -1; h.best = 0;
  z->traces++;
  if (v3_maxabs(a) < z->near) {                /* start off the centre */
    tc = z->near;
    a = v3_add(a, v3_scale(r, tc));
  }
  for (seg = 0; seg < 8; seg++) {
    v3 p = v3_add(a, v3_scale(r, tc)), pc, rc;
    int f = rast_cube_dir(p, &pc), k, K, pi = -1, pj = -1;
    const rast_view *w = &z->face[f];
    fx p0x, p0y, dx, dy, mex = FX_INT(16384), mend, D, dmu, mu, X, Y, ddX, ddY;
    zb_i32 q0, q, dq, tol;
    int ends = 0;
    if (v3_maxabs(p) > FX_INT(256) || pc.z <= 0) break;
    if (!z->head[f]) break;                    /* face not built: nothing there */
    rc = rast_face_vec(f, r);
    p0x = fx_div(pc.x, pc.z);
    p0y = fx_div(pc.y, pc.z);
    dx = rc.x - fx_mul(rc.z, p0x);
    dy = rc.y - fx_mul(rc.z, p0y);
    mend = rc.z > FX_ONE / 16384 ? fx_recip(rc.z) : FX_INT(16384);
    if (dx > 0) { fx e = fx_div(FX_ONE - p0x, dx); if (e < mex) mex = e; }
    if (dx < 0) { fx e = fx_div(-FX_ONE - p0x, dx); if (e < mex) mex = e; }
    if (dy > 0) { fx e = fx_div(FX_ONE - p0y, dy); if (e < mex) mex = e; }
    if (dy < 0) { fx e = fx_div(-FX_ONE - p0y, dy); if (e < mex) mex = e; }
    if (mend <= mex) { mex = mend; ends = 1; }
    if (mex < 0) mex = 0;
    D = fx_mul(fx_abs(dx) > fx_abs(dy) ? fx_abs(dx) : fx_abs(dy), w->f);
    dmu = D > FX_ONE / 4096 ? fx_recip(D) : mex;   /* one texel a step */
    if (dmu > mex || dmu <= 0) dmu = mex > 0 ? mex : 1;
    K = (int)fx_floor(fx_div(mex, dmu)) + 1;
    if (K > 4 * z->n) K = 4 * z->n;
    q0 = fx_muldiv(z->near, (zb_i32)1 << 30, pc.z);
    dq = -fx_mulshift(fx_mulshift(q0, dmu, 16), rc.z, 16);
    X = w->cx + fx_mul(w->f, p0x);
    Y = w->cy + fx_mul(w->f, p0y);
    ddX = fx_mul(fx_mul(dmu, dx), w->f);
    ddY = fx_mul(fx_mul(dmu, dy), w->f);
    q = q0; mu = 0;
    for (k = 0; k <= K; k++) {
      int i = (int)fx_floor(X), j = (int)fx_floor(Y);
      zb_i32 dqa = dq < 0 ? -dq : dq, qlo, qhi;
      /* window: two steps either side, plus 8/n of the depth for slanted
      ** surfaces whose depth changes across the texel */
      tol = 2 * dqa + q / z->n * 8;
      qlo = q - tol; qhi = q + tol;
      h.tlo = seg_t(tc, pc.z, rc.z, mu - 3 * dmu < 0 ? 0 : mu - 3 * dmu) - z->near;
      h.thi = seg_t(tc, pc.z, rc.z, mu + 3 * dmu) + z->near;
      if (k == 0) h.tlo = tc - z->near;
      z->steps++;
      visit(&h, f, i, j, qlo, qhi);
      if (pi >= 0 && i != pi && j != pj) {
        visit(&h, f, pi, j, qlo, qhi);
        visit(&h, f, i, pj, qlo, qhi);
      }
      if (h.tri >= 0) { z->hits++; *tout = h.best; return h.tri; }
      pi = i; pj = j;
      X += ddX; Y += ddY; q += dq; mu += dmu;
      if (mu > mex) break;
    }
    if (ends) break;
    tc = seg_t(tc, pc.z, rc.z, mex + mex / 256 + 16);    /* onto the next face */
    if (tc >= T_FAR) break;
  }
  return -1;
}

/* ** |d|^3 for the direction through texel (i, j): (1 + u^2 + v^2)^(3/2). */
static fx dir3(const zem_map *z, int i, int j)
{
  fx u = fx_div(FX_INT(2 * i + 1 - z->n), FX_INT(z->n));
  fx v = fx_div(FX_INT(2 * j + 1 - z->n), FX_INT(z->n));
  fx s = FX_ONE + fx_mul(u, u) + fx_mul(v, v);
  return fx_mul(s, fx_sqrt(s));
}

void zem_irradiance(const zem_map *z, const tess_mesh *m, int tri, v3 P,
                    v3 nrm, int k, fx *E)
{
  fx u, v, rho2, cosc, wsum = 0, acc[3], g;
  v3 d = v3_sub(P, z->c);
  int f = zem_texel(z, P, &u, &v), i, j, c, prim = m->tris[tri].prim;
  int i0, i1, j0, j1;
  zb_i32 qP;
  if (!z->head[f]) return;
  if (k < 1) k = 1;
  qP = zem_q(z, f, P);
  acc[0] = acc[1] = acc[2] = 0;
  i0 = (int)fx_floor(u - FX_INT(k) + FX_HALF); i1 = (int)fx_floor(u + FX_INT(k) - FX_HALF);
  j0 = (int)fx_floor(v - FX_INT(k) + FX_HALF); j1 = (int)fx_floor(v + FX_INT(k) - FX_HALF);
  for (j = j0; j <= j1; j++)
    for (i = i0; i <= i1; i++) {
      fx wx = FX_INT(k) - fx_abs(u - FX_INT(i) - FX_HALF);
      fx wy = FX_INT(k) - fx_abs(v - FX_INT(j) - FX_HALF);
      fx w, s;
      zb_u32 e;
      const zem_entry *en;
      if (wx <= 0 || wy <= 0) continue;
      e = zem_find(z, m, f, i, j, prim, qP);
      if (!e) continue;
      w = fx_mul(wx, wy);
      wsum += w;
      en = zem_entry_at(z, e);
      if (!(en->flux[0] | en->flux[1] | en->flux[2])) continue;
      s = fx_mul(w, dir3(z, i, j));
      for (c = 0; c < 3; c++) acc[c] = fx_add(acc[c], fx_mul(en->flux[c], s));
    }
  if (wsum <= 0) return;
  rho2 = v3_dot(d, d);
  if (rho2 <= 0) return;
  cosc = fx_div(fx_abs(v3_dot(nrm, d)), fx_sqrt(rho2));
  g = fx_div(cosc, rho2);
  for (c = 0; c < 3; c++)
    E[c] = fx_add(E[c], fx_mul(fx_div(acc[c], wsum), g));
}
