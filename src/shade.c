/*
** shade.c -- the shading pass (see shade.h).
**
** Where the instructions went before blocks (paper.nff, 200x200, i386,
** callgrind): about 48 M of 131 M in shading, 1.1 K a shaded pixel:
** the direct light 500 (shd_lit about 220 of it, fx_sqrt 55, the
** divisions), the pixel's geometry 235 (tess_interp's normal 95), the
** gather 270 (zem_texel 65 of it, on pixels that mostly find nothing),
** the loop 130.  The lazily built shadow faces (5 M) are charged to the
** first shd_lit that needs them and stay.
**
** Blocks.  The corners of SHADE_BLK x SHADE_BLK blocks (x = 0, B, 2B, ..
** and the last column; the same in y) are shaded exactly, pixel by pixel.
** Inside a block the direct irradiance E (before albedo) is interpolated
** bilinearly from the corners' when
**   - all four corners show one primitive with one material, and no
**     highlight is drawn on it (a specular term interpolates badly); a
**     pixel inside that shows another primitive or material is shaded
**     exactly;
**   - with shadows, the shadow buffer proves one verdict for the whole
**     block (shadow_box): every texel under the block lets each of its
**     points pass shd_lit's test as lit, or every one puts each point in
**     shadow.  A shadow edge, or a thin shadow falling between lit
**     corners, leaves a texel that proves neither: the block is shaded
**     exactly there (and where the box would be over SHADE_BOXMAX texels:
**     its scan would cost more than the pixels' own tests);
**   - the exact light at the block's middle pixel is within 1 / SHADE_TOL
**     of the interpolation; the difference is then spread over the block
**     as a bump (bump), which takes out most of the interpolation's bias
**     (E = I cos / d^2 is convex or concave over a block: without it the
**     inside of every block was a little darker or brighter than its
**     corners, a faint grid in the difference against zref).  A block
**     whose middle is off more has its direct light found exactly at each
**     pixel, but without the shadow test (the verdict is proven: B_KNOWN).
** The gather (the maps' reflected light) stays per pixel, but a block
** skips it where no lookup of any point inside can find light (map_dark:
** the lit bits of the map blocks under the corners' texel box, widened by
** the filter).  On a flat surface the block's points lie in the corners'
** convex hull, and so do their texel coordinates and depths in the
** shadow faces and the maps: the proofs are exact there; on curved ones
** a margin of a texel and 1/256 of the depth covers the bulge.
*/
#include "shade.h"
#include "shd.h"
#include "pm.h"
#include "rcv.h"
#include "plat.h"

/* Chosen by measurement (bench/icount.sh, the direct error against zref
** on scenes/, 2026-12-18): SHADE_TOL 128 costs 0.3 M fewer instructions
** on paper and adds 0.004 points of direct error, 512 the reverse; a box
** of 576 texels at most was slower than 256, 144 too. */
#define SHADE_FALLOFF 4       /* s / d at most 1/4 (falloff_ok)          */
#define SHADE_BOXMAX 256      /* shadow-buffer texels a block may scan   */
#define SHADE_TOL 256         /* the middle within 1/256 of interpolated */

/* The eye ray dir through the centre of pixel (x, y) and its point P
** on the visible surface. */
FX_INL void pix_ray(const rnd_ctx *r, const v3 *col, const v3 *row, int x,
                    int y, v3 *dir, v3 *P)
{
  const rast_view *c = &r->cam;
  *dir = v3_add(row[y], col[x]);
  *P = v3_add(c->eye, v3_scale(*dir, fx_qinv(c->near,
                                               r->zq[(long)y * r->o.w + x])));
}

void shade_geom(const rnd_ctx *r, const v3 *col, const v3 *row, int x,
                int y, shade_pix *g, int want_v)
{
  long o = (long)y * r->o.w + x;
  v3 dir;
  pix_ray(r, col, row, x, y, &dir, &g->P);
  g->t = &r->mesh.tris[r->ztri[o]];
  tess_interp(&r->mesh, g->t, &g->P, 1, &g->n, 0);
  /* face the eye: the side is the triangle's, not the interpolated
  ** normal's, which near a silhouette can point a little away from the
  ** eye on a front face (flipping it there lit the pixel from behind:
  ** issue 14's black specks at the ball's edge) */
  if (v3_dot(g->t->n, dir) > 0) g->n = v3_neg(g->n);
  if (want_v) g->v = v3_unit(v3_neg(dir));
}

/* shade_direct's work: -1 when P faces away from the light (E zero), 0
** in shadow, 1 lit (E set).  Each channel is trunc(I cos / d^2) with one
** rounding (the 64-bit I cos over d^2), so E has every bit 16.16 gives
** it at any scene scale: cos / d^2 alone has few (d = 48 canonical units:
** 28 units of 2^-16). */
static int light_at(rnd_ctx *r, const scn_light *L, shd_cube *sc,
                    const v3 *P, int tri, const v3 *n, fx *E, v3 *lp,
                    fx *dp, fx *cp)
{
  v3 l = v3_sub(L->pos, *P);
  fx cosi = v3_dot(*n, l), d2, d, e;           /* |l| cos, sign first */
  int c;
  if (cosi <= 0) return -1;
  d2 = v3_dot(l, l);
  if (d2 <= 0) return -1;
  d = fx_sqrt(d2);
  cosi = fx_div(cosi, d);
  /* a cosine: at most 1, though rounding (or a d^2 that saturated, and
  ** was counted) can make the quotient larger; cosi * 16384 below needs
  ** it */
  if (cosi > FX_ONE) cosi = FX_ONE;
  if (sc) {
    r->st.shadow_tests++;
    if (!shd_lit(sc, P, cosi, tri, n, 0)) return 0;
  }
  if (lp) *lp = l;
  if (dp) *dp = d;
  if (cp) *cp = cosi;
  /* cos / d^2 in units of 2^-30 where it fits (d^2 >= 1; cos 2^14 <=
  ** 2^30), else 2^-16; a grey light's channels once */
  if (d2 >= FX_ONE) {
    e = fx_div(cosi * 16384, d2);
    E[0] = fx_mulshift(L->I[0], e, FX_Q_SHIFT);
    if (L->I[1] == L->I[0] && L->I[2] == L->I[0]) { E[1] = E[2] = E[0]; return 1; }
    for (c = 1; c < 3; c++) E[c] = fx_mulshift(L->I[c], e, FX_Q_SHIFT);
  } else {
    e = fx_div(cosi, d2);
    for (c = 0; c < 3; c++) E[c] = fx_mul(L->I[c], e);
  }
  return 1;
}

int shade_direct(rnd_ctx *r, const scn_light *L, shd_cube *sc, const v3 *P,
                 int tri, const v3 *n, fx *E, v3 *lp, fx *dp, fx *cp)
{
  return light_at(r, L, sc, P, tri, n, E, lp, dp, cp) > 0;
}

/* Does any map hold deposited light (so lookups can find some)? */
static int any_reflected(const rnd_ctx *r)
{
  int i;
  for (i = 0; i < r->mesh.nrefl; i++) if (r->maps[i].deposits) return 1;
  return 0;
}

void shade_gather(rnd_ctx *r, int tri, const v3 *P, fx *E)
{
  int i, n;
  const int *g = gat_maps(&r->gat, TESS_SURF(&r->mesh, &r->mesh.tris[tri]), &n);
  r->st.gather_points++;
  if (g) {                  /* the maps that hold light on tri's surface */
    r->st.gather_asked += (unsigned long)n;
    for (i = 0; i < n; i++)
      zem_irradiance(&r->maps[g[i]], &r->mesh, tri, P, r->o.q.filter, E);
    return;
  }
  for (i = 0; i < r->mesh.nrefl; i++)
    if (r->maps[i].deposits) {
      r->st.gather_asked++;
      zem_irradiance(&r->maps[i], &r->mesh, tri, P, r->o.q.filter, E);
    }
}

/* The reflected light of pixel (x, y), o its index (on its visible
** point P): the eye's buffer's (rcv.h) when it is kept, else the maps'. */
static void refl_at(rnd_ctx *r, int x, int y, long o, const v3 *P, fx *E)
{
  if (rcv_on(r->rcv)) rcv_irr(r->rcv, x, y, E);
  else shade_gather(r, r->ztri[o], P, E);
}

/* What one shade_pixels call shades with. */
typedef struct sh_run {
  rnd_ctx *r;
  const scn_light *L;
  shd_cube *sc;
  const v3 *col, *row;
  int hl, any, flat;
} sh_run;

/* A block corner: what its exact shading found. */
typedef struct sh_corner {
  int tri;              /* seen there, -1: nothing                     */
  int lit;              /* light_at: -1 facing away, 0 shadow, 1 lit   */
  int gath;             /* the gather found light                      */
  fx E[3];              /* direct irradiance (0 unless lit)            */
  v3 P;
  fx dl;                /* |L - P|, largest component                   */
  int f;                /* shadow face of P, -1: none                  */
  fx u, v;              /* its texel coordinates there                 */
  zb_i32 z;             /* its depth along the face axis               */
} sh_corner;

/* kd / pi E, to nearest: a pixel's direct radiance is a few hundred
** units of 2^-16 where the light is dim (scn.h: E at 'at' about 2^-2), so
** the floor cost it 0.1% on average, and zbem's direct light read 0.1 -
** 0.2% darker than zref's on every scene (2026-12-18).  For x >= 0,
** round(x / 2) = (floor(x) + 1) / 2: kdpi E from 2 kdpi E (kdpi, E >= 0;
** 2 kdpi <= 2 / pi, as kd <= 1, and the product is below E).  (E itself
** stays trunc: mirror pixels' light, mir.c, takes it too.) */
static void add_light(rnd_ctx *r, long o, int mi, const fx *E)
{
  const fx *k = r->kdpi + mi * 3;
  fx *p = r->rgb + o * 3, v;
  int c;
  if (k[1] == k[0] && k[2] == k[0] && E[1] == E[0] && E[2] == E[0]) {
    v = (fx)(((zb_u32)fx_mul(2 * k[0], E[0]) + 1) >> 1);   /* grey: once */
    for (c = 0; c < 3; c++) p[c] = fx_add(p[c], v);
    return;
  }
  for (c = 0; c < 3; c++) p[c] = fx_add(p[c], (fx)(((zb_u32)fx_mul(2 * k[c], E[c]) + 1) >> 1));
}

/* Reflected light: into rgb and, when kept apart (o.keep_refl), refl. */
static void add_refl(rnd_ctx *r, long o, int mi, const fx *E)
{
  int c;
  for (c = 0; c < 3; c++) {
    fx v = fx_mul(r->kdpi[mi * 3 + c], E[c]);
    r->rgb[o * 3 + c] = fx_add(r->rgb[o * 3 + c], v);
    if (r->refl) r->refl[o * 3 + c] = fx_add(r->refl[o * 3 + c], v);
  }
}

/* The Phong highlight ks I/d^2 cos^shine(r, v) at a lit pixel. */
static void highlight(rnd_ctx *r, const scn_light *L, const scn_mat *mt,
                      long o, const shade_pix *g, v3 l, fx d, fx cosi)
{
  v3 rr = v3_sub(v3_scale(g->n, 2 * cosi), v3_scale(l, fx_recip(d)));
  fx cr = v3_dot(rr, g->v), sp;
  int c;
  if (cr <= 0) return;
  sp = fx_mul(mt->ks, fx_powi(cr, fx_floor(mt->shine)));
  for (c = 0; c < 3; c++)
    r->rgb[o * 3 + c] = fx_add(r->rgb[o * 3 + c],
        fx_mul(sp, fx_div(L->I[c], fx_mul(d, d))));
}

/* Where P lies in the shadow buffer (k->f -1: on no face). */
static void shadow_at(const shd_cube *sc, sh_corner *k)
{
  v3 cam;
  k->f = rast_cube_dir(v3_sub(k->P, sc->pos), &cam);
  if (cam.z <= 0) { k->f = -1; return; }
  rast_cube_uv(&sc->face[k->f], cam, &k->u, &k->v);
  k->z = cam.z;
}

/* Pixel (x, y) shaded exactly; with k, what a block needs of it. */
/* skipg: no map gather (a block proved it finds nothing). */
static void shade_one(const sh_run *u, int x, int y, sh_corner *k, int skipg)
{
  rnd_ctx *r = u->r;
  long o = (long)y * r->o.w + x;
  shade_pix g;
  v3 l;
  fx d = 0, cosi = 0, E[3];
  const scn_mat *mt;
  int gath, mi, spec, lit = -1, kd;
  if (k) { k->tri = r->ztri[o]; k->lit = -1; k->gath = 0; k->f = -1;
           k->E[0] = k->E[1] = k->E[2] = 0; }
  if (r->ztri[o] < 0) return;
  mi = r->mesh.tris[r->ztri[o]].mat;
  mt = &r->s->mats[mi];
  kd = (mt->kd[0] | mt->kd[1] | mt->kd[2]) != 0;
  gath = u->any && kd && !skipg;
  spec = u->L && u->hl && mt->ks > 0 && mt->shine < SCN_NO_SHINE;
  if (!u->L && !gath) return;
  gath |= (u->flat && kd) << 1;
  /* the view direction only where a highlight can be */
  shade_geom(r, u->col, u->row, x, y, &g, spec);
  if (u->L) lit = light_at(r, u->L, u->sc, &g.P, r->ztri[o], &g.n, E, &l, &d, &cosi);
  if (lit > 0) {
    add_light(r, o, mi, E);
    if (spec) highlight(r, u->L, mt, o, &g, l, d, cosi);
  }
  if (k) {
    k->lit = lit; k->P = g.P;
    if (u->L) k->dl = v3_maxabs(v3_sub(u->L->pos, g.P));
    if (lit > 0) { k->E[0] = E[0]; k->E[1] = E[1]; k->E[2] = E[2]; }
    if (u->sc) shadow_at(u->sc, k);
  }
  if (!gath) return;
  E[0] = E[1] = E[2] = 0;
  if (gath & 2) pm_irr(r, &g.P, r->ztri[o], &g.n, E);      /* flat mirrors' light */
  if (gath & 1) refl_at(r, x, y, o, &g.P, E);
  if (!(E[0] | E[1] | E[2])) return;      /* most pixels: none */
  if (k) k->gath = 1;
  add_refl(r, o, mi, E);
}

/* ---- the proofs ---- */

enum { BOX_MIXED, BOX_CLEAR, BOX_DARK };

/* One shadow verdict for every point of the block whose corners are c
** (all on primitive prim)?  BOX_CLEAR: each point's 2 x 2 texels all pass
** shd_lit's test as lit (nothing nearer than the least bias lim_lo, or
** of P's primitive within the bias at normal incidence, which shd_lit's
** edge path counts lit: its bias only grows with the angle); BOX_DARK:
** all hold another primitive nearer than the largest bias lim_hi
** (shd_lit_edge's four-in-shadow verdict).  tri >= 0: every point of the
** block on prim is on triangle tri, whose own texels are lit at any depth
** (shd_lit: P's own triangle).  The texels of the corners'
** box and one more around, the depths from the nearest and farthest
** corner, widened by 1/256. */
static int shadow_box(const shd_cube *sc, sh_corner *const *c, int prim, int tri)
{
  const tess_mesh *m = sc->m;
  const unsigned short *dep, *ids;
  fx u0, u1, v0, v1;
  zb_i32 z0, z1;
  unsigned lo, hi1, hs;
  int f = c[0]->f, k, i, j, i0, i1, j0, j1, clear, own;
  if (f < 0 || !sc->depth[f] || !sc->ids_unique) return BOX_MIXED;
  u0 = u1 = c[0]->u; v0 = v1 = c[0]->v; z0 = z1 = c[0]->z;
  for (k = 1; k < 4; k++) {
    if (c[k]->f != f) return BOX_MIXED;
    if (c[k]->u < u0) u0 = c[k]->u;
    if (c[k]->u > u1) u1 = c[k]->u;
    if (c[k]->v < v0) v0 = c[k]->v;
    if (c[k]->v > v1) v1 = c[k]->v;
    if (c[k]->z < z0) z0 = c[k]->z;
    if (c[k]->z > z1) z1 = c[k]->z;
  }
  /* a margin of a texel unless the block is one flat triangle */
  i0 = (int)fx_floor(u0 - FX_HALF) - (tri < 0); i1 = (int)fx_floor(u1 - FX_HALF) + 1 + (tri < 0);
  j0 = (int)fx_floor(v0 - FX_HALF) - (tri < 0); j1 = (int)fx_floor(v1 - FX_HALF) + 1 + (tri < 0);
  if (i0 < 0 || j0 < 0 || i1 >= sc->n || j1 >= sc->n) return BOX_MIXED;
  /* a box so large that its scan costs more than the block's own tests */
  if ((long)(i1 - i0 + 1) * (j1 - j0 + 1) > SHADE_BOXMAX) return BOX_MIXED;
  z0 -= z0 >> 8; z1 += z1 >> 8;
  lo = shd_encode(fx_muldiv(sc->lim_lo, FX_Q_ONE, z1));
  hi1 = shd_encode(fx_muldiv(sc->lim_1, FX_Q_ONE, z1));    /* bias at 1/cos = 1 */
  hs = shd_encode(fx_muldiv(sc->lim_hi, FX_Q_ONE, z0));
  /* A texel is clear (lets the block's points pass as lit) when nothing
  ** is nearer (d <= lo), or it holds prim at tri itself or within hi1;
  ** dark when it holds something else beyond hs.  Clear: every texel
  ** clear; dark: every texel dark; the first texel tells which to prove
  ** (a clear one is never dark).  tri's own texels (most, on one flat
  ** triangle) need no look-up. */
  own = tri >= 0 && m->tris[tri].prim == prim ? tri : -1;  /* no id is -1 */
  dep = sc->depth[f] + (long)j0 * sc->n; ids = sc->tri[f] + (long)j0 * sc->n;
  clear = dep[i0] <= lo || (m->tris[ids[i0]].prim == prim && (ids[i0] == tri || dep[i0] <= hi1));
  for (j = j0; j <= j1; j++, dep += sc->n, ids += sc->n)
    for (i = i0; i <= i1; i++) {
      unsigned d = dep[i];
      if (clear) {
        if (d <= lo || ids[i] == own) continue;
        /* a texel's triangle is read only where it holds a depth */
        if (m->tris[ids[i]].prim != prim || (ids[i] != tri && d > hi1)) return BOX_MIXED;
      } else if (d <= lo || d <= hs || m->tris[ids[i]].prim == prim)
        return BOX_MIXED;
    }
  return clear ? BOX_CLEAR : BOX_DARK;
}

/* Can no lookup of map z at a point of the block (corners c, on
** surface prim: TESS_SURF, as prim_lit is kept) find light?  The corners on one face, the texels under
** the filter of each point of their box (and one more) all in map blocks
** that hold no light on prim (ZEM_PRIM_BIT). */
static int map_dark(const zem_map *z, sh_corner *const *c, int prim, int k)
{
  fx u[4], v[4], umin, umax, vmin, vmax;
  int f, q, i0, i1, j0, j1, nb, bi, bj;
  const zb_i32 *bl;
  if (prim < ZEM_PRIM_LIT && !(z->prim_lit[prim >> 3] & (1U << (prim & 7)))) return 1;
  f = zem_texel(z, c[0]->P, &u[0], &v[0]);
  for (q = 1; q < 4; q++)
    if (zem_texel(z, c[q]->P, &u[q], &v[q]) != f) return 0;
  if (!z->head[f]) return 1;
  if (k < 1) k = 1;
  if (k > 8) k = 8;
  umin = umax = u[0]; vmin = vmax = v[0];
  for (q = 1; q < 4; q++) {
    if (u[q] < umin) umin = u[q];
    if (u[q] > umax) umax = u[q];
    if (v[q] < vmin) vmin = v[q];
    if (v[q] > vmax) vmax = v[q];
  }
  i0 = (int)fx_floor(umin - FX_INT(k) + FX_HALF) - 1;
  j0 = (int)fx_floor(vmin - FX_INT(k) + FX_HALF) - 1;
  i1 = (int)fx_floor(umax + FX_INT(k) - FX_HALF) + 1;
  j1 = (int)fx_floor(vmax + FX_INT(k) - FX_HALF) + 1;
  if (i0 < 0 || j0 < 0 || i1 >= z->n || j1 >= z->n) return 0;
  nb = ZEM_NBLK(z->n);
  bl = z->bmax[f] + (long)nb * nb;
  for (bj = j0 >> ZEM_BLK_LOG2; bj <= j1 >> ZEM_BLK_LOG2; bj++)
    for (bi = i0 >> ZEM_BLK_LOG2; bi <= i1 >> ZEM_BLK_LOG2; bi++)
      if (bl[(long)bj * nb + bi] & ZEM_PRIM_BIT(prim)) return 0;
  return 1;
}

/* ---- the blocks ---- */

/* How a block shades the pixels inside that show its corners' surface. */
enum { B_EXACT,         /* each pixel exactly (shade_one)                */
       B_KNOWN,         /* its direct light exactly, but no shadow test:
                           the block's verdict is proven (b->lit)       */
       B_INTERP };      /* the corners' direct light interpolated       */

/* What a block shades inside. */
typedef struct sh_blk {
  int prim, mat;        /* the corners' surface, -1: none shared       */
  int mode;             /* B_*                                         */
  int lit;              /* B_KNOWN, B_INTERP: 0 every point unlit      */
  int gather;           /* the gather is needed inside                 */
  int geom;             /* ... with the normal (flat mirrors' light)   */
} sh_blk;

/* Is the light far enough for the block to interpolate its falloff?  On
** a plane, |E''| <= 18 I / d^4 along any line (E = I n.l / d^3), so the
** bilinear error is at most about 2.25 (s / d)^2 I / d^2 over a block of
** size s: s / d at most 1 / SHADE_FALLOFF (largest components) rules
** out only a light right at the surface; the centre's check (centre_ok)
** decides. */
static int falloff_ok(sh_corner *const *c)
{
  fx s = v3_maxabs(v3_sub(c[0]->P, c[3]->P)), s2 = v3_maxabs(v3_sub(c[1]->P, c[2]->P));
  fx d = c[0]->dl;
  int k;
  if (s2 > s) s = s2;
  for (k = 1; k < 4; k++) if (c[k]->dl < d) d = c[k]->dl;
  return s <= d / SHADE_FALLOFF;
}

/* Does any map's gather need doing inside the block (corners c on
** primitive prim)? */
static int gather_needed(const rnd_ctx *r, sh_corner *const *c, int prim)
{
  int k, i;
  for (k = 0; k < 4; k++) if (c[k]->gath) return 1;
  for (i = 0; i < r->mesh.nrefl; i++)
    if (r->maps[i].deposits && !map_dark(&r->maps[i], c, prim, r->o.q.filter))
      return 1;
  return 0;
}

/* The one triangle every pixel of [x0, xe) x [y0, ye) on primitive prim
** shows, -1: several. */
static int one_tri(const rnd_ctx *r, int prim, int x0, int xe, int y0, int ye)
{
  int x, y, t, one = -1;
  for (y = y0; y < ye; y++)
    for (x = x0; x < xe; x++) {
      t = r->ztri[(long)y * r->o.w + x];
      if (t < 0 || r->mesh.tris[t].prim != prim) continue;
      if (one < 0) one = t;
      else if (t != one) return -1;
    }
  return one;
}

static void classify(const sh_run *u, sh_corner *const *c, sh_blk *b, int x0, int xe,
                     int y0, int ye)
{
  rnd_ctx *r = u->r;
  const tess_tri *t;
  const scn_mat *mt;
  int k, i, kd;
  b->prim = b->mat = -1; b->mode = B_EXACT; b->lit = 1; b->gather = 1; b->geom = 0;
  for (k = 0; k < 4; k++) if (c[k]->tri < 0) return;
  t = &r->mesh.tris[c[0]->tri];
  for (k = 1; k < 4; k++)
    if (r->mesh.tris[c[k]->tri].prim != t->prim || r->mesh.tris[c[k]->tri].mat != t->mat)
      return;
  b->prim = t->prim; b->mat = t->mat;
  mt = &r->s->mats[t->mat];
  kd = (mt->kd[0] | mt->kd[1] | mt->kd[2]) != 0;
  b->gather = u->any && kd && (rcv_on(r->rcv) ? rcv_block(r->rcv, x0, xe, y0, ye)
                                            : gather_needed(r, c, TESS_SURF(&r->mesh, t)));
  b->geom = u->flat && kd;
  if (u->hl && mt->ks > 0 && mt->shine < SCN_NO_SHINE) return;
  if (u->sc) {
    k = shadow_box(u->sc, c, b->prim, one_tri(r, b->prim, x0, xe, y0, ye));
    if (k == BOX_MIXED) return;
    /* the corners must agree with the proof */
    for (i = 0; i < 4; i++)
      if (c[i]->lit == (k == BOX_DARK)) return;
    b->lit = k == BOX_CLEAR;
  }
  b->mode = b->lit && !falloff_ok(c) ? B_KNOWN : B_INTERP;
}

/* a + (b - a) t / s, t in [0, s], exactly a at 0 and b at s (a, b >= 0). */
static fx sh_lerp(fx a, fx b, int t, int s)
{
  fx d;
  if (t == 0) return a;
  if (t == s) return b;
  if (b >= a) { d = b - a; return a + (d / s) * t + (d % s) * t / s; }
  d = a - b;
  return a - ((d / s) * t + (d % s) * t / s);
}

/* Pixel (x, y) inside a block of mode B_KNOWN or B_INTERP, showing its
** surface: the direct light (Ex: interpolated from the corners or
** already found; NULL: exact without the shadow test), and the gather
** where it is needed. */
static void shade_inside(const sh_run *u, const sh_blk *b, int x, int y,
                         const fx *Ex)
{
  rnd_ctx *r = u->r;
  long o = (long)y * r->o.w + x;
  fx E[3];
  int have = 0;
  shade_pix g;
  if (!Ex || b->geom) {
    shade_geom(r, u->col, u->row, x, y, &g, 0);
    have = 1;
  }
  if (b->lit) {
    if (Ex) { E[0] = Ex[0]; E[1] = Ex[1]; E[2] = Ex[2]; }
    else if (light_at(r, u->L, 0, &g.P, r->ztri[o], &g.n, E, 0, 0, 0) < 0)
      E[0] = E[1] = E[2] = 0;
    if (E[0] | E[1] | E[2]) add_light(r, o, b->mat, E);
  }
  if (b->gather || b->geom) {
    v3 dir;
    if (!have) pix_ray(r, u->col, u->row, x, y, &dir, &g.P);
    E[0] = E[1] = E[2] = 0;
    if (b->geom) pm_irr(r, &g.P, r->ztri[o], &g.n, E);
    if (b->gather) refl_at(r, x, y, o, &g.P, E);
    if (E[0] | E[1] | E[2]) add_refl(r, o, b->mat, E);
  }
}

/* B_INTERP: the exact direct light at the block's middle pixel (cx, cy)
** against the interpolation's; where they differ by more than 1 /
** SHADE_TOL, the block is B_KNOWN, else Dc is the difference (bump).  0: the middle pixel is not of the
** block's surface (the block is then B_EXACT). */
static int centre_ok(const sh_run *u, sh_corner *const *c, sh_blk *b, int cx, int cy,
                     int dx, int sx, int dy, int sy, fx *Ec, fx *Dc)
{
  rnd_ctx *r = u->r;
  int t = r->ztri[(long)cy * r->o.w + cx], ch;
  shade_pix g;
  if (t < 0 || r->mesh.tris[t].prim != b->prim || r->mesh.tris[t].mat != b->mat) {
    b->mode = B_EXACT;
    return 0;
  }
  shade_geom(r, u->col, u->row, cx, cy, &g, 0);
  if (light_at(r, u->L, 0, &g.P, t, &g.n, Ec, 0, 0, 0) < 0) Ec[0] = Ec[1] = Ec[2] = 0;
  for (ch = 0; ch < 3; ch++) {
    fx e = sh_lerp(sh_lerp(c[0]->E[ch], c[1]->E[ch], dx, sx),
                sh_lerp(c[2]->E[ch], c[3]->E[ch], dx, sx), dy, sy);
    fx d = e > Ec[ch] ? e - Ec[ch] : Ec[ch] - e;
    if (d > Ec[ch] / SHADE_TOL) { b->mode = B_KNOWN; break; }
    Dc[ch] = Ec[ch] - e;
  }
  return 1;
}

/* The middle's correction D spread over the block: bilinear
** interpolation of a smooth E errs by about a x(1 - x) + b y(1 - y)
** (x, y in [0, 1] across the block); with a = b, D times 2 (x(1 - x) +
** y(1 - y)): all of D at the middle, none at the corners, half at the
** edges' middles, where the neighbouring block adds about the same.
** |D| <= E / SHADE_TOL < 2^23 and 2 a <= 2^8 (blocks of 4), so the
** products stay below 2^31. */
static fx bump(fx D, int dx, int sx, int dy, int sy)
{
  long a = (long)dx * (sx - dx) * sy * sy + (long)dy * (sy - dy) * sx * sx;
  long q = (long)sx * sx * sy * sy;
  if (!q) return 0;
  if (D >= 0) return (fx)(2 * a * D / q);
  return -(fx)(2 * a * -D / q);
}

/* The pixels [x0, xe) x [y0, ye) of the block whose corners c are at x0,
** x1 (xe - 1 or xe) and y0, y1; the corners themselves are shaded. */
static void shade_block(const sh_run *u, sh_corner *const *c, int x0, int x1,
                        int xe, int y0, int y1, int ye)
{
  rnd_ctx *r = u->r;
  sh_blk b;
  fx Ec[3], Dc[3], El[3], Er[3], E[3];
  int x, y, ch, sx = x1 - x0, sy = y1 - y0, cx = x0 + sx / 2, cy = y0 + sy / 2;
  int mid = 0, nch;     /* mid: the middle pixel's exact light is Ec */
  classify(u, c, &b, x0, xe, y0, ye);
  if (b.mode == B_INTERP && b.lit && (cx != x0 || cy != y0))
    mid = centre_ok(u, c, &b, cx, cy, cx - x0, sx, cy - y0, sy, Ec, Dc);
  /* a grey light's corners: one channel interpolated */
  nch = 3;
  for (ch = 0; ch < 4; ch++)
    if (c[ch]->E[1] != c[ch]->E[0] || c[ch]->E[2] != c[ch]->E[0]) break;
  if (ch == 4) nch = 1;
  for (y = y0; y < ye; y++) {
    int dy = y - y0;
    if (b.mode == B_INTERP)
      for (ch = 0; ch < nch; ch++) {
        El[ch] = sh_lerp(c[0]->E[ch], c[2]->E[ch], dy, sy);
        Er[ch] = sh_lerp(c[1]->E[ch], c[3]->E[ch], dy, sy);
      }
    for (x = x0; x < xe; x++) {
      int dx = x - x0, t = r->ztri[(long)y * r->o.w + x];
      if ((dx == 0 || dx == sx) && (dy == 0 || dy == sy)) continue;
      if (t < 0) continue;
      if (r->mesh.tris[t].prim != b.prim || r->mesh.tris[t].mat != b.mat)
        shade_one(u, x, y, 0, 0);
      else if (b.mode == B_EXACT) shade_one(u, x, y, 0, !b.gather);
      else if (b.mode == B_KNOWN) shade_inside(u, &b, x, y, mid && x == cx && y == cy ? Ec : 0);
      else if (mid && x == cx && y == cy) shade_inside(u, &b, x, y, Ec);
      else {
        for (ch = 0; ch < nch; ch++) {
          E[ch] = sh_lerp(El[ch], Er[ch], dx, sx);
          if (mid) {
            E[ch] = fx_add(E[ch], bump(Dc[ch], dx, sx, dy, sy));
            if (E[ch] < 0) E[ch] = 0;
          }
        }
        if (nch == 1) E[1] = E[2] = E[0];
        shade_inside(u, &b, x, y, E);
      }
    }
  }
}

/* The corners of row y: x = 0, B, 2B, .. and the last column (nk + 1). */
static void corner_row(const sh_run *u, int y, sh_corner *k, int nk)
{
  int i;
  for (i = 0; i <= nk; i++)
    shade_one(u, i == nk ? u->r->o.w - 1 : i * SHADE_BLK, y, &k[i], 0);
}

/* The preview every eighth of the rows and the progress line, before
** rows [y0, ye) are shaded. */
static void band_start(rnd_ctx *r, const scn_light *L, int y0, int ye)
{
  int y, step = (r->o.h + 7) / 8;
  for (y = y0; y < ye; y++)
    if (y > 0 && y % step == 0) { rnd_preview(r); break; }
  if (L && r->o.progress) rnd_progress(r, 3, y0, r->o.h);
}

int shade_pixels(rnd_ctx *r, const scn_light *L, shd_cube *sc, int refl,
                 const v3 *col, const v3 *row)
{
  sh_run u;
  sh_corner *top, *bot, *sw, *c[4];
  int w = r->o.w, h = r->o.h, B = SHADE_BLK, x, y, bx, by;
  int nx = (w - 1 + B - 1) / B, ny = (h - 1 + B - 1) / B;
  u.r = r; u.L = L; u.sc = sc; u.col = col; u.row = row;
  u.hl = (r->o.effects & SCN_FX_HIGHLIGHTS) != 0;
  u.any = refl && any_reflected(r);
  u.flat = L && r->pm && r->pm->any_on;
  if (!L || !r->o.q.shade || w < 2 || h < 2) {
    for (y = 0; y < h; y++) {
      band_start(r, L, y, y + 1);
      for (x = 0; x < w; x++) shade_one(&u, x, y, 0, 0);
    }
    return 1;
  }
  top = (sh_corner *)plat_alloc(2 * (unsigned long)(nx + 1) * sizeof(sh_corner));
  if (!top) return 0;
  bot = top + nx + 1;
  corner_row(&u, 0, top, nx);
  for (by = 0; by < ny; by++) {
    int y0 = by * B, y1 = by == ny - 1 ? h - 1 : y0 + B;
    band_start(r, L, y0, by == ny - 1 ? h : y0 + B);
    corner_row(&u, y1, bot, nx);
    for (bx = 0; bx < nx; bx++) {
      int x0 = bx * B;
      c[0] = &top[bx]; c[1] = &top[bx + 1]; c[2] = &bot[bx]; c[3] = &bot[bx + 1];
      shade_block(&u, c, x0, bx == nx - 1 ? w - 1 : x0 + B, bx == nx - 1 ? w : x0 + B,
                  y0, y1, by == ny - 1 ? h : y0 + B);
    }
    sw = top; top = bot; bot = sw;
  }
  plat_free(top < bot ? top : bot);
  return 1;
}
