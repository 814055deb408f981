/*
** seg.c -- how finely curved primitives are cut (see seg.h): segment
** counts from the surface's curvature and its size in every view.
*/
#include "seg.h"

#define SEG_LAX 6                    /* convex or diffuse: 6 times the bound */

/* The largest binary angle a < 90 degrees with s(a) * den <= num * c(a)
** (s, c: sin, cos; both sides of the test stay in range). */
static zb_u32 seg_ang_search(fx num, fx den, int use_tan)
{
  zb_u32 lo = 0, hi = 16383;
  while (lo < hi) {
    zb_u32 mid = (lo + hi + 1) / 2;
    fx l = fx_mul(fx_sin(mid), den), r = use_tan ? fx_mul(num, fx_cos(mid)) : num;
    if (l <= r) lo = mid; else hi = mid - 1;
  }
  return lo;
}

/* A dish's normal tilt at the rim, atan(rim / 2f), binary angle. */
zb_u32 seg_dish_tilt(const scn_prim *p)
{
  return seg_ang_search(p->rb, 2 * p->ra, 1);
}

/* A cap's angle from the axis at the rim, asin(min(rim / |R|, 1)). */
zb_u32 seg_cap_tilt(const scn_prim *p)
{
  fx R = fx_abs(p->ra);
  return p->rb >= R ? 16384 : seg_ang_search(p->rb, R, 0);
}


#define SEG_TWO_PI 411775L            /* 2 pi in 16.16 */
#define SEG_DEG 3754936L              /* 180 / pi in 16.16: degrees a radian */
#define SEG_PI 205887L

/* a b / c for positive a, b, c, or cap when it exceeds cap (no
** saturation, nothing counted). */
static fx seg_ratio(fx a, fx b, fx c, fx cap)
{
  fx q;
  if (a <= 0 || b <= 0) return 0;
  if (c <= 0 || fx_bitlen((zb_u32)a) + fx_bitlen((zb_u32)b) - fx_bitlen((zb_u32)c) > 29)
    return cap;
  q = fx_muldiv(a, b, c);
  return q > cap ? cap : q;
}

/* What sizes a curved primitive: the turn of its normal around and along
** (binary angles), the arc lengths around (its widest circle) and along,
** the widest circle's radius, a bounding sphere. */
typedef struct seg_geo {
  zb_u32 tu, tv;
  fx au, av, rim, rad;
  v3 c;
} seg_geo;

static void seg_shape(const scn_prim *p, seg_geo *g)
{
  fx r, h;
  zb_u32 al;
  g->c = p->a;
  if (p->kind == SCN_SPHERE) {
    r = fx_abs(p->ra);
    g->tu = 65536UL; g->tv = 32768UL; g->rim = g->rad = r;
    g->au = seg_ratio(SEG_TWO_PI, r, FX_ONE, FX_INT(512));
    g->av = g->au / 2;
    return;
  }
  if (p->kind == SCN_CONE) {
    v3 ax = v3_sub(p->b, p->a);
    fx len = v3_len(ax), r0 = fx_abs(p->ra), r1 = fx_abs(p->rb);
    fx hyp = v3_len(v3_make(len, r1 - r0, 0));
    r = r0 > r1 ? r0 : r1;
    g->tu = hyp ? (zb_u32)fx_div(len, hyp) : 0;   /* 2 pi cos(slope) */
    g->tv = 0;
    g->rim = r; g->rad = fx_add(fx_sar(len, 1), r);
    g->au = seg_ratio(SEG_TWO_PI, r, FX_ONE, FX_INT(512)); g->av = len;
    g->c = v3_add(p->a, v3_scale(ax, FX_HALF));
    return;
  }
  r = p->rb;                                       /* dish or cap */
  al = p->kind == SCN_DISH ? seg_dish_tilt(p) : seg_cap_tilt(p);
  g->tu = (zb_u32)fx_sin(al); g->tv = al;
  /* the depth at the rim: rim tan(al) / 2 (dish), R (1 - cos al) (cap) */
  h = p->kind == SCN_DISH ? seg_ratio(r, fx_sin(al), 2 * fx_cos(al), FX_INT(64))
                          : fx_mul(fx_abs(p->ra), FX_ONE - fx_cos(al));
  g->rim = r; g->rad = fx_add(r, h);
  g->au = seg_ratio(SEG_TWO_PI, r, FX_ONE, FX_INT(512));
  g->av = fx_add(r, h);
  g->c = v3_add(p->a, v3_scale(p->b, p->kind == SCN_CAP && p->ra < 0 ? -h / 2 : h / 2));
}

/* ceil(turn / err): turn a binary angle, err degrees (16.16, > 0) */
static int seg_ang_n(zb_u32 turn, fx err)
{
  return (int)((turn * 360UL + (zb_u32)err - 1) / (zb_u32)err);
}

/* Segments of arc au (units) at px pixels a unit, facets of g samples. */
static int seg_px(fx arc, fx px, fx g)
{
  fx q = seg_ratio(arc, px, g, FX_INT(SEG_MAX));
  return (int)fx_floor(q + FX_ONE - 1);
}

/* Whether the side that reflects (the normal's) is concave. */
static int seg_concave(const scn_prim *p)
{
  switch (p->kind) {
  case SCN_SPHERE: return p->ra < 0;
  case SCN_CONE:   return p->ra < 0 && p->rb < 0;
  case SCN_CAP:    return p->ra > 0;
  default:         return p->kind == SCN_DISH;
  }
}

void seg_counts(const scn_scene *s, const seg_opts *o, int prim, int *nu, int *nv)
{
  const scn_prim *p = &s->prims[prim];
  seg_geo g;
  fx err;
  int au, av, pu = 0, pv = 0, sag = 0, sagv = 0, i;
  fx gs = s->mats[p->mat].ks > 0 ? FX_ONE : FX_INT(2);
  *nu = *nv = 0;
  if (p->kind != SCN_SPHERE && p->kind != SCN_CONE && p->kind != SCN_DISH &&
      p->kind != SCN_CAP) return;
  if (o->n >= 3) {
    *nu = o->n > SEG_MAX ? SEG_MAX : o->n;
    *nv = p->kind == SCN_CONE ? 1 : *nu / 2 < 2 ? 2 : *nu / 2;
    return;
  }
  seg_shape(p, &g);
  /* a mirror that concentrates light (concave on its reflecting side)
  ** keeps the bound; a convex mirror, which spreads it, and a diffuse
  ** surface, whose shading interpolates the normal, take SEG_LAX times
  ** it (at the default 2 degrees: 12, about the 32 segments of before) */
  err = o->err;
  if (!seg_concave(p) || s->mats[p->mat].ks <= 0)
    err = err > FX_INT(45) / SEG_LAX ? FX_INT(45) : SEG_LAX * err;
  /* 15/16 of it: two facets' normals lie up to 4% further apart than
  ** their rows or columns (a sphere's facets near a pole; rounding of
  ** short edges) */
  err = err < FX_ONE / 16 ? FX_ONE / 16 : err - err / 16;
  au = seg_ang_n(g.tu, err);
  av = seg_ang_n(g.tv, err);
  if (o->nviews == 0) pu = pv = SEG_MAX;
  for (i = 0; i < o->nviews; i++) {
    /* pixels a unit at the primitive's nearest point */
    fx d = fx_sub(v3_len(v3_sub(g.c, o->views[i].eye)), g.rad), px, pr;
    int n;
    if (d < g.rad / 16) d = g.rad / 16;
    if (d < FX_ONE / 256) d = FX_ONE / 256;
    px = seg_ratio(o->views[i].f, FX_ONE, d, FX_INT(16384));
    if ((n = seg_px(g.au, px, gs)) > pu) pu = n;
    if ((n = seg_px(g.av, px, gs)) > pv) pv = n;
    /* the chords within 1/4 sample of the surface: around, the widest
    ** circle's (radius P samples): n >= pi sqrt(2 P); along, an arc av
    ** turning by tv: n >= sqrt(tv av px / 2) */
    pr = seg_ratio(g.rim, px, FX_ONE, FX_INT(8192));
    n = (int)fx_floor(fx_mul(SEG_PI, fx_sqrt(2 * pr)) + FX_ONE - 1);
    if (n > sag) sag = n;
    pr = seg_ratio(seg_ratio(g.av, px, FX_INT(2), FX_INT(16384)),
                   fx_mul((fx)g.tv, SEG_TWO_PI), FX_ONE, FX_INT(16384));
    n = (int)fx_floor(fx_sqrt(pr) + FX_ONE - 1);
    if (n > sagv) sagv = n;
  }
  *nu = au < pu ? au : pu;
  if (*nu < sag) *nu = sag;
  *nv = av < pv ? av : pv;
  if (*nv < sagv) *nv = sagv;
  if (*nu < 8) *nu = 8;
  if (*nu > SEG_MAX) *nu = SEG_MAX;
  if (*nv < 2) *nv = 2;
  if (*nv > SEG_MAX / 2) *nv = SEG_MAX / 2;
  if (p->kind == SCN_CONE) *nv = 1;
}

int seg_patch_edge(const seg_opts *o, v3 pa, v3 na, v3 pb, v3 nb)
{
  v3 e = v3_sub(pb, pa);
  fx len = v3_len(e), d = v3_dot(na, nb), sag, err = o->err;
  int n = 1, nt, np = 0, i;
  if (d >= FX_ONE || len == 0) return 1;
  /* the sagitta of the arc turning by t over chord len: len/2 tan(t/4) =
  ** len/2 sin(t/2) / (1 + cos(t/2)), sin and cos of t/2 from cos t = d */
  sag = fx_div(fx_mul(len / 2, fx_sqrt((FX_ONE - d) / 2)),
               FX_ONE + fx_sqrt((FX_ONE + (d > -FX_ONE ? d : -FX_ONE)) / 2));
  /* a part turns by about 8 sag / (n len): at most 360/n degrees
  ** (tess=n), or SEG_LAX times err (15/16 of it, as seg_counts) */
  if (o->n >= 3) err = FX_INT(360) / o->n;
  else {
    err = err > FX_INT(45) / SEG_LAX ? FX_INT(45) : SEG_LAX * err;
    err -= err / 16;
  }
  nt = (int)fx_floor(seg_ratio(8 * sag, SEG_DEG, fx_mul(len, err), FX_INT(SEG_PATCH_MAX)) +
                     FX_ONE - 1);
  if (o->n >= 3 || o->nviews == 0) n = nt;
  else {
    /* as seg_counts cuts a curved primitive: the turn's parts unless they
    ** would be smaller than 2 samples in every view (np: a triangle is cut
    ** as finely as its finest edge, so its other edges' parts are smaller
    ** than their own count says; 1 sample made rings_s1_tess2's 1920
    ** patches 27140 triangles, 2 make them 14202), but always enough that
    ** a part's chord, sag / n^2 from the arc, lies within 1/4 sample in
    ** every view (n) */
    for (i = 0; i < o->nviews; i++) {
      fx dv = fx_sub(v3_len(v3_sub(v3_add(pa, v3_scale(e, FX_HALF)), o->views[i].eye)), len / 2);
      int k;
      if (dv < FX_ONE / 256) dv = FX_ONE / 256;
      k = (int)fx_floor(fx_sqrt(seg_ratio(4 * sag, o->views[i].f, dv, FX_INT(16384))) +
                        FX_ONE - 1);
      if (k > n) n = k;
      k = (int)fx_floor(seg_ratio(len / 2, o->views[i].f, dv, FX_INT(SEG_PATCH_MAX)) + FX_ONE - 1);
      if (k > np) np = k;
    }
    if (nt > np) nt = np;
    if (nt > n) n = nt;
  }
  return n > SEG_PATCH_MAX ? SEG_PATCH_MAX : n < 1 ? 1 : n;
}

/* The triangles of the scene's patches, each cut at its largest edge's
** parts (at most cap). */
static unsigned long seg_patch_tris(const scn_scene *s, const seg_opts *o, int cap)
{
  unsigned long tot = 0;
  int i, k;
  for (i = 0; i < s->nprims; i++) {
    const scn_prim *p = &s->prims[i];
    const scn_vert *v = s->verts + p->v0;
    int lv = 1;
    if (p->kind != SCN_PATCH || p->nv < 3) continue;
    for (k = 0; k < p->nv && lv < cap; k++) {
      int n = seg_patch_edge(o, v[k].p, v[k].n, v[(k + 1) % p->nv].p, v[(k + 1) % p->nv].n);
      if (n > lv) lv = n;
    }
    if (lv > cap) lv = cap;
    tot += (unsigned long)(p->nv - 2) * (unsigned long)lv * (unsigned long)lv;
  }
  return tot;
}

/* Every primitive's segments (seg[2i], seg[2i+1]) and the patches' cap
** *lv, the adaptive ones cut by a quarter at a time while the curved
** primitives' and patches' triangles exceed o->maxtris. */
void seg_plan(const scn_scene *s, const seg_opts *o, int *seg, int *lv)
{
  int i, more = 1, np = 0;
  for (i = 0; i < s->nprims; i++) {
    seg_counts(s, o, i, &seg[2 * i], &seg[2 * i + 1]);
    np += s->prims[i].kind == SCN_PATCH;
  }
  *lv = SEG_PATCH_MAX;
  while (o->n < 3 && o->maxtris > 0 && more) {
    unsigned long tot = np ? seg_patch_tris(s, o, *lv) : 0;
    for (i = 0; i < s->nprims && tot <= (unsigned long)o->maxtris; i++)
      tot += 2UL * (unsigned long)seg[2 * i] * (unsigned long)seg[2 * i + 1];
    if (tot <= (unsigned long)o->maxtris) break;
    more = *lv > 1;
    *lv = *lv * 3 / 4 < 1 ? 1 : *lv * 3 / 4;
    for (i = 0; i < s->nprims; i++) {
      int u = seg[2 * i] * 3 / 4, v = seg[2 * i + 1] * 3 / 4;
      if (!seg[2 * i]) continue;
      if (u < 8) u = 8;
      if (v < 2) v = s->prims[i].kind == SCN_CONE ? 1 : 2;
      if (u != seg[2 * i] || v != seg[2 * i + 1]) more = 1;
      seg[2 * i] = u; seg[2 * i + 1] = v;
    }
  }
}
