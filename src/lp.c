/*
** lp.c -- the light pass (see lp.h).
*/
#include "lp.h"
#include "lpr.h"
#include "cube.h"
#include "rcv.h"
#include "plat.h"

/* Splat: an ellipse at least a texel wide, at most LP_MAXSIDE texels
** across its bounding box (cost). */
#define LP_MAXSIDE 12
#define LP_MAXSPLAT ((LP_MAXSIDE + 2) * (LP_MAXSIDE + 2))

/* Adaptive: a sample's footprint is fine when its beam's semi-axes reach
** at most this many map texels (half a texel: the beam covers about
** one).  test/test_lp.c sets it, LP_FORCE (refine everything to the
** finest block) and the hooks LP_HOOK_CELLS and LP_HOOK_COMMIT. */
#ifndef LP_FOOT
#define LP_FOOT FX_HALF
#endif
#ifndef LP_FORCE
#define LP_FORCE 0
#endif

typedef struct lp_ctx {
  const scn_scene *s;
  const tess_mesh *m;
  const scn_light *L;
  shd_cube *sc;
  zem_map *maps;
  int curv, face, refl, oom, step;  /* step: every step-th texel, flux x step^2 */
  int smask, sshift;             /* step - 1 and log2 step when step is a
                                    power of 2; else smask -1 */
  const unsigned short *depth;   /* this face of the shadow buffer */
  zb_i32 rel;                    /* depth-test bias, 2.30 relative   */
  fx side;                       /* a sample's side at unit depth: 2 step / n */
  /* adaptive (lp_adapt): the box of the reflector in force on face face */
  int adapt;
  int top;                       /* top block side: step 2^k <= LP_TOP       */
  int ax, ay, aw, ah;            /* box: origin and size, multiples of top   */
  int *id;                       /* its cells: mirror triangle lit, or -1
                                    (all -1 between boxes)                   */
  int lx0, lx1, ly0, ly1;        /* the lit cells' bounds (texels, inclusive) */
  int rx, ry, rw, rh;            /* the region: those, to top's grid         */
  unsigned short *pc;            /* the region's pyramid: lit cells          */
  zb_u32 *pw;                    /* and their solid angle                    */
  long cap;                      /* cells id has room for                    */
  int hint;                      /* the side the last footprint asked for
                                    (lp_want of hext, hside; 0: not yet)     */
  fx hext;                       /* the last footprint measured              */
  int hside;                     /* and its sample's side                    */
  long lev[LP_NLEV];             /* the pyramid's levels: first entries      */
  fx base;                       /* (map face size / n)^2 of the reflector   */
  fx inv2n;                      /* 2 / n                                    */
  int floor;                     /* occlusion edges and disagreements stop
                                    here: max(step, 2)                       */
  lp_stats *st;
  lpr *rec;                      /* the mirror spans of the shadow face      */
  int halt;                      /* stop the scan of the mirror: oom, or its
                                    spans recorded (lp_adapt replays them) */
} lp_ctx;

/* v mod step for v >= 0 (span coordinates lie in the face): a mask when
** step is a power of 2 (the default 2), no division a span */
#define LP_MOD(c, v) ((c)->smask >= 0 ? (v) & (c)->smask : (v) % (c)->step)
#define LP_DIV(c, v) ((c)->smask >= 0 ? (v) >> (c)->sshift : (v) / (c)->step)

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

FX_INL fx capdiv(fx a, fx b)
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
  fx ext;                 /* the beam's largest semi-axis component, texels
                             (before the clamps: the refinement's measure) */
  int fold;               /* sign of A(d) = det(Id + d Q_r): -1, 0, 1       */
  fx cxx, cxy, cyy;       /* C / det C: x^T C^-1 x = cyy x^2 - 2 cxy x y + cxx y^2 */
  v3 H, mh, pe[2];        /* the hit, its normal and the ellipse's conjugate
                             semi-axes on the receiver plane (world): rcv.h */
} lp_splat;

/* The incident ray of shadow texel (x, y) of face c->face: the ray
** through the centre of the step x step block at (x, y), met with the
** plane of mirror triangle T, and its reflection.  0 when it does not
** reflect: parallel to the plane, behind the light, on the back of a
** one-sided mirror, or where the interpolated normal faces away from the
** light on a front the light sees. */
static int beam_incident_at(const lp_ctx *c, const tess_tri *T, int x2,
                            int y2, lp_beam *b)
{
  v3 dir, dc;
  fx zt, dl2, dl, side;
  int i;
  dir = rast_cube_ray(&c->sc->face[c->face], x2, y2);
  dc = rast_face_vec(c->face, dir);            /* (sx, sy, 1), exactly */
  zt = v3_dot(T->n, dir);
  if (zt == 0) return 0;
  side = zt;                                   /* < 0: T's front faces the light */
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
    /* the side is the triangle's, not the interpolated normal's (as
    ** shade_geom's): on a two-sided curved patch lit on its front, a
    ** normal that turns a little away by the terminator is not its back
    ** (turned round, it reflected light into the surface's own shadow:
    ** jacks_s1_tess's caustic spikes) */
    if (side < 0) return 0;
    b->nrm = v3_neg(b->nrm);
    for (i = 0; i < 6; i++) b->k[i] = -b->k[i];
    b->cosi = -b->cosi;
  }
  /* grazing: 1/cos stays below 2^12 (the curvature term is capped anyway) */
  b->cosi = clampf(b->cosi, FX_ONE / 4096, FX_ONE);
  b->r = v3_unit(v3_add(b->iv, v3_scale(b->nrm, 2 * b->cosi)));
  return 1;
}

/* The same, through (x2/2, y2/2) of the face (half-texel units). */
static int beam_incident(const lp_ctx *c, const tess_tri *T, int x, int y,
                         lp_beam *b)
{
  return beam_incident_at(c, T, 2 * x + c->step, 2 * y + c->step, b);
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
/* sign(a d - b^2), exact */
static int det_sign(fx a, fx d, fx b)
{
  fx_acc s;
  fx_acc_zero(&s);
  fx_acc_mul(&s, a, d, 0);
  fx_acc_mul(&s, b, b, 1);
  return s.top < 0 ? -1 : (s.top | s.hi | s.lo) ? 1 : 0;
}

/* beam_footprint for a beam of solid angle sdw^2 */
static int beam_footprint_dw(const lp_beam *b, const zem_map *z, fx sdw,
                             lp_splat *sp)
{
  v3 tr = v3_cross(b->s, b->r), e3[2], cam, dc;
  fx M11 = FX_ONE + capmul(b->th, b->Q11), M22 = FX_ONE + capmul(b->th, b->Q22);
  fx M12 = capmul(b->th, b->Q12), aa, E[2][2], Cxx, Cxy, Cyy, det, rm, sc2, zz;
  int q2;
  aa = capmul(b->d1, sdw);
  sp->fold = det_sign(M11, M22, M12);
  sp->ext = 0;
  e3[0] = v3_add(v3_scale(tr, capmul(aa, M11)), v3_scale(b->s, capmul(aa, M12)));
  e3[1] = v3_add(v3_scale(tr, capmul(aa, M12)), v3_scale(b->s, capmul(aa, M22)));
  rm = v3_dot(b->r, b->mh);
  /* a beam meeting its receiver at grazing incidence: the projection
  ** stretches it at most 64 times (the texel bound clamps it later) */
  if (fx_abs(rm) < FX_ONE / 64) rm = rm < 0 ? -FX_ONE / 64 : FX_ONE / 64;
  sp->fh = zem_texel(z, b->H, &sp->u, &sp->v);
  sp->H = b->H; sp->mh = b->mh;
  cam = rast_face_vec(sp->fh, v3_sub(b->H, z->c));
  if (cam.z <= z->near) return 0;
  zz = capmul(cam.z, cam.z);
  for (q2 = 0; q2 < 2; q2++) {
    /* along r onto the receiver plane, then d(u, v) = f (d xy z - xy dz) / z^2 */
    v3 pe = v3_sub(e3[q2], v3_scale(b->r, capdiv(v3_dot(e3[q2], b->mh), rm)));
    fx ex, ey, f = z->face[sp->fh].f;
    sp->pe[q2] = pe;
    dc = rast_face_vec(sp->fh, pe);
    ex = capdiv(capmul(f, capmul(dc.x, cam.z) - capmul(cam.x, dc.z)), zz);
    ey = capdiv(capmul(f, capmul(dc.y, cam.z) - capmul(cam.y, dc.z)), zz);
    if (fx_abs(ex) > sp->ext) sp->ext = fx_abs(ex);
    if (fx_abs(ey) > sp->ext) sp->ext = fx_abs(ey);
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

/* The beam of a sample side wide (at unit depth) on the face. */
static int beam_footprint(const lp_beam *b, const zem_map *z, fx side,
                          lp_splat *sp)
{
  return beam_footprint_dw(b, z, fx_div(side, fx_sqrt(b->dir3)), sp);
}

/* The splat into map z: flux val[] of the beam spread over the entries
** of the receiver (triangle tri's surface) in the texels of the ellipse,
** by weights normalised to sum 1.  0 when no entry takes any. */
static int beam_splat(zem_map *z, const tess_mesh *m, int tri,
                      const lp_splat *sp, const fx val[3])
{
  fx wsum = 0, ww[LP_MAXSPLAT], oxs[LP_MAXSIDE + 2], rxs[LP_MAXSIDE + 2];
  zb_u32 ent[LP_MAXSPLAT];
  int i, j, i0, i1, j0, j1, nfound = 0, ch, prim = TESS_SURF(m, &m->tris[tri]);
  i0 = (int)fx_floor(sp->u - sp->hx); i1 = (int)fx_floor(sp->u + sp->hx);
  j0 = (int)fx_floor(sp->v - sp->hy); j1 = (int)fx_floor(sp->v + sp->hy);
  /* hx, hy <= LP_MAXSIDE / 2: at most (LP_MAXSIDE + 1)^2 texels, so every
  ** one found has room */
  ZB_CHECK(i1 - i0 < LP_MAXSIDE + 2 && j1 - j0 < LP_MAXSIDE + 2);
  /* x^T C^-1 x = (Cyy ox^2 - 2 Cxy ox oy + Cxx oy^2) / det (sp's entries
  ** are C's divided by det): the terms of ox alone once a column, of oy
  ** alone once a row */
  for (i = i0; i <= i1; i++) {
    fx ox = FX_INT(i) + FX_HALF - sp->u;
    oxs[i - i0] = ox;
    rxs[i - i0] = fx_mul(sp->cyy, fx_mul(ox, ox));
  }
  for (j = j0; j <= j1; j++) {
    fx oy = FX_INT(j) + FX_HALF - sp->v, ry = fx_mul(sp->cxx, fx_mul(oy, oy));
    for (i = i0; i <= i1; i++) {
      fx r2, wt;
      zb_u32 e;
      r2 = rxs[i - i0] - 2 * fx_mul(sp->cxy, fx_mul(oxs[i - i0], oy)) + ry;
      if (r2 < 0) r2 = 0;
      wt = FX_ONE - r2;
      if (wt <= 0) continue;
      e = zem_find_surf(z, m, sp->fh, i, j, tri, prim);
      if (!e) continue;
      ent[nfound] = e;
      ww[nfound] = wt;
      wsum += ww[nfound++];
    }
  }
  ZB_CHECK(nfound >= 0 && nfound <= LP_MAXSPLAT);
  if (!nfound || wsum <= 0) return 0;
  for (i = 0; i < nfound; i++) {
    fx share = fx_div(ww[i], wsum), *fl = zem_flux_add(z, zem_entry_at(z, ent[i]));
    if (!fl) return 0;                             /* out of memory: z->oom */
    for (ch = 0; ch < 3; ch++) {
      fx dv = fx_mul(val[ch], share);
      fl[ch] = fx_add(fl[ch], dv);
      zem_acc_add(&z->flux_dep[ch], dv);
    }
  }
  return 1;
}

/* A lit sample of mirror triangle T: its incoming flux I base counted
** into z (z->lit, flux_in), and val[] = Ks I base, what it reflects. */
static void lp_flux_in(const lp_ctx *c, const tess_tri *T, zem_map *z,
                       fx base, fx val[3])
{
  int ch;
  z->lit++;
  for (ch = 0; ch < 3; ch++) {
    fx in = fx_mul(c->L->I[ch], base);
    zem_acc_add(&z->flux_in[ch], in);
    val[ch] = fx_mul(c->s->mats[T->mat].ks, in);
  }
}

/* The sample's flux into the eye's pixels too (rcv.h, quality recv). */
static void lp_recv(const lp_ctx *c, int tri, const lp_splat *sp,
                    const zem_map *z, const fx val[3])
{
  if (c->sc->rcv) rcv_splat(c->sc->rcv, tri, sp->H, sp->mh, sp->pe, z->n, val);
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
  int ok;
  if (!beam_incident(c, T, x, y, &b)) return;
  /* flux in nominal ZEM-texel units: I (n/N)^2 / |dir|^3 (x ks) */
  base = fx_div(FX_INT(z->n * c->step), FX_INT(c->sc->n));
  lp_flux_in(c, T, z, fx_div(fx_mul(base, base), b.dir3), val);
  b.tri = zem_trace(z, c->m, b.W, b.r, ZEM_TMIN, &b.th);
  if (z->oom) { c->oom = 1; return; }
  if (b.tri < 0) { z->lost++; return; }
  b.H = v3_add(b.W, v3_scale(b.r, b.th));
  tess_interp(c->m, &c->m->tris[b.tri], &b.H, 1, &b.mh, 0);
  beam_wavefront(&b);
  ok = beam_footprint(&b, z, c->side, &sp);
  if (ok) lp_recv(c, b.tri, &sp, z, val);
  if (!ok || !beam_splat(z, c->m, b.tri, &sp, val)) {
    if (z->oom) { c->oom = 1; return; }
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
  if (LP_MOD(c, y)) return;           /* only every step-th row and column */
  x = x0 + LP_MOD(c, c->step - LP_MOD(c, x0));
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
/* The texels b[0..3] = i0, i1, j0, j1 (inclusive, within the face) of
** the bounding box of z's bounding sphere's projection into face f, and
** its nearest depth *zn: 0 when it is all behind the face or outside it;
** the whole face, *zn 0, when the sphere holds the light. */
static int face_box(const lp_ctx *c, const zem_map *z, int f, int b[4], fx *zn)
{
  const shd_cube *sc = c->sc;
  const rast_view *w = &sc->face[f];
  v3 cam = rast_face_vec(f, v3_sub(z->c, sc->pos));
  fx R = z->radius, zf = fx_add(cam.z, R), u0, u1, v0, v1;
  *zn = fx_sub(cam.z, R);
  if (zf <= sc->near) return 0;                  /* all behind the face */
  if (*zn <= sc->near) {                         /* around the light    */
    b[0] = b[2] = 0; b[1] = b[3] = sc->n - 1; *zn = 0;
    return 1;
  }
  u0 = fx_sub(cam.x, R); u0 = fx_div(u0, u0 < 0 ? *zn : zf);
  u1 = fx_add(cam.x, R); u1 = fx_div(u1, u1 > 0 ? *zn : zf);
  v0 = fx_sub(cam.y, R); v0 = fx_div(v0, v0 < 0 ? *zn : zf);
  v1 = fx_add(cam.y, R); v1 = fx_div(v1, v1 > 0 ? *zn : zf);
  if (u1 < -FX_ONE || u0 > FX_ONE || v1 < -FX_ONE || v0 > FX_ONE) return 0;
  b[0] = (int)fx_floor(w->cx + fx_mul(w->f, u0 < -FX_ONE ? -FX_ONE : u0));
  b[1] = (int)fx_floor(w->cx + fx_mul(w->f, u1 > FX_ONE ? FX_ONE : u1));
  b[2] = (int)fx_floor(w->cy + fx_mul(w->f, v0 < -FX_ONE ? -FX_ONE : v0));
  b[3] = (int)fx_floor(w->cy + fx_mul(w->f, v1 > FX_ONE ? FX_ONE : v1));
  if (b[0] < 0) b[0] = 0;
  if (b[2] < 0) b[2] = 0;
  if (b[1] >= sc->n) b[1] = sc->n - 1;
  if (b[3] >= sc->n) b[3] = sc->n - 1;
  return 1;
}

/* The box (origin, size) on top's grid around the texels b of face_box;
** its cells. */
static long box_cells(const lp_ctx *c, const int b[4], int *ax, int *ay,
                      int *aw, int *ah)
{
  *ax = b[0] / c->top * c->top; *ay = b[2] / c->top * c->top;
  *aw = (b[1] + 1 - *ax + c->top - 1) / c->top * c->top;
  *ah = (b[3] + 1 - *ay + c->top - 1) / c->top * c->top;
  return (long)(*aw / c->step) * (*ah / c->step);
}

static int hidden(lp_ctx *c, const zem_map *z, int f)
{
  shd_cube *sc = c->sc;
  fx zn;
  zb_i32 qlim;
  int i, j, b[4], i0, i1, j0, j1;
  if (!face_box(c, z, f, b, &zn)) return 1;
  if (zn == 0) return 0;                         /* around the light    */
  i0 = b[0]; i1 = b[1]; j0 = b[2]; j1 = b[3];
  /* the face with z's mirror spans recorded, when the box it then gets
  ** has room already (lp_box allocates nothing, so keeps the record) */
  if (!lpr_face(c->rec, sc, f, box_cells(c, b, &i, &j, &i, &j) <= c->cap ? z->refl : -1)) {
    c->oom = 1;
    return 1;
  }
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

/* ---- adaptive sampling (lp.h) ----
** The cells: step x step texels each, lit when its sample texel (the
** top-left one, lp_span's) passes the depth test, carrying then step^2
** times its centre's solid angle, as a uniform sample does.  A block is
** made of whole cells and its solid angle is the sum of theirs: exactly
** the sum of its quarters'.  The sums of each level of blocks are kept in
** a pyramid (level k: blocks of step 2^k texels). */

/* A block's sample: its ray's beam as far as the splat, not yet
** deposited. */
typedef struct lp_smp {
  int ok;                 /* 1 footprint found, -1 lost, 0 no reflection */
  int mtri, rtri;         /* mirror and receiver triangles               */
  int full;               /* every cell of its block in the face is lit  */
  zb_u32 w;               /* solid angle of its lit cells, 2^16 (2/n)^2  */
  lp_splat sp;
} lp_smp;

/* A block: its corner (x0, y0) and side in texels, its lit cells, its
** cells inside the face, its solid angle. */
typedef struct lp_blk { int x0, y0, side; long cnt, area; zb_u32 w; } lp_blk;

/* The cell of texel (x, y) in the box. */
#define LP_CELL(c, x, y) ((long)LP_DIV(c, (y) - (c)->ay) * LP_DIV(c, (c)->aw) \
                          + LP_DIV(c, (x) - (c)->ax))

/* Mirror span into the box: the triangle id of every cell whose sample
** texel passes lp_span's depth test.  Where two mirror triangles pass,
** the one that faces the light is kept. */
static void lp_mark(const rast_poly *p, int y, int x0, int x1)
{
  lp_ctx *c = (lp_ctx *)p->ctx;
  const unsigned short *row;
  int x, *id;
  if (c->halt) return;
  if (LP_MOD(c, y) || y < c->ay || y >= c->ay + c->ah) return;
  x = x0 + LP_MOD(c, c->step - LP_MOD(c, x0));
  if (x < c->ax) x = c->ax;
  if (x1 > c->ax + c->aw) x1 = c->ax + c->aw;
  if (x >= x1) return;
  if (!c->depth) {
    /* the face is built at the first span that needs it (as before) and
    ** its mirror spans recorded then: the spans so far changed nothing,
    ** so the scan starts again from the record (lp_adapt) */
    if (!lpr_face(c->rec, c->sc, c->face, c->refl)) { c->oom = c->halt = 1; return; }
    c->depth = c->sc->depth[c->face];
    if (lpr_whole(c->rec, c->face, c->refl)) { c->halt = 1; return; }
  }
  row = c->depth + (long)y * c->sc->n;
  /* x - ax is a multiple of step: the cells of the span are consecutive */
  for (id = &c->id[LP_CELL(c, x, y)]; x < x1; x += c->step, id++) {
    zb_i32 qs = shd_decode(row[x]);
    /* exact q at each sample, as lp_span's */
    if (qs == 0 || qs - fx_mulshift(qs, c->rel, 30) > rast_q(p, x, y)) continue;
    if (x < c->lx0) c->lx0 = x;
    if (x > c->lx1) c->lx1 = x;
    if (y < c->ly0) c->ly0 = y;
    if (y > c->ly1) c->ly1 = y;
    if (*id >= 0) {
      const tess_tri *a = &c->m->tris[*id], *t = &c->m->tris[p->tri];
      if (v3_dot(a->n, c->L->pos) > a->d || v3_dot(t->n, c->L->pos) <= t->d)
        continue;
    }
    *id = p->tri;
  }
}

/* 2^16 |dir|^-3 at (x2/2, y2/2) of the face: a texel's solid angle in
** units of (2/n)^2. */
static fx lp_dw(const lp_ctx *c, int x2, int y2)
{
  fx sx = fx_div(FX_INT(x2 - c->sc->n), FX_INT(c->sc->n));
  fx sy = fx_div(FX_INT(y2 - c->sc->n), FX_INT(c->sc->n));
  fx dl2 = FX_ONE + fx_mul(sx, sx) + fx_mul(sy, sy);
  return fx_recip(fx_mul(dl2, fx_sqrt(dl2)));
}

/* Level k of the pyramid: its first entry; its width is rw / (step 2^k). */
static void lp_levels(lp_ctx *c)
{
  long o = 0, nx = c->rw / c->step, ny = c->rh / c->step;
  int k;
  for (k = 0; k < LP_NLEV; k++) { c->lev[k] = o; o += nx * ny; nx /= 2; ny /= 2; }
}

/* A cell of level 0 (id: its mirror triangle, or -1): lit or not and
** its solid angle, *w that of its 2 x 2 group's centre (at (x, y) the
** group's corner), found at the first lit cell of the group. */
static void lp_cell0(lp_ctx *c, unsigned short *pc, zb_u32 *pw, int id,
                     zb_u32 *w, int x, int y)
{
  int st = c->step;
  *pc = id >= 0;
  if (id < 0) { *pw = 0; return; }
  if (!*w) *w = (zb_u32)st * st * (zb_u32)lp_dw(c, 2 * x + 2 * st, 2 * y + 2 * st);
  *pw = *w;
  if (c->st) c->st->cells++;
}

/* The pyramid over the region: level 0 the cells (each lit one's solid
** angle the centre's of its 2 x 2 group of cells: one root and division
** for four), each level up the sums of four. */
static void lp_cells(lp_ctx *c)
{
  int st = c->step, nx = c->rw / st, ny = c->rh / st, i, j, k;
  long o = 0, o2, bw = c->aw / st;
  /* the region's cell (0, 0) in the box (rx - ax, ry - ay: multiples of
  ** step); cell (i, j) of the region is id0[j bw + i] */
  const int *id0 = c->id + LP_CELL(c, c->rx, c->ry);
  for (j = 0; j < ny; j += 2) {
    /* rows j, j + 1 of the cells (id0) and of level 0 (pc, pw) */
    const int *r0 = id0 + (long)j * bw;
    unsigned short *p0 = c->pc + (long)j * nx;
    zb_u32 *w0 = c->pw + (long)j * nx;
    int y = c->ry + j * st;
    for (i = 0; i < nx; i += 2) {
      /* (odd nx or ny only when top = step, which has no level above:
      ** a step scaled up with the shadow size, found by make gen-long) */
      int x = c->rx + i * st;
      zb_u32 w = 0;
      lp_cell0(c, p0 + i, w0 + i, r0[i], &w, x, y);
      if (i + 1 < nx) lp_cell0(c, p0 + i + 1, w0 + i + 1, r0[i + 1], &w, x, y);
      if (j + 1 < ny) {
        lp_cell0(c, p0 + nx + i, w0 + nx + i, r0[bw + i], &w, x, y);
        if (i + 1 < nx) lp_cell0(c, p0 + nx + i + 1, w0 + nx + i + 1, r0[bw + i + 1], &w, x, y);
      }
    }
  }
  for (k = 1; (st << k) <= c->top; k++) {
    o2 = o + (long)nx * ny;
    for (j = 0; j < ny / 2; j++)
      for (i = 0; i < nx / 2; i++) {
        long a = o + (long)2 * j * nx + 2 * i, e = o2 + (long)j * (nx / 2) + i;
        c->pc[e] = (unsigned short)(c->pc[a] + c->pc[a + 1] + c->pc[a + nx] + c->pc[a + nx + 1]);
        c->pw[e] = c->pw[a] + c->pw[a + 1] + c->pw[a + nx] + c->pw[a + nx + 1];
      }
    o = o2; nx /= 2; ny /= 2;
  }
}

/* Block (x0, y0) of side (step 2^k, on its grid): its sums. */
static void lp_block(const lp_ctx *c, int x0, int y0, int side, lp_blk *bk)
{
  int k = 0, n = c->sc->n, st = c->step;
  long e, cx, cy;
  while ((st << k) < side) k++;
  e = c->lev[k] + (long)(y0 - c->ry) / side * (c->rw / side) + (x0 - c->rx) / side;
  bk->x0 = x0; bk->y0 = y0; bk->side = side;
  bk->cnt = c->pc[e]; bk->w = c->pw[e];
  cx = x0 + side < n ? side / st : x0 < n ? (n - x0 + st - 1) / st : 0;
  cy = y0 + side < n ? side / st : y0 < n ? (n - y0 + st - 1) / st : 0;
  bk->area = cx * cy;
}

/* The ray of block bk: through the centre of its cells in the face when
** all are lit, else through the centroid of the lit cells' centres (a
** block at an occlusion edge); its mirror triangle is the one of the
** cell there, or else of the first lit cell. */
static int lp_aim(const lp_ctx *c, const lp_blk *bk, int *x2, int *y2)
{
  int n = c->sc->n, st = c->step, x, y, t;
  int xe = bk->x0 + bk->side < n ? bk->x0 + bk->side : n;
  int ye = bk->y0 + bk->side < n ? bk->y0 + bk->side : n;
  long sx = 0, sy = 0;
  if (bk->cnt == bk->area) {
    *x2 = 2 * bk->x0 + (xe - bk->x0 + st - 1) / st * st;
    *y2 = 2 * bk->y0 + (ye - bk->y0 + st - 1) / st * st;
  } else {
    for (y = bk->y0; y < ye; y += st)
      for (x = bk->x0; x < xe; x += st)
        if (c->id[LP_CELL(c, x, y)] >= 0) { sx += 2 * x + st; sy += 2 * y + st; }
    *x2 = (int)((sx + bk->cnt / 2) / bk->cnt);
    *y2 = (int)((sy + bk->cnt / 2) / bk->cnt);
  }
  x = *x2 / 2 - (*x2 / 2 - bk->x0) % st; y = *y2 / 2 - (*y2 / 2 - bk->y0) % st;
  t = x < xe && y < ye ? c->id[LP_CELL(c, x, y)] : -1;
  for (y = bk->y0; t < 0 && y < ye; y += st)
    for (x = bk->x0; t < 0 && x < xe; x += st)
      t = c->id[LP_CELL(c, x, y)];
  return t;
}

/* The footprint (largest semi-axis, map texels) a sample of side texels
** may have: LP_FOOT; four times that below 4 texels, so that single
** texels are sampled only where a beam is four times under-sampled. */
static fx lp_foot(int side)
{
  return side < 4 ? 4 * LP_FOOT : LP_FOOT;
}

/* The block side at which a footprint of ext, measured on a block of
** side, would be lp_foot's (footprints scale with the side). */
static int lp_want(fx ext, int side)
{
  long w;
  if (ext < FX_ONE / 128) return 2 * LP_TOP;       /* collimated */
  w = (long)(fx_div(fx_mul(FX_INT(side), LP_FOOT), ext) >> 16);
  if (w < 4) w = fx_div(fx_mul(FX_INT(side), 4 * LP_FOOT), ext) >= FX_INT(2) ? 2 : 1;
  return w > 2 * LP_TOP ? 2 * LP_TOP : (int)w;
}

/* The sample of block bk (lit texels > 0): incident ray, receiver,
** wavefront and footprint, as deposit() finds them. */
static void lp_trace(lp_ctx *c, int x2, int y2, int side, lp_smp *q)
{
  lp_beam b;
  const tess_tri *T = &c->m->tris[q->mtri];
  zem_map *z = &c->maps[T->refl];
  q->ok = 0; q->rtri = -1;
  if (c->st) c->st->evals++;
  if (!beam_incident_at(c, T, x2, y2, &b)) return;
  q->ok = -1;
  b.tri = zem_trace(z, c->m, b.W, b.r, ZEM_TMIN, &b.th);
  if (z->oom) { c->oom = 1; return; }
  if (b.tri < 0) return;
  q->rtri = b.tri;
  b.H = v3_add(b.W, v3_scale(b.r, b.th));
  tess_interp(c->m, &c->m->tris[b.tri], &b.H, 1, &b.mh, 0);
  beam_wavefront(&b);
  /* dw = (2/n)^2 w 2^-16: its root 2 sqrt(w) / n */
  if (beam_footprint_dw(&b, z, fx_mul(c->inv2n, fx_sqrt((fx)(q->w & 0x3FFFFFFFUL))),
                        &q->sp)) {
    q->ok = 1;
    c->hext = q->sp.ext; c->hside = side; c->hint = 0;
  }
}

static void lp_eval(lp_ctx *c, const lp_blk *bk, lp_smp *q)
{
  int x2, y2;
  q->w = bk->w; q->full = bk->cnt == bk->area;
  q->mtri = lp_aim(c, bk, &x2, &y2);
  lp_trace(c, x2, y2, bk->side, q);
}

/* Deposits sample q (deposit()'s counts and flux), of side 'side'. */
static void lp_commit(lp_ctx *c, const lp_smp *q, int side)
{
  const tess_tri *T = &c->m->tris[q->mtri];
  zem_map *z = &c->maps[T->refl];
  fx val[3];
  int k = 0;
  if (c->st) {
    while (k < LP_NLEV - 1 && (c->step << k) < side) k++;
    c->st->lev[k]++;
  }
#ifdef LP_HOOK_COMMIT
  LP_HOOK_COMMIT(c, q, side);
#endif
  if (!q->ok) return;
  lp_flux_in(c, T, z, fx_mul(c->base, (fx)(q->w & 0x3FFFFFFFUL)), val);
  if (q->ok > 0) lp_recv(c, q->rtri, &q->sp, z, val);
  if (q->ok < 0 || !beam_splat(z, c->m, q->rtri, &q->sp, val)) { z->lost++; return; }
  z->deposits++;
}

/* Why quarters a and b (both with lit texels) cannot stand as samples
** side by side: LP_WHY_* + 1, or 0. */
static int lp_disagree(const lp_ctx *c, const lp_smp *a, const lp_smp *b)
{
  fx du, dv;
  if (a->ok != b->ok) return 1 + LP_WHY_RECV;
  if (a->ok < 1) return 0;
  if (a->sp.fh != b->sp.fh ||
      TESS_SURF(c->m, &c->m->tris[a->rtri]) != TESS_SURF(c->m, &c->m->tris[b->rtri]))
    return 1 + LP_WHY_RECV;
  if (a->sp.fold != b->sp.fold) return 1 + LP_WHY_FOLD;
  if (!c->curv && a->mtri != b->mtri) return 1 + LP_WHY_MIRROR;
  /* ext >= 0 can reach FX_MAX (a beam spread wide near a fold): a
  ** footprint of 4096 texels or more is never a jump, and below that the
  ** sum cannot overflow (found by make gen-long: test/repro) */
  du = fx_abs(fx_sub(a->sp.u, b->sp.u)); dv = fx_abs(fx_sub(a->sp.v, b->sp.v));
  if (a->sp.ext < FX_INT(4096) && b->sp.ext < FX_INT(4096) &&
      (du > dv ? du : dv) > 2 * (a->sp.ext + b->sp.ext) + FX_INT(2))
    return 1 + LP_WHY_JUMP;
  return 0;
}

static void lp_node(lp_ctx *c, int x0, int y0, int side, int want);


/* Block bk (side > step, all of it in the face lit): its quarters'
** samples; all four split where two neighbours disagree (down to
** floor), one alone where its footprint is too wide (down to step); the
** others are deposited. */
static void lp_split(lp_ctx *c, const lp_blk *bk)
{
  static const int pair[4][2] = { { 0, 1 }, { 2, 3 }, { 0, 2 }, { 1, 3 } };
  lp_blk qb[4];
  lp_smp q[4];
  int h = bk->side / 2, k, why = 0;
  for (k = 0; k < 4 && !c->oom; k++) {
    lp_block(c, bk->x0 + (k & 1) * h, bk->y0 + (k >> 1) * h, h, &qb[k]);
    if (qb[k].cnt) lp_eval(c, &qb[k], &q[k]);
  }
  if (c->oom) return;
  for (k = 0; k < 4 && !why; k++)
    if (qb[pair[k][0]].cnt && qb[pair[k][1]].cnt)
      why = lp_disagree(c, &q[pair[k][0]], &q[pair[k][1]]);
  if (h <= c->floor) why = 0;
  if (why && c->st) c->st->why[why - 1]++;
  for (k = 0; k < 4 && !c->oom; k++) {
    int wide = q[k].ok == 1 && q[k].sp.ext > lp_foot(h) && h > c->step;
    if (!qb[k].cnt) continue;
    if (why || wide) {
      if (c->st) { c->st->wasted++; if (!why) c->st->why[LP_WHY_FOOT]++; }
      lp_node(c, qb[k].x0, qb[k].y0, h, wide ? lp_want(q[k].sp.ext, h) : h);
    } else
      lp_commit(c, &q[k], h);
  }
}

/* Block (x0, y0) of side: nothing when nothing is lit; one sample when
** it is a finest block; its four quarters when the mirror covers it in
** part (an occlusion edge), or when quarters of half the side would
** still be wider than want (a footprint measured a level up) or than
** the hint (the last footprint measured, nearby; not below floor: one
** outlier must not send its neighbours to single texels): no ray is
** traced for them; else lp_split decides.  At an occlusion edge a block of floor
** texels is one sample, through the centroid of its lit cells. */
static void lp_node(lp_ctx *c, int x0, int y0, int side, int want)
{
  lp_blk bk;
  lp_smp q;
  int h = side / 2, k;
  lp_block(c, x0, y0, side, &bk);
  if (!bk.cnt) return;
  if (side <= c->floor && !LP_FORCE) {
    lp_eval(c, &bk, &q);
    if (c->oom) return;
    if (side <= c->step || q.ok != 1 || q.sp.ext <= lp_foot(side)) {
      lp_commit(c, &q, side);
      return;
    }
    if (c->st) { c->st->wasted++; c->st->why[LP_WHY_FOOT]++; }
    for (k = 0; k < 4 && !c->oom; k++) lp_node(c, x0 + (k & 1) * h, y0 + (k >> 1) * h, h, h);
    return;
  }
  if (side <= c->step) {
    lp_eval(c, &bk, &q);
    if (c->oom) return;
    lp_commit(c, &q, side);
    return;
  }
  if (h > c->floor && !c->hint) c->hint = lp_want(c->hext, c->hside);
  if (bk.cnt < bk.area || h > want || (h > c->hint && h > c->floor) || LP_FORCE) {
    if (c->st && bk.cnt < bk.area) c->st->why[LP_WHY_EDGE]++;
    for (k = 0; k < 4 && !c->oom; k++)
      lp_node(c, x0 + (k & 1) * h, y0 + (k >> 1) * h, h, want);
    return;
  }
  lp_split(c, &bk);
}

/* The box of reflector r on face f, its origin and size on top's grid;
** room for it.  0 when nothing of r can be there (or out of memory). */
static int lp_box(lp_ctx *c, int r)
{
  int b[4];
  long k, nt;
  fx zn;
  if (!face_box(c, &c->maps[r], c->face, b, &zn)) return 0;
  nt = box_cells(c, b, &c->ax, &c->ay, &c->aw, &c->ah);
  if (nt > c->cap) {          /* the pyramid: at most 4/3 of the cells */
    lpr_drop(c->rec);         /* nothing is allocated while it is held */
    plat_free(c->id); plat_free(c->pc); plat_free(c->pw);
    c->id = (int *)plat_alloc((unsigned long)nt * sizeof(int));
    c->pc = (unsigned short *)plat_alloc((unsigned long)(nt / 3 + 1) * 4 * sizeof(short));
    c->pw = (zb_u32 *)plat_alloc((unsigned long)(nt / 3 + 1) * 4 * sizeof(zb_u32));
    c->cap = nt;
    if (!c->id || !c->pc || !c->pw) { c->oom = 1; c->cap = 0; return 0; }
    for (k = 0; k < nt; k++) c->id[k] = -1;
  }
  return 1;
}

/* Reflector r on face f, adaptively: its lit texels into the box, the
** cells of their bounds, every top block there; then the box is all -1
** again. */
static void lp_adapt(lp_ctx *c, rast_view *v, int r)
{
  int x, y;
  if (!lp_box(c, r)) return;
  c->lx0 = c->ly0 = c->sc->n; c->lx1 = c->ly1 = -1;
  c->hint = c->top;
  c->base = fx_div(FX_INT(c->maps[r].n), FX_INT(c->sc->n));
  c->base = fx_mul(c->base, c->base);
  /* the mirror's spans: from the record of the shadow face's build
  ** (hidden() built it), or rasterised, and then, once lp_mark has built
  ** the face and recorded them, from that record */
  c->halt = 0;
  if (!lpr_replay(c->rec, c->face, r, lp_mark, c, &c->halt))
    cube_scan_runs(v, c->sc->oc, c->face, c->m, r, of_refl, lp_mark, c, &c->halt);
  if (c->halt && !c->oom) {              /* lp_mark recorded the spans */
    c->halt = 0;
    lpr_replay(c->rec, c->face, r, lp_mark, c, &c->halt);
  }
  lpr_drop(c->rec);                  /* before anything else is allocated */
  if (c->oom || c->lx1 < 0) return;
  c->rx = c->lx0; c->ry = c->ly0;
  c->rw = (c->lx1 + 1 - c->rx + c->top - 1) / c->top * c->top;
  c->rh = (c->ly1 + 1 - c->ry + c->top - 1) / c->top * c->top;
  if (c->rx + c->rw > c->ax + c->aw) c->rx = c->ax + c->aw - c->rw;
  if (c->ry + c->rh > c->ay + c->ah) c->ry = c->ay + c->ah - c->rh;
  lp_levels(c);
  lp_cells(c);
#ifdef LP_HOOK_CELLS
  LP_HOOK_CELLS(c);
#endif
  for (y = c->ry; y < c->ry + c->rh && !c->oom; y += c->top)
    for (x = c->rx; x < c->rx + c->rw && !c->oom; x += c->top)
      lp_node(c, x, y, c->top, c->top);
  for (y = c->ly0; y <= c->ly1; y += c->step) {
    int *id = &c->id[LP_CELL(c, c->lx0, y)];
    for (x = c->lx0; x <= c->lx1; x += c->step) *id++ = -1;
  }
}

void lp_stats_zero(lp_stats *st)
{
  int k;
  for (k = 0; k < LP_NLEV; k++) st->lev[k] = 0;
  for (k = 0; k < LP_NWHY; k++) st->why[k] = 0;
  st->evals = st->wasted = st->cells = 0;
}

int lp_run(const scn_scene *s, const tess_mesh *m, const scn_light *L,
           shd_cube *sc, zem_map *maps, int curv, int step, int adapt,
           lp_stats *st)
{
  return lp_run_set(s, m, L, sc, maps, curv, step, adapt, st, 0, m->nrefl);
}

int lp_run_set(const scn_scene *s, const tess_mesh *m, const scn_light *L,
               shd_cube *sc, zem_map *maps, int curv, int step, int adapt,
               lp_stats *st, int r0, int r1)
{
  lp_ctx c;
  lpr rec;
  int f, r;
  rast_view v;
  c.s = s; c.m = m; c.L = L; c.sc = sc; c.maps = maps; c.curv = curv;
  c.oom = 0;
  c.step = step < 1 ? 1 : step;
  c.smask = (c.step & (c.step - 1)) ? -1 : c.step - 1;
  for (c.sshift = 0; (1 << c.sshift) < c.step; c.sshift++) {}
  c.adapt = adapt; c.st = st;
  c.id = 0; c.pc = 0; c.pw = 0; c.cap = 0;
  c.rec = &rec;
  lpr_init(&rec, s, m, adapt);
  for (c.top = c.step; c.top * 2 <= LP_TOP; c.top *= 2) {}
  c.floor = c.step < 2 && c.top >= 2 ? 2 : c.step;
  c.inv2n = fx_div(FX_INT(2), FX_INT(sc->n));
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
    for (r = r0; r < r1 && !c.oom; r++) {
      if (maps[r].planar) continue;       /* exact, by pm.c */
      if (hidden(&c, &maps[r], f)) { maps[r].hidden++; continue; }
      c.depth = sc->depth[f];
      c.refl = r;
      if (c.adapt) lp_adapt(&c, &v, r);
      else cube_scan_runs(&v, sc->oc, f, m, r, of_refl, lp_span, &c, &c.oom);
    }
  }
  plat_free(c.id); plat_free(c.pc); plat_free(c.pw);
  lpr_drop(&rec);
  return !c.oom;
}
