/*
** rnd.c -- the passes of a render (see rnd.h).
*/
#include "rnd.h"
#include "shd.h"
#include "plat.h"
#include "fmt.h"

#define INV_PI ((fx)20861L)            /* 1/pi in 16.16 */

static void *alloc_n(unsigned long n, unsigned long size)
{
  return plat_alloc(n * size);
}

/* ** Camera visibility span: nearest q wins, the triangle id is kept;
** q starts exact at the span and steps by dq. */
static void vis_span(const rast_poly *p, int y, int x0, int x1)
{
  rnd_ctx *r = (rnd_ctx *)p->ctx;
  long o = (long)y * r->o.w;
  zb_i32 q = rast_q(p, x0, y);
  int x;
  for (x = x0; x < x1; x++, q += p->dq)
    if (q > r->zq[o + x]) { r->zq[o + x] = q; r->ztri[o + x] = p->tri; }
}

static int pass_vis(rnd_ctx *r)
{
  const tess_mesh *m = &r->mesh;
  long k, np = (long)r->o.w * r->o.h;
  int i;
  for (k = 0; k < np; k++) { r->zq[k] = 0; r->ztri[k] = -1; }
  for (i = 0; i < m->ntris; i++) {
    const tess_tri *t = &m->tris[i];
    rast_tri(&r->cam, m->verts[t->v[0]].p, m->verts[t->v[1]].p,
             m->verts[t->v[2]].p, t->n, t->d, (t->flags & TT_CULL) != 0,
             vis_span, i, r);
  }
  r->st.spans = r->cam.nspans;
  r->st.edgeon = r->cam.nedgeon;
  return 1;
}

/* Per-pixel geometry of the visible surface. */
typedef struct pix {
  const tess_tri *t;
  v3 P;                 /* world position                          */
  v3 n;                 /* unit normal, turned towards the eye     */
  v3 v;                 /* unit direction to the eye               */
} pix;

static void pix_geom(const rnd_ctx *r, const fx *sx, const fx *sy, int x,
                     int y, pix *g, int want_v)
{
  long o = (long)y * r->o.w + x;
  const rast_view *c = &r->cam;
  v3 dir = v3_add(c->fwd, v3_add(v3_scale(c->right, sx[x]),
                                  v3_scale(c->down, sy[y])));
  fx z = fx_muldiv(c->near, (zb_i32)1 << 30, r->zq[o]);
  g->t = &r->mesh.tris[r->ztri[o]];
  g->P = v3_add(c->eye, v3_scale(dir, z));
  tess_interp(&r->mesh, g->t, g->P, 1, &g->n, 0);
  if (v3_dot(g->n, dir) > 0) g->n = v3_neg(g->n);    /* face the eye */
  if (want_v) g->v = v3_unit(v3_neg(dir));
}

/* ** c^e for c in [0,1] and an integer exponent, by squaring. */
static fx fx_powi(fx c, long e)
{
  fx r = FX_ONE;
  while (e > 0 && r > 0) {
    if (e & 1) r = fx_mul(r, c);
    c = fx_mul(c, c);
    e >>= 1;
  }
  return r;
}

/* ** Direct light of one light on every visible pixel: Lambert (albedo/pi
** times I cos / d^2, shadow-tested) and, when asked, a Phong highlight
** ks I/d^2 cos^shine(r, v) on mirror materials (not physical: not part
** of the accuracy figures). */
static void light_pixels(rnd_ctx *r, const scn_light *L, const shd_cube *sc,
                         const fx *sx, const fx *sy)
{
  int x, y, hl = (r->o.effects & SCN_FX_HIGHLIGHTS) != 0;
  for (y = 0; y < r->o.h; y++)
    for (x = 0; x < r->o.w; x++) {
      long o = (long)y * r->o.w + x;
      pix g;
      v3 l;
      fx d2, d, cosi, e;
      const scn_mat *mt;
      int c;
      if (r->ztri[o] < 0) continue;
      pix_geom(r, sx, sy, x, y, &g, hl);
      l = v3_sub(L->pos, g.P);
      cosi = v3_dot(g.n, l);                 /* |l| cos, sign first */
      if (cosi <= 0) continue;
      d2 = v3_dot(l, l);
      if (d2 <= 0) continue;
      d = fx_sqrt(d2);
      cosi = fx_div(cosi, d);
      if (sc) {
        r->st.shadow_tests++;
        if (!shd_lit(sc, g.P, cosi)) continue;
      }
      mt = &r->s->mats[g.t->mat];
      e = fx_div(cosi, d2);
      for (c = 0; c < 3; c++)
        r->rgb[o * 3 + c] = fx_add(r->rgb[o * 3 + c],
            fx_mul(fx_mul(mt->kd[c], INV_PI), fx_mul(L->I[c], e)));
      if (hl && mt->ks > 0 && mt->shine < FX_INT(10000)) {
        v3 rr = v3_sub(v3_scale(g.n, 2 * cosi), v3_scale(l, fx_recip(d)));
        fx cr = v3_dot(rr, g.v), sp;
        if (cr > 0) {
          sp = fx_mul(mt->ks, fx_powi(cr, fx_floor(mt->shine)));
          for (c = 0; c < 3; c++)
            r->rgb[o * 3 + c] = fx_add(r->rgb[o * 3 + c],
                fx_mul(sp, fx_div(L->I[c], d2)));
        }
      }
    }
}

static void start_shade(rnd_ctx *r)
{
  long k, np = (long)r->o.w * r->o.h;
  const scn_scene *s = r->s;
  for (k = 0; k < np; k++) {
    int c;
    if (r->ztri[k] < 0) {
      r->mat[k] = -1;
      for (c = 0; c < 3; c++) r->rgb[k * 3 + c] = s->bg[c];
    } else {
      const scn_mat *mt = &s->mats[r->mesh.tris[r->ztri[k]].mat];
      r->mat[k] = (short)r->mesh.tris[r->ztri[k]].mat;
      for (c = 0; c < 3; c++)
        r->rgb[k * 3 + c] = fx_mul(fx_mul(mt->kd[c], INV_PI), s->ambient[c]);
    }
  }
}

static unsigned long lap(unsigned long *t0)
{
  unsigned long t = plat_us(), d = (t - *t0) & 0xFFFFFFFFUL;
  *t0 = t;
  return d;
}

/* ** Pixel-centre offsets (x + 0.5 - cx) / f, once per column and row. */
static int centres(rnd_ctx *r, fx **sx, fx **sy)
{
  int i;
  *sx = (fx *)alloc_n((unsigned long)r->o.w + r->o.h, sizeof(fx));
  if (!*sx) return 0;
  *sy = *sx + r->o.w;
  for (i = 0; i < r->o.w; i++)
    (*sx)[i] = fx_div(FX_INT(i) + FX_HALF - r->cam.cx, r->cam.f);
  for (i = 0; i < r->o.h; i++)
    (*sy)[i] = fx_div(FX_INT(i) + FX_HALF - r->cam.cy, r->cam.f);
  return 1;
}

/* ** Shadow-buffer near plane: small against the scene, never zero. */
static fx shadow_near(const rnd_ctx *r)
{
  (void)r;
  return FX_ONE / 64;
}

int rnd_render(rnd_ctx *r, const scn_scene *s, const rnd_opts *o,
               char *err, int n)
{
  unsigned long t0 = plat_us(), np;
  fx *sx = 0, *sy = 0;
  int i;
  r->s = s;
  r->o = *o;
  r->zq = 0; r->ztri = 0; r->rgb = 0; r->mat = 0;
  r->mesh.verts = 0; r->mesh.tris = 0; r->mesh.refl_prim = 0;
  for (i = 0; i < RND_P_NUM; i++) r->st.us[i] = 0;
  r->st.tris = r->st.dropped = r->st.spans = r->st.edgeon = r->st.pixels = 0;
  r->st.shadow_faces = r->st.shadow_faces_skipped = r->st.shadow_writes = 0;
  r->st.shadow_tests = 0;
  r->st.lights_used = 0;
  if (!rast_setup(&r->cam, s->from, v3_sub(s->at, s->from), s->up, s->angle,
                  o->w, o->h, s->hither)) {
    fmt_str(err, n, "cannot set up the view (field of view %F, %dx%d)",
            s->angle, o->w, o->h);
    return 0;
  }
  if (!tess_build(s, o->q.tess, &r->mesh)) goto oom;
  r->st.tris = (unsigned long)r->mesh.ntris;
  r->st.dropped = (unsigned long)r->mesh.ndropped;
  r->st.us[RND_P_TESS] = lap(&t0);
  np = (unsigned long)o->w * o->h;
  r->zq = (zb_i32 *)alloc_n(np, sizeof(zb_i32));
  r->ztri = (int *)alloc_n(np, sizeof(int));
  r->rgb = (fx *)alloc_n(np * 3, sizeof(fx));
  r->mat = (short *)alloc_n(np, sizeof(short));
  if (!r->zq || !r->ztri || !r->rgb || !r->mat || !centres(r, &sx, &sy))
    goto oom;
  pass_vis(r);
  r->st.us[RND_P_VIS] = lap(&t0);
  start_shade(r);
  for (i = 0; i < s->nlights; i++) {
    shd_cube sc;
    int shadows = (o->effects & SCN_FX_SHADOWS) != 0, ok = 1;
    r->st.lights_used++;
    if (shadows) {
      ok = shd_build(&sc, &r->mesh, s->lights[i].pos, o->q.shadow,
                     shadow_near(r), 63);
      r->st.shadow_faces += 6;
      r->st.shadow_writes += sc.written;
    }
    r->st.us[RND_P_SHADOW] += lap(&t0);
    if (ok) light_pixels(r, &s->lights[i], shadows ? &sc : 0, sx, sy);
    if (shadows) shd_free(&sc);
    r->st.us[RND_P_SHADE] += lap(&t0);
    if (!ok) goto oom;
  }
  for (np = 0; np < (unsigned long)o->w * o->h; np++)
    if (r->ztri[np] >= 0) r->st.pixels++;
  plat_free(sx);
  r->st.overflows = fx_overflows;
  return 1;
oom:
  plat_free(sx);
  fmt_str(err, n, "out of memory");
  return 0;
}

void rnd_free(rnd_ctx *r)
{
  tess_free(&r->mesh);
  plat_free(r->zq); plat_free(r->ztri); plat_free(r->rgb); plat_free(r->mat);
  r->zq = 0; r->ztri = 0; r->rgb = 0; r->mat = 0;
}
