/*
** pm.c -- flat mirrors, exactly (see pm.h).
*/
#include <string.h>
#include "pm.h"
#include "plat.h"
#include "fmt.h"

/* A point within PM_EPS of the plane is in it (1/512 of a canonical unit,
** 1/16384 of the box): the mirror's own triangles, coplanar decals and
** the plane-side tests of receivers touching it. */
#define PM_EPS (FX_ONE / 512)
/* Normals this close to parallel are the same plane's (|n.n0| >= 1 - 2^-12). */
#define PM_PAR (FX_ONE - FX_ONE / 4096)
/* Frustum tests keep what is within this of a side plane (rounding). */
#define PM_SLACK (FX_ONE / 64)
#define Q_MASK ((zb_i32)0x7FFFFFFFL)   /* a window pixel of another surface */

static fx comp(v3 a, int k)
{
  return k == 0 ? a.x : k == 1 ? a.y : a.z;
}

/* The plane's 2D frame: the two axes other than ax, in cyclic order. */
static void uv_of(const pm_group *g, v3 p, fx *u, fx *v)
{
  *u = comp(p, (g->ax + 1) % 3);
  *v = comp(p, (g->ax + 2) % 3);
}

/* p reflected in the plane of g. */
static v3 reflect_pt(const pm_group *g, v3 p)
{
  fx s = fx_sub(v3_dot(g->n, p), g->d);
  return v3_sub(p, v3_scale(g->n, fx_add(s, s)));
}

static v3 reflect_dir(const pm_group *g, v3 a)
{
  fx s = v3_dot(g->n, a);
  return v3_sub(a, v3_scale(g->n, fx_add(s, s)));
}

/* The reflector triangle of g that holds (u, v) (edges included), or
** -1: the window test, exact. */
static int window_tri(const pm_set *pm, const pm_group *g, fx u, fx v)
{
  int k;
  if (u < g->bb[0] || u > g->bb[1] || v < g->bb[2] || v > g->bb[3]) return -1;
  for (k = g->t0; k < g->t0 + g->nt; k++) {
    const pm_tri2 *t = &pm->t2[k];
    int o0, o1, o2;
    if (u < t->bb[0] || u > t->bb[1] || v < t->bb[2] || v > t->bb[3]) continue;
    o0 = fx_orient(t->u[0], t->v[0], t->u[1], t->v[1], u, v);
    o1 = fx_orient(t->u[1], t->v[1], t->u[2], t->v[2], u, v);
    o2 = fx_orient(t->u[2], t->v[2], t->u[0], t->v[0], u, v);
    if ((o0 >= 0 && o1 >= 0 && o2 >= 0) || (o0 <= 0 && o1 <= 0 && o2 <= 0))
      return t->tri;
  }
  return -1;
}

/* ---- plan ---- */

/* Is reflector refl planar (every triangle in the first one's plane)?
** Its triangles lie in t0 .. t1-1 of the mesh (a surface of several
** primitives, srf.h, may have others' between them). */
static int is_planar(const tess_mesh *m, int refl, int t0, int t1)
{
  const tess_tri *a = &m->tris[t0];
  int i, k;
  for (i = t0; i < t1; i++) {
    const tess_tri *t = &m->tris[i];
    if (t->refl != refl) continue;
    if (!(t->flags & TT_FLAT) || !(t->flags & TT_TWOSIDED)) return 0;
    if (fx_abs(v3_dot(t->n, a->n)) < PM_PAR) return 0;
    for (k = 0; k < 3; k++)
      if (fx_abs(fx_sub(v3_dot(a->n, m->verts[t->v[k]].p), a->d)) > PM_EPS) return 0;
  }
  return 1;
}

static int same_plane(const pm_group *g, const tess_tri *t)
{
  fx c = v3_dot(g->n, t->n);
  if (fx_abs(c) < PM_PAR) return 0;
  return fx_abs(fx_sub(c > 0 ? t->d : -t->d, g->d)) <= PM_EPS;
}

int pm_plan(rnd_ctx *r)
{
  tess_mesh *m = &r->mesh;
  pm_set *pm;
  int i, j, np = 0, nt = 0, *first, *last;
  r->pm = 0;
  if (!r->o.q.planar || !m->nrefl) return 1;
  first = (int *)plat_alloc((unsigned long)m->nrefl * 2 * sizeof(int));
  if (!first) return 0;
  last = first + m->nrefl;
  for (i = 0; i < m->nrefl; i++) first[i] = -1;
  for (i = 0; i < m->ntris; i++) {
    int k = m->tris[i].refl;
    if (k < 0) continue;
    if (first[k] < 0) first[k] = i;
    last[k] = i + 1;
  }
  for (i = 0; i < m->nrefl; i++)
    if (first[i] >= 0 && is_planar(m, i, first[i], last[i])) { np++; nt += last[i] - first[i]; }
  if (!np) { plat_free(first); return 1; }
  pm = (pm_set *)plat_alloc(sizeof(pm_set));
  if (!pm) { plat_free(first); return 0; }
  memset(pm, 0, sizeof *pm);
  r->pm = pm;
  pm->g = (pm_group *)plat_alloc((unsigned long)np * sizeof(pm_group));
  pm->t2 = (pm_tri2 *)plat_alloc((unsigned long)nt * sizeof(pm_tri2));
  pm->refl_group = (int *)plat_alloc((unsigned long)m->nrefl * sizeof(int));
  if (!pm->g || !pm->t2 || !pm->refl_group) { plat_free(first); return 0; }
  for (i = 0; i < m->nrefl; i++) {
    const tess_tri *a;
    pm_group *g = 0;
    pm->refl_group[i] = -1;
    if (first[i] < 0 || !is_planar(m, i, first[i], last[i])) continue;
    a = &m->tris[first[i]];
    for (j = 0; j < pm->ng; j++) if (same_plane(&pm->g[j], a)) { g = &pm->g[j]; break; }
    if (!g) {
      g = &pm->g[pm->ng++];
      memset(g, 0, sizeof *g);
      g->n = a->n; g->d = a->d;
      g->ax = fx_abs(a->n.x) >= fx_abs(a->n.y) && fx_abs(a->n.x) >= fx_abs(a->n.z) ? 0 :
              fx_abs(a->n.y) >= fx_abs(a->n.z) ? 1 : 2;
      g->line = r->s->prims[a->prim].line;
      g->bb[0] = g->bb[2] = FX_MAX; g->bb[1] = g->bb[3] = FX_MIN;
    }
    pm->refl_group[i] = (int)(g - pm->g);
    g->nprims++;
    r->maps[i].planar = 1;
  }
  /* each group's triangles, together, in the 2D frame */
  nt = 0;
  for (j = 0; j < pm->ng; j++) {
    pm_group *g = &pm->g[j];
    g->t0 = nt;
    for (i = 0; i < m->ntris; i++) {
      const tess_tri *t = &m->tris[i];
      pm_tri2 *q;
      int k;
      if (t->refl < 0 || pm->refl_group[t->refl] != j) continue;
      q = &pm->t2[nt++];
      q->tri = i;
      q->bb[0] = q->bb[2] = FX_MAX; q->bb[1] = q->bb[3] = FX_MIN;
      for (k = 0; k < 3; k++) {
        uv_of(g, m->verts[t->v[k]].p, &q->u[k], &q->v[k]);
        if (q->u[k] < q->bb[0]) q->bb[0] = q->u[k];
        if (q->u[k] > q->bb[1]) q->bb[1] = q->u[k];
        if (q->v[k] < q->bb[2]) q->bb[2] = q->v[k];
        if (q->v[k] > q->bb[3]) q->bb[3] = q->v[k];
      }
      for (k = 0; k < 4; k++)
        if ((k & 1) ? q->bb[k] > g->bb[k] : q->bb[k] < g->bb[k]) g->bb[k] = q->bb[k];
    }
    g->nt = nt - g->t0;
  }
  plat_free(first);
  return 1;
}

/* ---- the eye ---- */

typedef struct eye_ctx {
  rnd_ctx *r;
  zb_i32 *bq;           /* window: reflected depth; Q_MASK: not this mirror */
  int *bt;              /* window: reflected triangle seen, -1: none        */
  int x0, y0, x1, y1;
} eye_ctx;

/* A span of a reflected triangle: inside the window, on this mirror's
** pixels, farther than the mirror (so its true point is in front of the
** plane), nearest such wins. */
static void eye_span(const rast_poly *p, int y, int xa, int xb)
{
  eye_ctx *c = (eye_ctx *)p->ctx;
  const zb_i32 *zq;
  zb_i32 *bq, q;
  int *bt, x, bw = c->x1 - c->x0;
  if (y < c->y0 || y >= c->y1) return;
  if (xa < c->x0) xa = c->x0;
  if (xb > c->x1) xb = c->x1;
  if (xa >= xb) return;
  zq = c->r->zq + (long)y * c->r->o.w;
  bq = c->bq + (long)(y - c->y0) * bw - c->x0;
  bt = c->bt + (long)(y - c->y0) * bw - c->x0;
  for (x = xa, q = rast_q(p, xa, y);; q += p->dq) {
    if (q > bq[x] && q < zq[x]) { bq[x] = q; bt[x] = p->tri; }
    if (++x >= xb) break;
  }
}

/* Unit normal of the plane through the eye and the screen line
** f X + (c - e) Z = 0 (axis a of the camera: right or down), sign s. */
static v3 eye_side(const rast_view *cam, v3 axis, fx c, fx e, int s)
{
  v3 n = v3_add(v3_scale(axis, s > 0 ? cam->f : -cam->f),
                v3_scale(cam->fwd, s > 0 ? fx_sub(c, e) : fx_sub(e, c)));
  return v3_unit(n);
}

static int eye_group(rnd_ctx *r, int gi, const v3 *col, const v3 *row)
{
  pm_set *pm = r->pm;
  pm_group *g = &pm->g[gi];
  const tess_mesh *m = &r->mesh;
  const rast_view *cam = &r->cam;
  unsigned long t0 = plat_us();
  eye_ctx c;
  v3 fr[4];
  int bw = g->x1 - g->x0, bh = g->y1 - g->y0, x, y, i, es;
  long k;
  fx se;
  c.r = r; c.x0 = g->x0; c.y0 = g->y0; c.x1 = g->x1; c.y1 = g->y1;
  c.bq = (zb_i32 *)plat_alloc((unsigned long)bw * bh * (sizeof(zb_i32) + sizeof(int)));
  if (!c.bq) return 0;
  c.bt = (int *)(c.bq + (long)bw * bh);
  for (y = g->y0, k = 0; y < g->y1; y++)
    for (x = g->x0; x < g->x1; x++, k++) {
      int t = r->ztri[(long)y * r->o.w + x];
      int in = t >= 0 && m->tris[t].refl >= 0 && pm->refl_group[m->tris[t].refl] == gi;
      c.bq[k] = in ? 0 : Q_MASK;
      c.bt[k] = -1;
    }
  /* the eye's side of the plane; in the plane it sees the mirror edge-on */
  se = fx_sub(v3_dot(g->n, cam->eye), g->d);
  es = se > 0 ? 1 : -1;
  if (fx_abs(se) > PM_EPS) {
    /* the window's frustum, a pixel wider on each side */
    fr[0] = eye_side(cam, cam->right, cam->cx, FX_INT(g->x0 - 1), 1);
    fr[1] = eye_side(cam, cam->right, cam->cx, FX_INT(g->x1 + 1), -1);
    fr[2] = eye_side(cam, cam->down, cam->cy, FX_INT(g->y0 - 1), 1);
    fr[3] = eye_side(cam, cam->down, cam->cy, FX_INT(g->y1 + 1), -1);
    for (i = 0; i < m->ntris; i++) {
      const tess_tri *t = &m->tris[i];
      v3 p[3], nn;
      int oc = 63, j, f;
      if (t->refl >= 0 && pm->refl_group[t->refl] == gi) continue;
      for (j = 0; j < 3; j++) {
        v3 a = m->verts[t->v[j]].p;
        fx s = fx_sub(v3_dot(g->n, a), g->d);
        int o = (es > 0 ? s <= PM_EPS : s >= -PM_EPS) ? 16 : 0;  /* behind or in it */
        p[j] = v3_sub(a, v3_scale(g->n, fx_add(s, s)));
        for (f = 0; f < 4; f++)
          if (v3_dot(fr[f], v3_sub(p[j], cam->eye)) < -PM_SLACK) o |= 1 << f;
        oc &= o;
      }
      if (oc) continue;
      nn = reflect_dir(g, t->n);
      g->drawn++;
      rast_tri(&r->cam, p[0], p[1], p[2], nn, v3_dot(nn, p[0]),
               (t->flags & TT_CULL) != 0, eye_span, i, &c);
    }
  }
  /* the mirror pixels' records: H the true point of what they show */
  for (y = g->y0, k = 0; y < g->y1; y++)
    for (x = g->x0; x < g->x1; x++, k++) {
      long o = (long)y * r->o.w + x;
      rnd_mirror *mp;
      v3 dir, P;
      if (c.bq[k] == Q_MASK) continue;
      mp = &r->mir[r->nmir++];
      mp->o = o;
      mp->ks = r->s->mats[m->tris[r->ztri[o]].mat].ks;
      mp->E[0] = mp->E[1] = mp->E[2] = 0;
      mp->tri = c.bt[k];
      g->pixels++;
      r->st.mirror_pixels++;
      if (mp->tri < 0) { g->misses++; r->st.mirror_misses++; continue; }
      dir = v3_add(row[y], col[x]);
      P = v3_add(cam->eye, v3_scale(dir, fx_muldiv(cam->near, (zb_i32)1 << 30, c.bq[k])));
      mp->H = reflect_pt(g, P);
      tess_interp(m, &m->tris[mp->tri], &mp->H, 1, &mp->nh, 0);
      if (v3_dot(m->tris[mp->tri].n, reflect_dir(g, dir)) > 0) mp->nh = v3_neg(mp->nh);
    }
  plat_free(c.bq);
  g->us_eye += (plat_us() - t0) & 0xFFFFFFFFUL;
  return 1;
}

int pm_eye(rnd_ctx *r, const v3 *col, const v3 *row)
{
  pm_set *pm = r->pm;
  const tess_mesh *m = &r->mesh;
  long k, np = (long)r->o.w * r->o.h;
  int i;
  if (!pm) return 1;
  for (i = 0; i < pm->ng; i++) {
    pm->g[i].x0 = r->o.w; pm->g[i].y0 = r->o.h; pm->g[i].x1 = pm->g[i].y1 = 0;
  }
  for (k = 0; k < np; k++) {
    int t = r->ztri[k], gi, x, y;
    pm_group *g;
    if (t < 0 || m->tris[t].refl < 0 || (gi = pm->refl_group[m->tris[t].refl]) < 0)
      continue;
    g = &pm->g[gi];
    x = (int)(k % r->o.w); y = (int)(k / r->o.w);
    if (x < g->x0) g->x0 = x;
    if (x >= g->x1) g->x1 = x + 1;
    if (y < g->y0) g->y0 = y;
    if (y >= g->y1) g->y1 = y + 1;
  }
  for (i = 0; i < pm->ng; i++)
    if (pm->g[i].x0 < pm->g[i].x1 && !eye_group(r, i, col, row)) return 0;
  return 1;
}

/* ---- the light ---- */

void pm_light(rnd_ctx *r, const scn_light *L, shd_cube *sc)
{
  pm_set *pm = r->pm;
  int i, k;
  if (!pm) return;
  pm->L = L; pm->sc = sc; pm->any_on = 0;
  for (i = 0; i < pm->ng; i++) {
    pm_group *g = &pm->g[i];
    fx al = fx_sub(v3_dot(g->n, L->pos), g->d), u[4], v[4];
    v3 C[4], cc;
    g->on = 0;
    if (fx_abs(al) <= PM_EPS || g->nt == 0) continue;     /* light in the plane */
    g->Lv = reflect_pt(g, L->pos);
    g->a = fx_sub(v3_dot(g->n, g->Lv), g->d);
    if ((g->a > 0) == (al > 0) || fx_abs(g->a) <= PM_EPS) continue;
    /* the frustum from Lv through the window's 2D bounding box */
    u[0] = g->bb[0]; v[0] = g->bb[2]; u[1] = g->bb[1]; v[1] = g->bb[2];
    u[2] = g->bb[1]; v[2] = g->bb[3]; u[3] = g->bb[0]; v[3] = g->bb[3];
    cc = v3_make(0, 0, 0);
    for (k = 0; k < 4; k++) {
      int ia = (g->ax + 1) % 3, ib = (g->ax + 2) % 3;
      fx w[3], na = comp(g->n, ia), nb = comp(g->n, ib), nx = comp(g->n, g->ax);
      w[ia] = u[k]; w[ib] = v[k];
      w[g->ax] = fx_div(fx_sub(g->d, fx_add(fx_mul(na, u[k]), fx_mul(nb, v[k]))), nx);
      C[k] = v3_make(w[0], w[1], w[2]);
      cc = v3_add(cc, v3_make(fx_sar(C[k].x, 2), fx_sar(C[k].y, 2), fx_sar(C[k].z, 2)));
    }
    for (k = 0; k < 4; k++) {
      v3 e0 = v3_unit(v3_sub(C[k], g->Lv)), e1 = v3_unit(v3_sub(C[(k + 1) % 4], g->Lv));
      g->fr[k] = v3_unit(v3_cross(e0, e1));
      if (v3_dot(g->fr[k], v3_sub(cc, g->Lv)) < 0) g->fr[k] = v3_neg(g->fr[k]);
    }
    if (sc) {
      /* half the real light's face size (the full size where half would
      ** be under 32, a face too coarse for the window): the exact edge
      ** test (shd.c) keeps the window's light and shadow edges right, and
      ** the mirrored light costs less memory than a map would (gears_s1:
      ** peak 3.52 -> 3.13 MB, the map path 3.46; its errors the same to
      ** 3 digits, +6% instructions) */
      int vn = sc->n / 2 < 32 ? sc->n : sc->n / 2;
      shd_init(&g->vc, &r->mesh, g->Lv, vn, sc->near);
      g->vc.adj = sc->adj;
    }
    g->on = 1;
    pm->any_on = 1;
  }
}

/* Face f of g's virtual cube: every triangle but the mirror's, clipped
** to the front half-space (the side of the real light: what lies behind
** the plane is on the segment L'W, which the real light's leg covers),
** and only those inside the window's frustum. */
static int vface(rnd_ctx *r, pm_group *g, int f)
{
  const tess_mesh *m = &r->mesh;
  shd_cube *vc = &g->vc;
  unsigned long t0;
  shd_depth dc;
  int i, side = g->a > 0 ? -1 : 1;        /* front: the sign opposite Lv's */
  if (vc->depth[f]) return 1;
  if (vc->oom) return 0;
  t0 = plat_us();
  if (!shd_face_alloc(vc, f, &dc)) { g->oom = 1; return 0; }
  for (i = 0; i < m->ntris; i++) {
    const tess_tri *t = &m->tris[i];
    v3 p[3], q[4];
    fx s[3];
    int j, k, nq = 0, oc = 15, front = 0;
    if (t->refl >= 0 && r->pm->refl_group[t->refl] == (int)(g - r->pm->g)) continue;
    for (j = 0; j < 3; j++) {
      int o = 0;
      p[j] = m->verts[t->v[j]].p;
      s[j] = fx_sub(v3_dot(g->n, p[j]), g->d);
      if (side < 0) s[j] = -s[j];
      if (s[j] > PM_EPS) front++;
      for (k = 0; k < 4; k++)
        if (v3_dot(g->fr[k], v3_sub(p[j], g->Lv)) < -PM_SLACK) o |= 1 << k;
      oc &= o;
    }
    if (!front || oc) continue;
    if (s[0] >= 0 && s[1] >= 0 && s[2] >= 0) {
      rast_tri(&vc->face[f], p[0], p[1], p[2], t->n, t->d, 0, shd_span, i, &dc);
      continue;
    }
    /* straddles the plane: the front part (Sutherland-Hodgman) */
    for (j = 0; j < 3; j++) {
      int k2 = (j + 1) % 3;
      if (s[j] >= 0) q[nq++] = p[j];
      if ((s[j] >= 0) != (s[k2] >= 0) && nq < 4)
        q[nq++] = v3_add(p[j], v3_scale(v3_sub(p[k2], p[j]), fx_div(s[j], fx_sub(s[j], s[k2]))));
    }
    for (j = 1; j + 1 < nq; j++)
      rast_tri(&vc->face[f], q[0], q[j], q[j + 1], t->n, t->d, 0, shd_span, i, &dc);
  }
  g->vfaces++;
  g->vwrites += dc.w;
  g->us_light += (plat_us() - t0) & 0xFFFFFFFFUL;
  return 1;
}

int pm_irr(rnd_ctx *r, const v3 *P, int ptri, const v3 *n, fx *E)
{
  pm_set *pm = r->pm;
  int i, c, any = 0;
  if (!pm || !pm->any_on) return 0;
  for (i = 0; i < pm->ng; i++) {
    pm_group *g = &pm->g[i];
    v3 l, W, cam;
    fx b, cosl, t, u, v, d, cosi;
    int tri;
    if (!g->on) continue;
    b = fx_sub(v3_dot(g->n, *P), g->d);
    if (g->a > 0 ? b >= -PM_EPS : b <= PM_EPS) continue;   /* not in front */
    l = v3_sub(g->Lv, *P);
    cosl = v3_dot(*n, l);
    if (cosl <= 0) continue;
    /* W = P + t (Lv - P), where the segment meets the plane */
    t = fx_div(b, fx_sub(b, g->a));
    W = v3_add(*P, v3_scale(l, t));
    uv_of(g, W, &u, &v);
    g->tests++;
    tri = window_tri(pm, g, u, v);
    if (tri < 0) continue;
    d = v3_len(l);
    if (d <= 0) continue;
    cosi = fx_div(cosl, d);
    if (cosi > FX_ONE) cosi = FX_ONE;           /* a cosine: rounding only */
    if (pm->sc) {
      /* leg 1: W lit by the real light (|L - W| = |Lv - W| = d (1 - t)) */
      fx dw = fx_mul(d, FX_ONE - t), cw = FX_ONE;
      /* cos at W = |a| / dw (|a|: L's distance to the plane); dw < |a|
      ** only by rounding, where the cosine is 1 */
      if (dw > fx_abs(g->a)) cw = fx_div(fx_abs(g->a), dw);
      r->st.shadow_tests += 2;
      if (!shd_lit(pm->sc, &W, cw, tri, 0, 0)) continue;
      /* leg 2: nothing in front of the plane between W and P */
      if (!vface(r, g, rast_cube_dir(v3_sub(*P, g->Lv), &cam))) continue;
      if (!shd_lit(&g->vc, P, cosi, ptri, n, &W)) continue;
    }
    {
      /* Ks I cos / d / d: Ks I cos / d has every bit (rnd.c direct); d,
      ** not d^2, as the virtual light may lie outside the canonical box */
      fx ks = r->s->mats[r->mesh.tris[tri].mat].ks;
      for (c = 0; c < 3; c++)
        E[c] = fx_add(E[c], fx_div(fx_muldiv(fx_mul(ks, pm->L->I[c]), cosi, d), d));
    }
    g->lit++;
    any = 1;
  }
  return any;
}

int pm_light_end(rnd_ctx *r)
{
  pm_set *pm = r->pm;
  int i, ok = 1;
  if (!pm) return 1;
  for (i = 0; i < pm->ng; i++) {
    pm_group *g = &pm->g[i];
    if (g->on && pm->sc) {
      if (g->vc.oom) ok = 0;
      g->vexact += g->vc.exact;
      g->vblocked += g->vc.blocked;
      shd_free(&g->vc);
    }
    g->on = 0;
  }
  pm->any_on = 0;
  pm->L = 0; pm->sc = 0;
  return ok;
}

void pm_report(const rnd_ctx *r)
{
  const pm_set *pm = r->pm;
  int i;
  if (!pm) return;
  for (i = 0; i < pm->ng; i++) {
    const pm_group *g = &pm->g[i];
    fmt_err("  planar reflector %d (line %d): exact, %d primitives, %d "
            "triangles; eye: %lu mirror pixels (%lu left the scene), %lu "
            "reflected triangles drawn, %lu us\n", i, g->line, g->nprims,
            g->nt, g->pixels, g->misses, g->drawn, g->us_eye);
    fmt_err("    virtual lights: %lu shadow faces (%lu texel writes, %lu us), "
            "%lu window tests, %lu lit, %lu exact edge tests (%lu in shadow)\n",
            g->vfaces, g->vwrites, g->us_light, g->tests, g->lit, g->vexact,
            g->vblocked);
  }
}

void pm_free(rnd_ctx *r)
{
  pm_set *pm = r->pm;
  if (!pm) return;
  pm_light_end(r);
  plat_free(pm->g);
  plat_free(pm->t2);
  plat_free(pm->refl_group);
  plat_free(pm);
  r->pm = 0;
}
