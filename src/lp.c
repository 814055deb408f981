/*
** lp.c -- the light pass (see lp.h).
*/
#include "lp.h"
#include "cube.h"

/* Splat: an ellipse at least a texel wide, at most LP_MAXSIDE texels
** across its bounding box (cost). */
#define LP_MAXSIDE 12
#define LP_MAXSPLAT ((LP_MAXSIDE + 2) * (LP_MAXSIDE + 2))

typedef struct lp_ctx {
  const scn_scene *s;
  const tess_mesh *m;
  const scn_light *L;
  shd_cube *sc;
  zem_map *maps;
  int curv, face, refl, oom, step;  /* step: every step-th texel, flux x step^2 */
  const unsigned short *depth;   /* this face of the shadow buffer */
  zb_i32 rel;                    /* depth-test bias, 2.30 relative   */
  fx side;                       /* a sample's side at unit depth: 2 step / n */
} lp_ctx;

/* K v for the symmetric tensor K (TK_* order). */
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

#define CAP FX_INT(8192)     /* sums and differences of two capped values fit */

/* a*b and a/b capped at +-8192 without touching the overflow count:
** the footprint only needs to know "very large", and grazing incidence
** and caustics are where the exact values are unbounded. */
static fx capmul(fx a, fx b)
{
  zb_u32 hi, lo;
  int neg = (a < 0) != (b < 0);
  fx_mul64(fx_abs(a), fx_abs(b), &hi, &lo);       /* of the magnitudes: >= 0 */
  if (hi >= 0x2000U) return neg ? -CAP : CAP;     /* |a b| >= 2^29 in 16.16 */
  a = (fx)(((hi << 16) | (lo >> 16)) & 0x1FFFFFFFUL);   /* floor(|a b| / 2^16) */
  return neg ? -a : a;
}

static fx capdiv(fx a, fx b)
{
  fx ua = fx_abs(a), ub = fx_abs(b);
  int neg = (a < 0) != (b < 0);
  if (ub == 0 || ua / 8192 >= ub) return neg ? -CAP : CAP;
  a = fx_div(ua, ub);
  return neg ? -a : a;
}

/* The beam of one shadow-buffer sample, from the light to its receiver:
** deposit() runs the steps in order, each filling its part. */
typedef struct lp_beam {
  /* beam_incident: the ray through the sample, met with the mirror */
  v3 W;                   /* mirror point                                  */
  v3 iv;                  /* unit incident direction                       */
  v3 nrm;                 /* unit normal on the lit side                   */
  fx k[6];                /* shape operator on the lit side (TK_* order)   */
  fx d1;                  /* |W - L|                                       */
  fx dir3;                /* |dir|^3, dir the ray with face-axis part 1     */
  fx cosi;                /* -iv.nrm, clamped to [2^-12, 1]                 */
  v3 r;                   /* unit reflected direction                      */
  /* deposit, by zem_trace: the receiver */
  int tri;                /* its triangle                                  */
  fx th;                  /* distance from W along r                       */
  v3 H, mh;               /* hit point and the receiver's unit normal      */
  /* beam_wavefront: Q_r in the frame (t, s) at W */
  v3 s;                   /* across the plane of incidence (t = s x nrm)    */
  fx Q11, Q22, Q12;       /* tangential, sagittal, mixed                    */
} lp_beam;

/* The splat (beam_footprint): the footprint as an ellipse in map texels,
** weights 1 - x^T C^-1 x around (u, v). */
typedef struct lp_splat {
  int fh;                 /* map face of H                                 */
  fx u, v;                /* H in its texels                               */
  fx hx, hy;              /* half-sides of the bounding box, texels         */
  fx cxx, cxy, cyy;       /* C / det C: x^T C^-1 x = cyy x^2 - 2 cxy x y + cxx y^2 */
} lp_splat;

/* The incident ray of shadow texel (x, y) of face c->face: the ray
** through the centre of the step x step block at (x, y), met with the
** plane of mirror triangle T, and its reflection.  0 when it does not
** reflect: parallel to the plane, behind the light, or on the back of a
** one-sided mirror. */
static int beam_incident(const lp_ctx *c, const tess_tri *T, int x, int y,
                         lp_beam *b)
{
  v3 dir, dc;
  fx zt, dl2, dl;
  int i;
  dir = rast_cube_ray(&c->sc->face[c->face], 2 * x + c->step, 2 * y + c->step);
  dc = rast_face_vec(c->face, dir);            /* (sx, sy, 1), exactly */
  zt = v3_dot(T->n, dir);
  if (zt == 0) return 0;
  zt = fx_div(fx_sub(T->d, v3_dot(T->n, c->L->pos)), zt);
  if (zt <= 0) return 0;
  b->W = v3_add(c->L->pos, v3_scale(dir, zt));
  tess_interp(c->m, T, &b->W, c->curv, &b->nrm, b->k);
  dl2 = FX_ONE + fx_mul(dc.x, dc.x) + fx_mul(dc.y, dc.y);
  dl = fx_sqrt(dl2);
  b->dir3 = fx_mul(dl2, dl);
  b->d1 = fx_mul(zt, dl);
  b->iv = v3_scale(dir, fx_recip(dl));
  b->cosi = -v3_dot(b->iv, b->nrm);
  if (b->cosi <= 0) {
    if (!(T->flags & TT_TWOSIDED)) return 0;   /* the back does not reflect */
    b->nrm = v3_neg(b->nrm);
    for (i = 0; i < 6; i++) b->k[i] = -b->k[i];
    b->cosi = -b->cosi;
  }
  /* grazing: 1/cos stays below 2^12 (the curvature term is capped anyway) */
  b->cosi = clampf(b->cosi, FX_ONE / 4096, FX_ONE);
  b->r = v3_unit(v3_add(b->iv, v3_scale(b->nrm, 2 * b->cosi)));
  return 1;
}

/* The reflected wavefront Q_r at W (doc/DESIGN.txt section 4): tangent frame
** s across the plane of incidence, t = s x n; Coddington's equations. */
static void beam_wavefront(lp_beam *b)
{
  v3 t, Kt;
  fx Stt, Sts, Sss, inv;
  b->s = v3_cross(b->iv, b->nrm);
  if (v3_maxabs(b->s) < FX_ONE / 256) b->s = v3_perp(b->nrm);  /* normal incidence */
  else b->s = v3_unit(b->s);
  t = v3_cross(b->s, b->nrm);
  Kt = kmul(b->k, t);
  Stt = v3_dot(t, Kt);
  Sts = v3_dot(b->s, Kt);
  Sss = v3_dot(b->s, kmul(b->k, b->s));
  inv = capdiv(FX_ONE, b->d1);
  b->Q11 = inv - capdiv(2 * Stt, b->cosi);      /* Coddington, tangential */
  b->Q22 = inv - 2 * fx_mul(Sss, b->cosi);      /* sagittal */
  b->Q12 = -2 * Sts;
}

/* The footprint of the beam at its hit H, as a splat of map z.
** The beam of the sample, a disc of radius a = d1 sqrt(dw) across the ray
** at W (side: the sample's side on its face at unit depth, so that dw =
** side^2 / |dir|^3), reaches distance d as the ellipse with conjugate
** semi-axes a (Id + d Q_r) e_t and a (Id + d Q_r) e_s in the reflected
** ray's frame (t_r in the plane of incidence, s across it); its area is
** pi a^2 |A(d)|, A(d) = det(Id + d Q_r).  Projected along r onto the
** receiver and into the map's texels it is the splat: weights
** 1 - x^T C^-1 x with C = E1 E1^T + E2 E2^T + I (at least a texel),
** normalised, so the flux is kept whatever the shape; a caustic (A = 0)
** only makes the ellipse thin.  0 when H is not in front of the map's
** near plane. */
static int beam_footprint(const lp_beam *b, const zem_map *z, fx side,
                          lp_splat *sp)
{
  v3 tr = v3_cross(b->s, b->r), e3[2], cam, dc;
  fx M11 = FX_ONE + capmul(b->th, b->Q11), M22 = FX_ONE + capmul(b->th, b->Q22);
  fx M12 = capmul(b->th, b->Q12), aa, E[2][2], Cxx, Cxy, Cyy, det, rm, sc2, zz;
  int q2;
  aa = capmul(b->d1, fx_div(side, fx_sqrt(b->dir3)));
  e3[0] = v3_add(v3_scale(tr, capmul(aa, M11)), v3_scale(b->s, capmul(aa, M12)));
  e3[1] = v3_add(v3_scale(tr, capmul(aa, M12)), v3_scale(b->s, capmul(aa, M22)));
  rm = v3_dot(b->r, b->mh);
  /* a beam meeting its receiver at grazing incidence: the projection
  ** stretches it at most 64 times (the texel bound clamps it later) */
  if (fx_abs(rm) < FX_ONE / 64) rm = rm < 0 ? -FX_ONE / 64 : FX_ONE / 64;
  sp->fh = zem_texel(z, b->H, &sp->u, &sp->v);
  cam = rast_face_vec(sp->fh, v3_sub(b->H, z->c));
  if (cam.z <= z->near) return 0;
  zz = capmul(cam.z, cam.z);
  for (q2 = 0; q2 < 2; q2++) {
    /* along r onto the receiver plane, then d(u, v) = f (d xy z - xy dz) / z^2 */
    v3 pe = v3_sub(e3[q2], v3_scale(b->r, capdiv(v3_dot(e3[q2], b->mh), rm)));
    fx ex, ey, f = z->face[sp->fh].f;
    dc = rast_face_vec(sp->fh, pe);
    ex = capdiv(capmul(f, capmul(dc.x, cam.z) - capmul(cam.x, dc.z)), zz);
    ey = capdiv(capmul(f, capmul(dc.y, cam.z) - capmul(cam.y, dc.z)), zz);
    E[q2][0] = clampf(ex, -FX_INT(LP_MAXSIDE), FX_INT(LP_MAXSIDE));
    E[q2][1] = clampf(ey, -FX_INT(LP_MAXSIDE), FX_INT(LP_MAXSIDE));
  }
  Cxx = fx_mul(E[0][0], E[0][0]) + fx_mul(E[1][0], E[1][0]) + FX_ONE;
  Cyy = fx_mul(E[0][1], E[0][1]) + fx_mul(E[1][1], E[1][1]) + FX_ONE;
  Cxy = fx_mul(E[0][0], E[0][1]) + fx_mul(E[1][0], E[1][1]);
  sp->hx = clampf(fx_sqrt(Cxx), FX_ONE, FX_INT(LP_MAXSIDE / 2));
  sp->hy = clampf(fx_sqrt(Cyy), FX_ONE, FX_INT(LP_MAXSIDE / 2));
  /* C^-1 = adj(C) / det; C is scaled by its largest diagonal first so
  ** that det cannot overflow (C >= I keeps it positive definite) */
  sc2 = Cxx > Cyy ? Cxx : Cyy;
  Cxx = fx_div(Cxx, sc2); Cyy = fx_div(Cyy, sc2); Cxy = fx_div(Cxy, sc2);
  det = fx_mul(Cxx, Cyy) - fx_mul(Cxy, Cxy);
  if (det < FX_ONE / 4096) det = FX_ONE / 4096;   /* scaled C: det > 0 */
  det = fx_mul(det, sc2);
  sp->cxx = fx_div(Cxx, det); sp->cyy = fx_div(Cyy, det); sp->cxy = fx_div(Cxy, det);
  return 1;
}

/* The splat into map z: flux val[] of the beam spread over the entries
** of the receiver (triangle tri's surface) in the texels of the ellipse,
** by weights normalised to sum 1.  0 when no entry takes any. */
static int beam_splat(zem_map *z, const tess_mesh *m, int tri,
                      const lp_splat *sp, const fx val[3])
{
  fx wsum = 0, ww[LP_MAXSPLAT];
  zb_u32 ent[LP_MAXSPLAT];
  int i, j, i0, i1, j0, j1, nfound = 0, ch;
  i0 = (int)fx_floor(sp->u - sp->hx); i1 = (int)fx_floor(sp->u + sp->hx);
  j0 = (int)fx_floor(sp->v - sp->hy); j1 = (int)fx_floor(sp->v + sp->hy);
  for (j = j0; j <= j1; j++)
    for (i = i0; i <= i1; i++) {
      fx ox = FX_INT(i) + FX_HALF - sp->u, oy = FX_INT(j) + FX_HALF - sp->v, r2, wt;
      zb_u32 e;
      if (nfound >= LP_MAXSPLAT) continue;
      /* x^T C^-1 x = (Cyy ox^2 - 2 Cxy ox oy + Cxx oy^2) / det (sp's
      ** entries are C's divided by det) */
      r2 = fx_mul(sp->cyy, fx_mul(ox, ox)) - 2 * fx_mul(sp->cxy, fx_mul(ox, oy))
           + fx_mul(sp->cxx, fx_mul(oy, oy));
      if (r2 < 0) r2 = 0;
      wt = FX_ONE - r2;
      if (wt <= 0) continue;
      e = zem_find_plane(z, m, sp->fh, i, j, tri);
      if (!e) continue;
      ent[nfound] = e;
      ww[nfound] = wt;
      wsum += ww[nfound++];
    }
  ZB_CHECK(nfound >= 0 && nfound <= LP_MAXSPLAT);
  if (!nfound || wsum <= 0) return 0;
  for (i = 0; i < nfound; i++) {
    zem_entry *en = zem_entry_at(z, ent[i]);
    fx share = fx_div(ww[i], wsum);
    for (ch = 0; ch < 3; ch++) {
      fx dv = fx_mul(val[ch], share);
      en->flux[ch] = fx_add(en->flux[ch], dv);
      zem_acc_add(&z->flux_dep[ch], dv);
    }
  }
  return 1;
}

/* Reflected flux of shadow texel (x, y) of mirror triangle p->tri: the
** incident ray, its hit, the reflected wavefront, the footprint, the
** splat. */
static void deposit(lp_ctx *c, const rast_poly *p, int x, int y)
{
  const tess_tri *T = &c->m->tris[p->tri];
  zem_map *z = &c->maps[T->refl];
  lp_beam b;
  lp_splat sp;
  fx base, val[3];
  int ch;
  if (!beam_incident(c, T, x, y, &b)) return;
  z->lit++;
  /* flux in nominal ZEM-texel units: I (n/N)^2 / |dir|^3 (x ks) */
  base = fx_div(FX_INT(z->n * c->step), FX_INT(c->sc->n));
  base = fx_div(fx_mul(base, base), b.dir3);
  for (ch = 0; ch < 3; ch++) {
    fx in = fx_mul(c->L->I[ch], base);
    zem_acc_add(&z->flux_in[ch], in);
    val[ch] = fx_mul(c->s->mats[T->mat].ks, in);
  }
  b.tri = zem_trace(z, c->m, b.W, b.r, ZEM_TMIN, &b.th);
  if (z->oom) { c->oom = 1; return; }
  if (b.tri < 0) { z->lost++; return; }
  b.H = v3_add(b.W, v3_scale(b.r, b.th));
  tess_interp(c->m, &c->m->tris[b.tri], &b.H, 1, &b.mh, 0);
  beam_wavefront(&b);
  if (!beam_footprint(&b, z, c->side, &sp) || !beam_splat(z, c->m, b.tri, &sp, val)) {
    z->lost++;
    return;
  }
  z->deposits++;
}

/* Mirror span in the shadow buffer: a texel is lit when the mirror is
** not behind what the light sees there by more than the bias. */
static void lp_span(const rast_poly *p, int y, int x0, int x1)
{
  lp_ctx *c = (lp_ctx *)p->ctx;
  const unsigned short *row;
  zb_i32 q;
  int x;
  if (y % c->step) return;            /* only every step-th row and column */
  x = x0 + (c->step - x0 % c->step) % c->step;
  if (x >= x1) return;
  if (!c->depth) {                    /* the face is built when a mirror needs it */
    if (!shd_face(c->sc, c->face)) { c->oom = 1; return; }
    c->depth = c->sc->depth[c->face];
  }
  row = c->depth + (long)y * c->sc->n;
  for (; x < x1 && !c->oom; x += c->step) {
    zb_i32 qs = shd_decode(row[x]);
    /* exact q at each sample: samples are step pixels apart */
    q = rast_q(p, x, y);
    if (qs == 0 || qs - fx_mulshift(qs, c->rel, 30) > q) continue;
    deposit(c, p, x, y);
  }
}

/* Is reflector z hidden from the light on face f?  The texels of the
** bounding box of its bounding sphere's projection all hold a surface
** nearer than the sphere's nearest point (by more than the bias): then no
** texel of it can pass the depth test, and it is not scan-converted at
** all (a mirror no light sees costs this look and nothing more).  The
** face must be built (it is, if anything visible falls in it; else the
** look builds it, as the scan conversion would). */
static int hidden(lp_ctx *c, const zem_map *z, int f)
{
  shd_cube *sc = c->sc;
  const rast_view *w = &sc->face[f];
  v3 cam = rast_face_vec(f, v3_sub(z->c, sc->pos));
  fx R = z->radius, zn = fx_sub(cam.z, R), zf = fx_add(cam.z, R), u0, u1, v0, v1;
  zb_i32 qlim;
  int i, j, i0, i1, j0, j1;
  if (zf <= sc->near) return 1;                  /* all behind the face */
  if (zn <= sc->near) return 0;                  /* around the light    */
  u0 = fx_sub(cam.x, R); u0 = fx_div(u0, u0 < 0 ? zn : zf);
  u1 = fx_add(cam.x, R); u1 = fx_div(u1, u1 > 0 ? zn : zf);
  v0 = fx_sub(cam.y, R); v0 = fx_div(v0, v0 < 0 ? zn : zf);
  v1 = fx_add(cam.y, R); v1 = fx_div(v1, v1 > 0 ? zn : zf);
  if (u1 < -FX_ONE || u0 > FX_ONE || v1 < -FX_ONE || v0 > FX_ONE) return 1;
  i0 = (int)fx_floor(w->cx + fx_mul(w->f, u0 < -FX_ONE ? -FX_ONE : u0));
  i1 = (int)fx_floor(w->cx + fx_mul(w->f, u1 > FX_ONE ? FX_ONE : u1));
  j0 = (int)fx_floor(w->cy + fx_mul(w->f, v0 < -FX_ONE ? -FX_ONE : v0));
  j1 = (int)fx_floor(w->cy + fx_mul(w->f, v1 > FX_ONE ? FX_ONE : v1));
  if (i0 < 0) i0 = 0;
  if (j0 < 0) j0 = 0;
  if (i1 >= sc->n) i1 = sc->n - 1;
  if (j1 >= sc->n) j1 = sc->n - 1;
  if (!shd_face(sc, f)) { c->oom = 1; return 1; }
  /* nearer than the sphere's nearest point, with the depth-test bias */
  qlim = fx_qinv(sc->near, zn);
  qlim = fx_add(qlim, fx_mulshift(qlim, c->rel, 30));  /* rel > 1 at shadow=1 */
  for (j = j0; j <= j1; j++)
    for (i = i0; i <= i1; i++)
      if (shd_decode(sc->depth[f][(long)j * sc->n + i]) <= qlim) return 0;
  return 1;
}

/* A mirror triangle of the reflector in force (cube_scan's take). */
static int of_refl(const void *ctx, const tess_tri *t)
{
  const lp_ctx *c = (const lp_ctx *)ctx;
  return t->refl == c->refl && c->s->mats[t->mat].ks > 0;
}

int lp_run(const scn_scene *s, const tess_mesh *m, const scn_light *L,
           shd_cube *sc, zem_map *maps, int curv, int step)
{
  lp_ctx c;
  int f, r;
  rast_view v;
  c.s = s; c.m = m; c.L = L; c.sc = sc; c.maps = maps; c.curv = curv;
  c.oom = 0;
  c.step = step < 1 ? 1 : step;
  c.side = fx_div(FX_INT(2 * c.step), FX_INT(sc->n));
  /* is the mirror texel the nearest thing the light sees there?  The
  ** shadow face holds the same surface, rasterized at the same pixel
  ** centre, so the bias need not grow with the slant as shd_lit's does:
  ** 1.5 texels of depth change at 45 degrees (3 / 2n) for the facets of
  ** a tessellated mirror, plus 2^-9, four steps of the code's 11-bit
  ** mantissa */
  c.rel = (zb_i32)(((zb_u32)1 << 30) / 512 + ((zb_u32)3 << 29) / (zb_u32)sc->n);
  for (f = 0; f < 6; f++) {
    c.face = f;
    v = sc->face[f];
    for (r = 0; r < m->nrefl && !c.oom; r++) {
      if (maps[r].planar) continue;       /* exact, by pm.c */
      if (hidden(&c, &maps[r], f)) { maps[r].hidden++; continue; }
      c.depth = sc->depth[f];
      c.refl = r;
      cube_scan(&v, sc->oc, f, m, 0, of_refl, lp_span, &c, &c.oom);
    }
  }
  return !c.oom;
}
