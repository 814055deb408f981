/*
** lp.c -- the light pass (see lp.h).
*/
#include "lp.h"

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
  int curv, face, oom, step;    /* step: every step-th texel, flux x step^2 */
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

#define CAP FX_INT(8192)     /* sums and differences of two capped values fit */

/* ** a*b and a/b capped at +-8192 without touching the overflow count:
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
  fx inv, th, val[3], base;
  fx u, v, wsum = 0, ww[LP_MAXSPLAT];
  zb_u32 ent[LP_MAXSPLAT];
  int tri, fh, i, j, i0, i1, j0, j1, nfound = 0, ch;
  /* the ray through the centre of the step x step block at (x, y), met
  ** with the mirror triangle's plane */
  dir = rast_cube_ray(w, 2 * x + c->step, 2 * y + c->step);
  {
    v3 dc = rast_face_vec(c->face, dir);       /* (sx, sy, 1), exactly */
    sx = dc.x;
    sy = dc.y;
  }
  zt = v3_dot(T->n, dir);
  if (zt == 0) return;
  zt = fx_div(fx_sub(T->d, v3_dot(T->n, c->L->pos)), zt);
  if (zt <= 0) return;
  W = v3_add(c->L->pos, v3_scale(dir, zt));
  tess_interp(m, T, &W, c->curv, &nrm, k);
  dl2 = FX_ONE + fx_mul(sx, sx) + fx_mul(sy, sy);
  dl = fx_sqrt(dl2);
  dir3 = fx_mul(dl2, dl);
  d1 = fx_mul(zt, dl);
  iv = v3_scale(dir, fx_recip(dl));
  cosi = -v3_dot(iv, nrm);
  if (cosi <= 0) {
    if (!(T->flags & TT_TWOSIDED)) return;     /* the back does not reflect */
    nrm = v3_neg(nrm);
    for (i = 0; i < 6; i++) k[i] = -k[i];
    cosi = -cosi;
  }
  z->lit++;
  /* flux in nominal ZEM-texel units: I (n/N)^2 / |dir|^3 (x ks) */
  base = fx_div(FX_INT(z->n * c->step), FX_INT(c->sc->n));
  base = fx_div(fx_mul(base, base), dir3);
  for (ch = 0; ch < 3; ch++) {
    fx in = fx_mul(c->L->I[ch], base);
    zem_acc_add(&z->flux_in[ch], in);
    val[ch] = fx_mul(mt->ks, in);
  }
  /* grazing: 1/cos stays below 2^12 (the curvature term is capped anyway) */
  cosi = clampf(cosi, FX_ONE / 4096, FX_ONE);
  r = v3_unit(v3_add(iv, v3_scale(nrm, 2 * cosi)));
  tri = zem_trace(z, m, W, r, ZEM_TMIN, &th);
  if (z->oom) { c->oom = 1; return; }
  if (tri < 0) { z->lost++; return; }
  H = v3_add(W, v3_scale(r, th));
  tess_interp(m, &m->tris[tri], &H, 1, &mh, 0);
  /* wavefront: tangent frame s across the plane of incidence, t = s x n */
  s = v3_cross(iv, nrm);
  if (v3_maxabs(s) < FX_ONE / 256) s = v3_perp(nrm);   /* normal incidence */
  else s = v3_unit(s);
  t = v3_cross(s, nrm);
  Kt = kmul(k, t);
  Stt = v3_dot(t, Kt);
  Sts = v3_dot(s, Kt);
  Sss = v3_dot(s, kmul(k, s));
  inv = capdiv(FX_ONE, d1);
  Q11 = inv - capdiv(2 * Stt, cosi);             /* Coddington, tangential */
  Q22 = inv - 2 * fx_mul(Sss, cosi);             /* sagittal */
  Q12 = -2 * Sts;
  /* The beam of this texel, a disc of radius a = d1 sqrt(dw) across the
  ** ray at W, reaches distance d as the ellipse with conjugate semi-axes
  ** a (Id + d Q_r) e_t and a (Id + d Q_r) e_s in the reflected ray's frame
  ** (t_r in the plane of incidence, s across it); its area is
  ** pi a^2 |A(d)|, A(d) = det(Id + d Q_r).  Projected along r onto the
  ** receiver and into the map's texels it is the splat: weights
  ** 1 - x^T C^-1 x with C = E1 E1^T + E2 E2^T + I (at least a texel),
  ** normalised, so the flux is kept whatever the shape; a caustic (A = 0)
  ** only makes the ellipse thin. */
  {
    v3 tr = v3_cross(s, r), e3[2], cam, dc;
    fx M11 = FX_ONE + capmul(th, Q11), M22 = FX_ONE + capmul(th, Q22);
    fx M12 = capmul(th, Q12), aa, E[2][2], Cxx, Cxy, Cyy, det, hx, hy, rm, sc2;
    int q2;
    aa = capmul(d1, fx_div(fx_div(FX_INT(2 * c->step), FX_INT(c->sc->n)), fx_sqrt(dir3)));
    e3[0] = v3_add(v3_scale(tr, capmul(aa, M11)), v3_scale(s, capmul(aa, M12)));
    e3[1] = v3_add(v3_scale(tr, capmul(aa, M12)), v3_scale(s, capmul(aa, M22)));
    rm = v3_dot(r, mh);
    /* a beam meeting its receiver at grazing incidence: the projection
    ** stretches it at most 64 times (the texel bound clamps it later) */
    if (fx_abs(rm) < FX_ONE / 64) rm = rm < 0 ? -FX_ONE / 64 : FX_ONE / 64;
    dH = v3_sub(H, z->c);
    fh = zem_texel(z, H, &u, &v);
    cam = rast_face_vec(fh, dH);
    if (cam.z <= z->near) { z->lost++; return; }
    for (q2 = 0; q2 < 2; q2++) {
      /* along r onto the receiver plane, then d(u, v) = f (d xy z - xy dz) / z^2 */
      v3 pe = v3_sub(e3[q2], v3_scale(r, capdiv(v3_dot(e3[q2], mh), rm)));
      fx ex, ey;
      dc = rast_face_vec(fh, pe);
      ex = capdiv(capmul(z->face[fh].f, capmul(dc.x, cam.z) - capmul(cam.x, dc.z)), capmul(cam.z, cam.z));
      ey = capdiv(capmul(z->face[fh].f, capmul(dc.y, cam.z) - capmul(cam.y, dc.z)), capmul(cam.z, cam.z));
      E[q2][0] = clampf(ex, -FX_INT(LP_MAXSIDE), FX_INT(LP_MAXSIDE));
      E[q2][1] = clampf(ey, -FX_INT(LP_MAXSIDE), FX_INT(LP_MAXSIDE));
    }
    Cxx = fx_mul(E[0][0], E[0][0]) + fx_mul(E[1][0], E[1][0]) + FX_ONE;
    Cyy = fx_mul(E[0][1], E[0][1]) + fx_mul(E[1][1], E[1][1]) + FX_ONE;
    Cxy = fx_mul(E[0][0], E[0][1]) + fx_mul(E[1][0], E[1][1]);
    hx = clampf(fx_sqrt(Cxx), FX_ONE, FX_INT(LP_MAXSIDE / 2));
    hy = clampf(fx_sqrt(Cyy), FX_ONE, FX_INT(LP_MAXSIDE / 2));
    /* C^-1 = adj(C) / det; C is scaled by its largest diagonal first so
    ** that det cannot overflow (C >= I keeps it positive definite) */
    sc2 = Cxx > Cyy ? Cxx : Cyy;
    Cxx = fx_div(Cxx, sc2); Cyy = fx_div(Cyy, sc2); Cxy = fx_div(Cxy, sc2);
    det = fx_mul(Cxx, Cyy) - fx_mul(Cxy, Cxy);
    if (det < FX_ONE / 4096) det = FX_ONE / 4096;   /* scaled C: det > 0 */
    det = fx_mul(det, sc2);
    Cxx = fx_div(Cxx, det); Cyy = fx_div(Cyy, det); Cxy = fx_div(Cxy, det);
    i0 = (int)fx_floor(u - hx); i1 = (int)fx_floor(u + hx);
    j0 = (int)fx_floor(v - hy); j1 = (int)fx_floor(v + hy);
    for (j = j0; j <= j1; j++)
      for (i = i0; i <= i1; i++) {
        fx ox = FX_INT(i) + FX_HALF - u, oy = FX_INT(j) + FX_HALF - v, r2, wt;
        zb_u32 e;
        if (nfound >= LP_MAXSPLAT) continue;
        /* x^T C^-1 x = (Cyy ox^2 - 2 Cxy ox oy + Cxx oy^2) / det (C's
        ** entries are divided by det above) */
        r2 = fx_mul(Cyy, fx_mul(ox, ox)) - 2 * fx_mul(Cxy, fx_mul(ox, oy))
             + fx_mul(Cxx, fx_mul(oy, oy));
        if (r2 < 0) r2 = 0;
        wt = FX_ONE - r2;
        if (wt <= 0) continue;
        e = zem_find_plane(z, m, fh, i, j, tri);
        if (!e) continue;
        ent[nfound] = e;
        ww[nfound] = wt;
        wsum += ww[nfound++];
      }
  }
  ZB_CHECK(nfound >= 0 && nfound <= LP_MAXSPLAT);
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

/* ** Is reflector z hidden from the light on face f?  The texels of the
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
  qlim = fx_muldiv(sc->near, (zb_i32)1 << 30, zn);
  qlim = fx_add(qlim, fx_mulshift(qlim, c->rel, 30));  /* rel > 1 at shadow=1 */
  for (j = j0; j <= j1; j++)
    for (i = i0; i <= i1; i++)
      if (shd_decode(sc->depth[f][(long)j * sc->n + i]) <= qlim) return 0;
  return 1;
}

int lp_run(const scn_scene *s, const tess_mesh *m, const scn_light *L,
           shd_cube *sc, zem_map *maps, int curv, int step)
{
  lp_ctx c;
  int f, i, r;
  rast_view v;
  c.s = s; c.m = m; c.L = L; c.sc = sc; c.maps = maps; c.curv = curv;
  c.oom = 0;
  c.step = step < 1 ? 1 : step;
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
      if (hidden(&c, &maps[r], f)) { maps[r].hidden++; continue; }
      c.depth = sc->depth[f];
      for (i = 0; i < m->ntris && !c.oom; i++) {
        const tess_tri *t = &m->tris[i];
        if (t->refl != r || s->mats[t->mat].ks <= 0) continue;
        if (sc->oc && RAST_OC_OUT(sc->oc[t->v[0]], sc->oc[t->v[1]], sc->oc[t->v[2]], f))
          continue;                     /* rast_tri would reject it */
        rast_tri(&v, m->verts[t->v[0]].p, m->verts[t->v[1]].p,
                 m->verts[t->v[2]].p, t->n, t->d, 0, lp_span, i, &c);
      }
    }
  }
  return !c.oom;
}
