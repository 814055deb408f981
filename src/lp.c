/*
** lp.c -- the light pass (see lp.h).
*/
#include "lp.h"

typedef struct lp_ctx {
  const scn_scene *s;
  const tess_mesh *m;
  const scn_light *L;
  const shd_cube *sc;
  zem_map *maps;
  int curv, face, oom;
  lp_ensure_fn ensure;
  void *ectx;
  const unsigned short *depth;   /* this face of the shadow buffer */
  zb_i32 rel;                    /* depth-test bias, 2.30 relative   */
} lp_ctx;

/* ** K v for the symmetric tensor K (TK_* order). */
static v3 kmul(const fx *k, v3 v)
{
  return v3_make(fx_dot3(k[TK_XX], v.x, k[TK_XY], v.y, k[TK_XZ], v.z),
                 fx_dot3(k[TK_XY], v.x, k[TK_YY], v.y, k[TK_YZ], v.z),
                 fx_dot3(k[TK_XZ], v.x, k[TK_YZ], v.y, k[TK_ZZ], v.z));
}

static fx clampf(fx v, fx lo, fx hi)
{
  return v < lo ? lo : v > hi ? hi : v;
}

#define CAP FX_INT(16384)

/* ** a*b and a/b capped at +-16384 without touching the overflow count:
** the footprint only needs to know "very large", and grazing incidence
** and caustics are where the exact values are unbounded. */
static fx capmul(fx a, fx b)
{
  zb_u32 hi, lo;
  int neg = (a < 0) != (b < 0);
  fx_mul64(fx_abs(a), fx_abs(b), &hi, &lo);
  if (hi >= 0x4000U) return neg ? -CAP : CAP;
  a = fx_mulshift(fx_abs(a), fx_abs(b), 16);
  return neg ? -a : a;
}

static fx capdiv(fx a, fx b)
{
  fx ua = fx_abs(a), ub = fx_abs(b);
  int neg = (a < 0) != (b < 0);
  if (ub == 0 || ua / 16384 >= ub) return neg ? -CAP : CAP;
  a = fx_div(ua, ub);
  return neg ? -a : a;
}

/* ** Reflected flux of shadow texel (x, y) of mirror triangle p->tri. */
static void deposit(lp_ctx *c, const rast_poly *p, int x, int y)
{
  const tess_mesh *m = c->m;
  const tess_tri *T = &m->tris[p->tri];
  const scn_mat *mt = &c->s->mats[T->mat];
  const rast_view *w = &c->sc->face[c->face];
  zem_map *z = &c->maps[T->refl];
  v3 dir, W, nrm, iv, r, s, t, Kt, H, mh, dH;
  fx k[6], sx, sy, dl2, dl, dir3, zt, d1, cosi, Stt, Sts, Sss, Q11, Q22, Q12;
  fx inv, th, cosr, A, ratio, side, rho2, rho, cosc, dHl, dH3, val[3], base;
  fx u, v, half, wsum = 0, ww[64];
  zb_u32 ent[64];
  zb_i32 qH;
  int tri, fh, i, j, i0, i1, j0, j1, nfound = 0, ch;
  sx = fx_div(FX_INT(2 * x + 1 - c->sc->n), FX_INT(c->sc->n));
  sy = fx_div(FX_INT(2 * y + 1 - c->sc->n), FX_INT(c->sc->n));
  dir = v3_add(w->fwd, v3_add(v3_scale(w->right, sx), v3_scale(w->down, sy)));
  zt = rast_z(p, x, y);
  W = v3_add(c->L->pos, v3_scale(dir, zt));
  dl2 = FX_ONE + fx_mul(sx, sx) + fx_mul(sy, sy);
  dl = fx_sqrt(dl2);
  dir3 = fx_mul(dl2, dl);
  d1 = fx_mul(zt, dl);
  iv = v3_scale(dir, fx_recip(dl));
  tess_interp(m, T, W, c->curv, &nrm, k);
  cosi = -v3_dot(iv, nrm);
  if (cosi <= 0) {
    if (!(T->flags & TT_TWOSIDED)) return;     /* the back does not reflect */
    nrm = v3_neg(nrm);
    for (i = 0; i < 6; i++) k[i] = -k[i];
    cosi = -cosi;
  }
  if (!z->facemask && (!c->ensure(c->ectx, T->refl))) { c->oom = 1; return; }
  z->lit++;
  /* flux in nominal ZEM-texel units: I (n/N)^2 / |dir|^3 (x ks) */
  base = fx_div(FX_INT(z->n), FX_INT(c->sc->n));
  base = fx_div(fx_mul(base, base), dir3);
  for (ch = 0; ch < 3; ch++) {
    fx in = fx_mul(c->L->I[ch], base);
    zem_acc_add(&z->flux_in[ch], in);
    val[ch] = fx_mul(mt->ks, in);
  }
  cosi = clampf(cosi, FX_ONE / 4096, FX_ONE);
  r = v3_unit(v3_add(iv, v3_scale(nrm, 2 * cosi)));
  tri = zem_trace(z, m, W, r, FX_ONE / 1024, &th);
  if (tri < 0) { z->lost++; return; }
  H = v3_add(W, v3_scale(r, th));
  tess_interp(m, &m->tris[tri], H, 1, &mh, 0);
  cosr = clampf(fx_abs(v3_dot(r, mh)), FX_ONE / 64, FX_ONE);
  /* wavefront: tangent frame s across the plane of incidence, t = s x n */
  s = v3_cross(iv, nrm);
  if (v3_maxabs(s) < FX_ONE / 256) {
    v3 a = fx_abs(nrm.x) < FX_HALF ? v3_make(FX_ONE, 0, 0) : v3_make(0, FX_ONE, 0);
    s = v3_cross(a, nrm);
  }
  s = v3_unit(s);
  t = v3_cross(s, nrm);
  Kt = kmul(k, t);
  Stt = v3_dot(t, Kt);
  Sts = v3_dot(s, Kt);
  Sss = v3_dot(s, kmul(k, s));
  inv = capdiv(FX_ONE, d1);
  Q11 = inv - capdiv(2 * Stt, cosi);             /* Coddington, tangential */
  Q22 = inv - 2 * fx_mul(Sss, cosi);             /* sagittal */
  Q12 = -2 * Sts;
  /* A(d) = (1 + d Q11)(1 + d Q22) - d^2 Q12^2 */
  A = capmul(FX_ONE + capmul(th, Q11), FX_ONE + capmul(th, Q22))
      - capmul(capmul(th, Q12), capmul(th, Q12));
  A = clampf(fx_abs(A), FX_ONE / 4096, FX_INT(4096));
  /* footprint on the receiver over the ZEM texel area there, in texels */
  dH = v3_sub(H, z->c);
  rho2 = v3_dot(dH, dH);
  if (rho2 <= 0) { z->lost++; return; }
  rho = fx_sqrt(rho2);
  cosc = clampf(fx_div(fx_abs(v3_dot(mh, dH)), rho), FX_ONE / 64, FX_ONE);
  fh = zem_texel(z, H, &u, &v);
  {
    v3 cam = rast_face_vec(fh, dH);
    dHl = cam.z > 0 ? fx_div(rho, cam.z) : FX_ONE;
    dH3 = fx_mul(fx_mul(dHl, dHl), dHl);
  }
  ratio = capmul(capmul(base, capdiv(capmul(d1, d1), rho2)), cosc);
  ratio = capdiv(capmul(capmul(ratio, A), dH3), cosr);
  side = clampf(fx_sqrt(ratio), FX_INT(2), FX_INT(7));
  half = side / 2;
  qH = zem_q(z, fh, H);
  i0 = (int)fx_floor(u - half); i1 = (int)fx_floor(u + half);
  j0 = (int)fx_floor(v - half); j1 = (int)fx_floor(v + half);
  for (j = j0; j <= j1; j++)
    for (i = i0; i <= i1; i++) {
      fx ox = (FX_INT(i + 1) < u + half ? FX_INT(i + 1) : u + half)
            - (FX_INT(i) > u - half ? FX_INT(i) : u - half);
      fx oy = (FX_INT(j + 1) < v + half ? FX_INT(j + 1) : v + half)
            - (FX_INT(j) > v - half ? FX_INT(j) : v - half);
      zb_u32 e;
      if (ox <= 0 || oy <= 0 || nfound >= 64) continue;
      e = zem_find(z, m, fh, i, j, m->tris[tri].prim, qH);
      if (!e) continue;
      ent[nfound] = e;
      ww[nfound] = fx_mul(ox, oy);
      wsum += ww[nfound++];
    }
  if (!nfound || wsum <= 0) { z->lost++; return; }
  for (i = 0; i < nfound; i++) {
    zem_entry *en = zem_entry_at(z, ent[i]);
    fx share = fx_div(ww[i], wsum);
    for (ch = 0; ch < 3; ch++) {
      fx dv = fx_mul(val[ch], share);
      en->flux[ch] = fx_add(en->flux[ch], dv);
      zem_acc_add(&z->flux_dep[ch], dv);
    }
  }
  z->deposits++;
}

/* ** Mirror span in the shadow buffer: a texel is lit when the mirror is
** not behind what the light sees there by more than the bias. */
static void lp_span(const rast_poly *p, int y, int x0, int x1)
{
  lp_ctx *c = (lp_ctx *)p->ctx;
  const unsigned short *row = c->depth + (long)y * c->sc->n;
  zb_i32 q = rast_q(p, x0, y);
  int x;
  for (x = x0; x < x1 && !c->oom; x++, q += p->dq) {
    zb_i32 qs = shd_decode(row[x]);
    if (qs == 0 || qs - fx_mulshift(qs, c->rel, 30) > q) continue;
    deposit(c, p, x, y);
  }
}

int lp_run(const scn_scene *s, const tess_mesh *m, const scn_light *L,
           const shd_cube *sc, zem_map *maps, int curv, lp_ensure_fn ensure,
           void *ctx)
{
  lp_ctx c;
  int f, i;
  rast_view v;
  c.s = s; c.m = m; c.L = L; c.sc = sc; c.maps = maps; c.curv = curv;
  c.ensure = ensure; c.ectx = ctx; c.oom = 0;
  c.rel = (zb_i32)(((zb_u32)1 << 30) / 512 + ((zb_u32)3 << 29) / (zb_u32)sc->n);
  for (f = 0; f < 6; f++) {
    if (!sc->depth[f]) continue;
    c.face = f;
    c.depth = sc->depth[f];
    v = sc->face[f];
    for (i = 0; i < m->ntris && !c.oom; i++) {
      const tess_tri *t = &m->tris[i];
      if (t->refl < 0 || s->mats[t->mat].ks <= 0) continue;
      rast_tri(&v, m->verts[t->v[0]].p, m->verts[t->v[1]].p,
               m->verts[t->v[2]].p, t->n, t->d, 0, lp_span, i, &c);
    }
  }
  return !c.oom;
}
