/*
** tess.c -- tessellation (see tess.h).  Curved primitives get analytic
** positions, normals and shape operators at each vertex; polygons are
** triangulated by ear clipping (SPD gears have 144-vertex concave faces;
** tess_ears keeps 100,000 vertices fast);
** pp meshes get a shape operator estimated from their vertex normals, and
** curved ones are cut into parts on the surface their normals describe
** (pch.h).
*/
#include <string.h>
#include "tess.h"
#include "srf.h"
#include "cube.h"
#include "pch.h"
#include "plat.h"

#define ANG_PI 32768UL               /* binary angle of half a turn */

typedef struct tess_build_state {
  tess_mesh *m;
  int capv, capt;
  int mat, prim;        /* refine_patch's triangle */
} tb;

static int grow(void **p, int *cap, int need, unsigned long size)
{
  void *q;
  int ncap;
  if (need <= *cap) return 1;
  ncap = *cap ? *cap : 64;
  while (ncap < need) ncap *= 2;
  /* a jump (a polygon of many vertices, reserved at once): no slack */
  if (need > 2 * *cap && need > 64) ncap = need;
  q = plat_alloc((unsigned long)ncap * size);
  if (!q) return 0;
  if (*cap) memcpy(q, *p, (size_t)*cap * size);
  plat_free(*p);
  *p = q;
  *cap = ncap;
  return 1;
}

/* *p (cap elements) cut to its n elements. */
static int fit(void **p, int *cap, int n, unsigned long size)
{
  void *q;
  if (n <= 0 || n >= *cap) return 1;
  q = plat_alloc((unsigned long)n * size);
  if (!q) return 0;
  memcpy(q, *p, (size_t)n * size);
  plat_free(*p);
  *p = q;
  *cap = n;
  return 1;
}

/* A shape-operator entry capped at +-TESS_KMAX without counting: a
** radius of curvature below 2^-9 canonical units (128 steps of 16.16) is
** far below a pixel and a texel, and the light pass needs only "very
** curved" there.  With every vertex entry within the cap, tess_interp's
** sums and the light pass's products of them fit (tess_interp). */
#define TESS_KMAX FX_INT(512)
static fx kcap(fx k)
{
  return k > TESS_KMAX ? TESS_KMAX : k < -TESS_KMAX ? -TESS_KMAX : k;
}

static int add_vert(tb *b, v3 p, v3 n, const fx *k)
{
  tess_mesh *m = b->m;
  tess_vert *v;
  int i;
  if (!grow((void **)&m->verts, &b->capv, m->nverts + 1, sizeof(tess_vert)))
    return -1;
  v = &m->verts[m->nverts];
  v->p = p;
  v->n = n;
  for (i = 0; i < 6; i++) v->k[i] = k ? kcap(k[i]) : 0;
  return m->nverts++;
}

/* K = k1 e1 e1^T + k2 e2 e2^T in TK_* order.  A curvature may be as
** large as 16.16 holds (a dish of focal length 2^-16: k = 32768): the
** sums saturate and count. */
static void tensor2(fx *k, fx k1, v3 e1, fx k2, v3 e2)
{
  k[TK_XX] = fx_add(fx_mul(k1, fx_mul(e1.x, e1.x)), fx_mul(k2, fx_mul(e2.x, e2.x)));
  k[TK_YY] = fx_add(fx_mul(k1, fx_mul(e1.y, e1.y)), fx_mul(k2, fx_mul(e2.y, e2.y)));
  k[TK_ZZ] = fx_add(fx_mul(k1, fx_mul(e1.z, e1.z)), fx_mul(k2, fx_mul(e2.z, e2.z)));
  k[TK_XY] = fx_add(fx_mul(k1, fx_mul(e1.x, e1.y)), fx_mul(k2, fx_mul(e2.x, e2.y)));
  k[TK_XZ] = fx_add(fx_mul(k1, fx_mul(e1.x, e1.z)), fx_mul(k2, fx_mul(e2.x, e2.z)));
  k[TK_YZ] = fx_add(fx_mul(k1, fx_mul(e1.y, e1.z)), fx_mul(k2, fx_mul(e2.y, e2.z)));
}

/* Two unit vectors completing unit a to a right-handed frame. */
static void frame(v3 a, v3 *e1, v3 *e2)
{
  *e1 = v3_perp(a);
  *e2 = v3_cross(a, *e1);
}

/* Triangle setup: facet normal on the side of the vertex normals, plane,
** barycentric gradients.  Edges are scaled by a power of two into [4, 8)
** first, so that small triangles keep their precision.  Returns 0 when
** the triangle has no area (it is then dropped). */
static int tri_setup(tess_mesh *m, tess_tri *t)
{
  v3 p0 = m->verts[t->v[0]].p, e1, e2, c, n, vn;
  fx mx, a2, l1, l2, l3, emax;
  int s = 0;
  e1 = v3_sub(m->verts[t->v[1]].p, p0);
  e2 = v3_sub(m->verts[t->v[2]].p, p0);
  mx = v3_maxabs(e1);
  if (v3_maxabs(e2) > mx) mx = v3_maxabs(e2);
  if (mx == 0) return 0;
  /* edges scaled by 2^s into [4, 8) units: their cross product keeps its
  ** bits for tiny triangles and cannot overflow for huge ones */
  while (mx < FX_INT(4)) { mx <<= 1; s++; }
  while (mx >= FX_INT(8)) { mx = fx_sar(mx, 1); s--; }
  if (s > 0) {
    zb_i32 k2 = (zb_i32)1 << s;                       /* |e| 2^s < 8: no wrap */
    e1 = v3_make(e1.x * k2, e1.y * k2, e1.z * k2);
    e2 = v3_make(e2.x * k2, e2.y * k2, e2.z * k2);
  } else if (s < 0) {
    e1 = v3_make(fx_sar(e1.x, -s), fx_sar(e1.y, -s), fx_sar(e1.z, -s));
    e2 = v3_make(fx_sar(e2.x, -s), fx_sar(e2.y, -s), fx_sar(e2.z, -s));
  }
  c = v3_cross(e1, e2);
  if (v3_maxabs(c) == 0) return 0;
  n = v3_unit(c);
  vn = v3_add(v3_add(m->verts[t->v[0]].n, m->verts[t->v[1]].n),
              m->verts[t->v[2]].n);
  if (v3_dot(n, vn) < 0) n = v3_neg(n);
  a2 = v3_dot(c, n);                          /* twice the area, scaled */
  l1 = v3_len(e1); l2 = v3_len(e2); l3 = v3_len(v3_sub(e2, e1));
  emax = l1 > l2 ? l1 : l2;
  if (l3 > emax) emax = l3;
  t->n = n;
  t->d = v3_dot(n, p0);
  t->flags &= ~(TT_SLIVER | TT_FLAT);
  {
    const tess_vert *a = &m->verts[t->v[0]], *b = &m->verts[t->v[1]];
    const tess_vert *c3 = &m->verts[t->v[2]];
    int i, flat = a->n.x == b->n.x && a->n.y == b->n.y && a->n.z == b->n.z &&
                  a->n.x == c3->n.x && a->n.y == c3->n.y && a->n.z == c3->n.z;
    for (i = 0; i < 6 && flat; i++)
      if (a->k[i] || b->k[i] || c3->k[i]) flat = 0;
    if (flat) t->flags |= TT_FLAT;
  }
  if (fx_abs(a2) < fx_mul(emax, emax) / 512 || a2 == 0 || s > 14) {
    /* smallest angle < ~0.1 deg, or edges below 2^-12 units (sub-pixel at
    ** any view; their gradients would not fit): flat attributes */
    t->flags |= TT_SLIVER;
    t->g1 = t->g2 = v3_make(0, 0, 0);
    return 1;
  }
  t->g1 = v3_scale(v3_cross(e2, n), fx_recip(a2));
  t->g2 = v3_scale(v3_cross(n, e1), fx_recip(a2));
  if (s > 0) {
    t->g1 = v3_scale(t->g1, FX_INT(1) << s);
    t->g2 = v3_scale(t->g2, FX_INT(1) << s);
  } else if (s < 0) {
    t->g1 = v3_make(fx_sar(t->g1.x, -s), fx_sar(t->g1.y, -s), fx_sar(t->g1.z, -s));
    t->g2 = v3_make(fx_sar(t->g2.x, -s), fx_sar(t->g2.y, -s), fx_sar(t->g2.z, -s));
  }
  return 1;
}

static int add_tri(tb *b, int a, int c, int d, int mat, int prim, int flags)
{
  tess_mesh *m = b->m;
  tess_tri *t;
  if (a < 0 || c < 0 || d < 0) return 0;
  if (!grow((void **)&m->tris, &b->capt, m->ntris + 1, sizeof(tess_tri)))
    return 0;
  t = &m->tris[m->ntris];
  t->v[0] = a; t->v[1] = c; t->v[2] = d;
  t->mat = mat;
  t->prim = prim;
  t->refl = -1;
  t->flags = flags;
  if (!tri_setup(m, t)) { m->ndropped++; return 1; }
  m->ntris++;
  return 1;
}

/* A grid of (rows+1) x cols vertices, wrapping around in the column
** direction; quads split into two triangles.  Triangles with two
** coincident vertices (poles, apexes) are skipped by tri_setup. */
static int grid(tb *b, int base, int rows, int cols, int mat, int prim, int fl)
{
  int i, j;
  for (j = 0; j < rows; j++)
    for (i = 0; i < cols; i++) {
      int i1 = (i + 1) % cols;
      int a = base + j * cols + i, c = base + j * cols + i1;
      int d = base + (j + 1) * cols + i, e = base + (j + 1) * cols + i1;
      if (!add_tri(b, a, c, e, mat, prim, fl)) return 0;
      if (!add_tri(b, a, e, d, mat, prim, fl)) return 0;
    }
  return 1;
}

static zb_u32 seg_ang(int i, int n)
{
  return (zb_u32)(((unsigned long)i * 65536UL) / (unsigned long)n);
}

/* Sphere: latitude rings x n longitudes.  Outside (r > 0): normal out,
** convex, k = -1/r.  Inside (r < 0): normal in, concave, k = +1/|r|. */
static int tess_sphere(tb *b, const scn_prim *p, int n, int rows, int prim)
{
  int i, j, base = b->m->nverts;
  fx r = fx_abs(p->ra), k;
  int inside = p->ra < 0;
  if (r == 0) return 1;
  k = inside ? fx_recip(r) : -fx_recip(r);
  for (j = 0; j <= rows; j++) {
    zb_u32 th = (zb_u32)(((unsigned long)j * ANG_PI) / (unsigned long)rows);
    fx st = fx_sin(th), ct = fx_cos(th);
    for (i = 0; i < n; i++) {
      zb_u32 ph = seg_ang(i, n);
      v3 u = v3_make(fx_mul(st, fx_cos(ph)), fx_mul(st, fx_sin(ph)), ct);
      v3 e1 = v3_make(-fx_sin(ph), fx_cos(ph), 0);
      v3 e2 = v3_cross(u, e1), nn;
      fx kk[6];
      u = v3_unit(u);
      nn = u;
      if (inside) nn = v3_neg(u);
      if (j == 0 || j == rows) { e1 = v3_make(FX_ONE, 0, 0); e2 = v3_make(0, FX_ONE, 0); }
      tensor2(kk, k, e1, k, e2);
      if (add_vert(b, v3_add(p->a, v3_scale(u, r)), nn, kk) < 0) return 0;
    }
  }
  /* one-sided both ways, as zref and NFF: the camera sees only the
  ** normal side, so a slightly back-facing facet at the silhouette (its
  ** plane rounded, its depth a tie with the front facet's) cannot win
  ** a pixel and be shaded as the back */
  return grid(b, base, rows, n, p->mat, prim, TT_CULL);
}

/* Cone or cylinder from base a (radius ra) to apex b (radius rb), one
** band of quads (the surface is ruled).  Around the axis the normal
** curvature is cos(slope)/rho (negative seen from outside), along the
** generator 0.  As NFF says, objects are one-sided: the outside is seen
** (and reflects), or with both radii negative only the inside. */
static int tess_cone(tb *b, const scn_prim *p, int n, int prim)
{
  v3 ax = v3_sub(p->b, p->a), u, e1, e2;
  fx len = v3_len(ax), r0 = fx_abs(p->ra), r1 = fx_abs(p->rb), dr, hyp, ca;
  int inside, i, j, base;
  inside = p->ra < 0 && p->rb < 0;
  base = b->m->nverts;
  if (len == 0 || (r0 == 0 && r1 == 0)) return 1;
  u = v3_unit(ax);
  frame(u, &e1, &e2);
  dr = r1 - r0;
  hyp = v3_len(v3_make(len, dr, 0));
  ca = fx_div(len, hyp);                       /* cos of the slope */
  for (j = 0; j <= 1; j++) {
    fx r = j ? r1 : r0, k;
    v3 c;
    c = p->a;                 /* (no ?: on structs: tcc mishandles it) */
    if (j) c = p->b;
    /* at an apex (r -> 0) the curvature is unbounded: radius at least
    ** 1/256 unit, curvature at most 256 (the light pass caps its use) */
    k = fx_div(ca, r < FX_ONE / 256 ? FX_ONE / 256 : r);
    if (!inside) k = -k;
    for (i = 0; i < n; i++) {
      zb_u32 ph = seg_ang(i, n);
      v3 radial = v3_add(v3_scale(e1, fx_cos(ph)), v3_scale(e2, fx_sin(ph)));
      v3 around = v3_sub(v3_scale(e2, fx_cos(ph)), v3_scale(e1, fx_sin(ph)));
      v3 nn = v3_unit(v3_sub(radial, v3_scale(u, fx_div(dr, len))));
      fx kk[6];
      if (inside) nn = v3_neg(nn);
      tensor2(kk, k, around, 0, around);
      if (add_vert(b, v3_add(c, v3_scale(radial, r)), nn, kk) < 0) return 0;
    }
  }
  return grid(b, base, 1, n, p->mat, prim, TT_CULL);   /* one-sided, as NFF */
}

/* Paraboloid dish: z = rho^2/(4f) along the axis, normal into the bowl;
** meridional curvature (1/2f)/(1+u^2)^(3/2), circumferential
** (1/2f)/(1+u^2)^(1/2), u = rho/(2f) (doc/DESIGN.txt section 4).  Rows
** are equal steps of the normal's tilt atan(u) (seg_dish_tilt), so that
** each turns the normal by the same angle. */
static int tess_dish(tb *b, const scn_prim *p, int n, int rows, int prim)
{
  int i, j, base = b->m->nverts;
  fx f = p->ra, rim = p->rb, k0 = fx_div(FX_HALF, p->ra);
  zb_u32 al = seg_dish_tilt(p);
  v3 e1, e2;
  frame(p->b, &e1, &e2);
  for (j = 0; j <= rows; j++) {
    /* f and rim are lengths of the canonical box (<= 32: 4 f fits); the
    ** slope u = rho / 2f is unbounded (f -> 0: it saturates and counts) */
    zb_u32 be = (zb_u32)(((unsigned long)al * (unsigned long)j) / (unsigned long)rows);
    fx rho = j == rows ? rim : fx_muldiv(2 * f, fx_sin(be), fx_cos(be)), u, q, sq, km, kc, h;
    if (rho > rim) rho = rim;     /* be <= al: over rim only by rounding */
    u = fx_div(rho, 2 * f);
    h = fx_div(fx_mul(rho, rho), 4 * f);
    if (u < FX_INT(181)) {                /* 1 + u^2 < 32768 */
      q = FX_ONE + fx_mul(u, u);
      sq = fx_sqrt(q);
      km = fx_div(k0, fx_mul(q, sq));
      kc = fx_div(k0, sq);
    } else {
      /* a rim steeper than 89.7 degrees: sqrt(1 + u^2) = u sqrt(1 + 1/u^2),
      ** and km = kc / (1 + u^2) divided twice, so nothing overflows */
      fx w = fx_recip(u);
      sq = fx_mul(u, fx_sqrt(FX_ONE + fx_mul(w, w)));
      kc = fx_div(k0, sq);
      km = fx_div(fx_div(kc, sq), sq);
    }
    for (i = 0; i < n; i++) {
      zb_u32 ph = seg_ang(i, n);
      v3 radial = v3_add(v3_scale(e1, fx_cos(ph)), v3_scale(e2, fx_sin(ph)));
      v3 around = v3_sub(v3_scale(e2, fx_cos(ph)), v3_scale(e1, fx_sin(ph)));
      v3 nn = v3_unit(v3_sub(p->b, v3_scale(radial, u)));
      v3 em = v3_unit(v3_add(radial, v3_scale(p->b, u)));
      v3 pos = v3_add(p->a, v3_add(v3_scale(p->b, h), v3_scale(radial, rho)));
      fx kk[6];
      if (j == 0) { em = e1; around = e2; }
      tensor2(kk, km, em, kc, around);
      if (add_vert(b, pos, nn, kk) < 0) return 0;
    }
  }
  return grid(b, base, rows, n, p->mat, prim, 0);
}

/* Spherical cap through vertex a, centre a + R*axis, rim radius rb.  The
** face towards +axis reflects: concave (k = 1/|R|) for R > 0, convex
** (k = -1/|R|) for R < 0.  Rows are equal steps of the angle from the
** axis (seg_cap_tilt). */
static int tess_cap(tb *b, const scn_prim *p, int n, int rows, int prim)
{
  int i, j, base = b->m->nverts;
  zb_u32 al = seg_cap_tilt(p);
  fx R = fx_abs(p->ra), rim = p->rb, k;
  int concave = p->ra > 0;
  v3 e1, e2, c = v3_add(p->a, v3_scale(p->b, p->ra));
  if (R == 0) return 1;
  if (rim > R) rim = R;
  k = concave ? fx_recip(R) : -fx_recip(R);
  frame(p->b, &e1, &e2);
  for (j = 0; j <= rows; j++) {
    zb_u32 be = (zb_u32)(((unsigned long)al * (unsigned long)j) / (unsigned long)rows);
    fx rho = j == rows ? rim : fx_mul(R, fx_sin(be)), h;
    if (rho > rim) rho = rim;     /* be <= al: over rim only by rounding */
    h = R - fx_sqrt(fx_mul(R, R) - fx_mul(rho, rho));
    for (i = 0; i < n; i++) {
      zb_u32 ph = seg_ang(i, n);
      v3 radial = v3_add(v3_scale(e1, fx_cos(ph)), v3_scale(e2, fx_sin(ph)));
      v3 pos = v3_add(p->a, v3_add(v3_scale(p->b, concave ? h : -h),
                                   v3_scale(radial, rho)));
      v3 nn = v3_sub(pos, c), t1, t2;
      fx kk[6];
      if (concave) nn = v3_neg(nn);
      nn = v3_unit(nn);
      frame(nn, &t1, &t2);
      tensor2(kk, k, t1, k, t2);
      if (add_vert(b, pos, nn, kk) < 0) return 0;
    }
  }
  return grid(b, base, rows, n, p->mat, prim, 0);
}

/* Newell normal of a polygon (unnormalised, scaled to stay in range). */
static v3 newell(const scn_vert *v, int nv)
{
  v3 s = v3_make(0, 0, 0);
  int i;
  for (i = 0; i < nv; i++) {
    v3 a = v[i].p, c = v[(i + 1) % nv].p;
    s.x = fx_add(s.x, fx_sar(fx_mul(a.y - c.y, a.z + c.z), 3));
    s.y = fx_add(s.y, fx_sar(fx_mul(a.z - c.z, a.x + c.x), 3));
    s.z = fx_add(s.z, fx_sar(fx_mul(a.x - c.x, a.y + c.y), 3));
  }
  return s;
}

/* ---- Polygon triangulation: ear clipping (tess_ears) ----
** The rule: while more than 3 vertices remain, clip the first ear in
** vertex order (v, its neighbours p and n: strictly convex, and no other
** remaining vertex in the closed triangle p v n); when none is left
** (self-intersecting input), fan the rest from the first vertex.
** Scanning for that ear and testing it against every vertex is quadratic
** (100,000 vertices: 30 s); the same triangles come out of
**   - an ear flag per vertex kept current, in an OR tree for "the first
**     ear" in O(log n).  Clipping v changes only the flags of its two
**     neighbours and of the vertices v had blocked: each blocked vertex
**     keeps the vertex found in its triangle (its witness), in a list per
**     witness, and is tested again when its witness is clipped;
**   - a grid of the vertices (about 8 cells a vertex) under a pyramid of
**     counts of the vertices left (each level halves the grid): a search
**     descends only into nonempty nodes that meet the triangle, so long
**     thin triangles (the fans of convex polygons) cost about log n. */

#define EAR_LEVELS 24

typedef struct ears {
  const fx *X, *Y;
  int n, sgn;
  int *nx, *pv;        /* the remaining polygon, circular, in vertex order */
  int *wit, *wn, *wp, *wh;   /* witness; list of the blocked per witness */
  int *cs, *ci;        /* grid: cell c holds ci[cs[c] .. cs[c+1]-1]      */
  int *cnt;            /* vertices left per node, level after level      */
  zb_i32 *rx, *ry;     /* grid coordinates: (X - min X) >> rs, < 2^28    */
  unsigned char *gone, *tree;  /* clipped; ear flags, OR tree on P leaves */
  int P, k, rs, top;   /* leaves; cells of 2^k units; the root's level   */
  int lw[EAR_LEVELS], lh[EAR_LEVELS], lo[EAR_LEVELS];  /* levels: size, */
  long nodes;          /* first node; all nodes                          */
  zb_i32 t[6];         /* the triangle searched: grid coordinates        */
  int tb[4], to;       /* its box (x0 x1 y0 y1), orientation there       */
  long work;           /* nodes and vertices visited                      */
} ears;

static void ear_flag(ears *e, int v, int on)
{
  int i = e->P + v;
  e->tree[i] = (unsigned char)on;
  for (i >>= 1; i >= 1; i >>= 1) {
    unsigned char t = (unsigned char)(e->tree[2 * i] | e->tree[2 * i + 1]);
    if (e->tree[i] == t) break;
    e->tree[i] = t;
  }
}

/* The first vertex whose ear flag is set, or -1. */
static int ear_first(const ears *e)
{
  int i = 1;
  if (!e->tree[1]) return -1;
  while (i < e->P) i = e->tree[2 * i] ? 2 * i : 2 * i + 1;
  return i - e->P;
}

/* Whether node (L, x, y), grown by one unit, may meet the searched
** triangle: in its box and not wholly outside one of its edges. */
static int ear_meets(const ears *e, int L, int x, int y)
{
  int sh = e->k + L, i, j;
  zb_i32 b[4];
  b[0] = ((zb_i32)x << sh) - 1; b[1] = (zb_i32)(x + 1) << sh;
  b[2] = ((zb_i32)y << sh) - 1; b[3] = (zb_i32)(y + 1) << sh;
  if (b[1] < e->tb[0] || b[0] > e->tb[1] || b[3] < e->tb[2] || b[2] > e->tb[3])
    return 0;
  for (i = 0; i < 3 && e->to; i++) {
    const zb_i32 *p = e->t + 2 * i, *q = e->t + (i < 2 ? 2 * i + 2 : 0);
    for (j = 0; j < 4; j++)
      if (fx_orient(p[0], p[1], q[0], q[1], b[j & 1], b[2 + (j >> 1)]) * e->to >= 0) break;
    if (j == 4) return 0;
  }
  return 1;
}

/* A remaining vertex other than a, b, c in the closed triangle a b c
** under node (L, x, y), or -1.  Grid coordinates are the positions'
** floors at 2^-rs: a vertex in the triangle is within one unit of the
** triangle there, so nodes grown by one unit hold every candidate. */
static int ear_node(ears *e, int a, int b, int c, int L, int x, int y)
{
  const fx *X = e->X, *Y = e->Y;
  int i, s = e->sgn;
  if (x >= e->lw[L] || y >= e->lh[L] || e->cnt[e->lo[L] + y * e->lw[L] + x] == 0)
    return -1;
  e->work++;
  if (!ear_meets(e, L, x, y)) return -1;
  if (L > 0) {
    for (i = 0; i < 4; i++) {
      int q = ear_node(e, a, b, c, L - 1, 2 * x + (i & 1), 2 * y + (i >> 1));
      if (q >= 0) return q;
    }
    return -1;
  }
  for (i = e->cs[y * e->lw[0] + x]; i < e->cs[y * e->lw[0] + x + 1]; i++) {
    int q = e->ci[i];
    e->work++;
    if (e->gone[q] || q == a || q == b || q == c) continue;
    if (fx_orient(X[a], Y[a], X[b], Y[b], X[q], Y[q]) * s >= 0 &&
        fx_orient(X[b], Y[b], X[c], Y[c], X[q], Y[q]) * s >= 0 &&
        fx_orient(X[c], Y[c], X[a], Y[a], X[q], Y[q]) * s >= 0)
      return q;
  }
  return -1;
}

static int ear_inside(ears *e, int a, int b, int c)
{
  int i;
  e->t[0] = e->rx[a]; e->t[1] = e->ry[a]; e->t[2] = e->rx[b];
  e->t[3] = e->ry[b]; e->t[4] = e->rx[c]; e->t[5] = e->ry[c];
  e->tb[0] = e->tb[1] = e->t[0]; e->tb[2] = e->tb[3] = e->t[1];
  for (i = 2; i < 6; i += 2) {
    if (e->t[i] < e->tb[0]) e->tb[0] = e->t[i];
    if (e->t[i] > e->tb[1]) e->tb[1] = e->t[i];
    if (e->t[i + 1] < e->tb[2]) e->tb[2] = e->t[i + 1];
    if (e->t[i + 1] > e->tb[3]) e->tb[3] = e->t[i + 1];
  }
  e->to = fx_orient(e->t[0], e->t[1], e->t[2], e->t[3], e->t[4], e->t[5]);
  return ear_node(e, a, b, c, e->top, 0, 0);
}

/* Sets v's ear flag for its current neighbours; a blocked convex v
** joins the list of the vertex found in its triangle. */
static void ear_test(ears *e, int v)
{
  int a = e->pv[v], c = e->nx[v], w = e->wit[v], q = -1, convex;
  if (w >= 0) {                                   /* leave w's list */
    if (e->wp[v] >= 0) e->wn[e->wp[v]] = e->wn[v]; else e->wh[w] = e->wn[v];
    if (e->wn[v] >= 0) e->wp[e->wn[v]] = e->wp[v];
    e->wit[v] = -1;
  }
  convex = fx_orient(e->X[a], e->Y[a], e->X[v], e->Y[v], e->X[c], e->Y[c]) * e->sgn > 0;
  if (convex) q = ear_inside(e, a, v, c);
  if (q >= 0) {                                   /* join q's list */
    e->wit[v] = q;
    e->wp[v] = -1;
    e->wn[v] = e->wh[q];
    if (e->wh[q] >= 0) e->wp[e->wh[q]] = v;
    e->wh[q] = v;
  }
  ear_flag(e, v, convex && q < 0);
}

/* v leaves the counts of the pyramid. */
static void ear_gone(ears *e, int v)
{
  int L, x = (int)(e->rx[v] >> e->k), y = (int)(e->ry[v] >> e->k);
  e->gone[v] = 1;
  for (L = 0; L <= e->top; L++, x >>= 1, y >>= 1) e->cnt[e->lo[L] + y * e->lw[L] + x]--;
}

/* The grid's size: cells of 2^k units, at most about 8n of them, and
** the levels of the pyramid above it. */
static void ear_size(ears *e, zb_u32 sx, zb_u32 sy)
{
  int i = fx_bitlen(sx > sy ? sx : sy), k = 0, L;
  e->rs = i > 28 ? i - 28 : 0;
  sx >>= e->rs; sy >>= e->rs;
  if (i - e->rs > 15) k = i - e->rs - 15;        /* sides below 2^15 cells */
  while (((sx >> k) + 1) * ((sy >> k) + 1) > 8UL * (zb_u32)e->n + 8) k++;
  e->k = k;
  e->lw[0] = (int)(sx >> k) + 1;
  e->lh[0] = (int)(sy >> k) + 1;
  e->lo[0] = 0;
  for (L = 0; e->lw[L] > 1 || e->lh[L] > 1; L++) {
    e->lo[L + 1] = e->lo[L] + e->lw[L] * e->lh[L];
    e->lw[L + 1] = (e->lw[L] + 1) / 2;
    e->lh[L + 1] = (e->lh[L] + 1) / 2;
  }
  e->top = L;
  e->nodes = (long)e->lo[L] + 1;
}

/* The grid coordinates, the cells' vertex lists and the counts. */
static void ear_fill(ears *e, fx x0, fx y0)
{
  int i, L, nc = e->lw[0] * e->lh[0], k = e->k;
  for (i = 0; i <= nc; i++) e->cs[i] = 0;
  for (i = 0; i < e->n; i++) {
    e->rx[i] = (zb_i32)(((zb_u32)e->X[i] - (zb_u32)x0) >> e->rs);
    e->ry[i] = (zb_i32)(((zb_u32)e->Y[i] - (zb_u32)y0) >> e->rs);
    e->cs[(e->ry[i] >> k) * e->lw[0] + (e->rx[i] >> k) + 1]++;
  }
  for (i = 0; i < nc; i++) e->cs[i + 1] += e->cs[i];
  for (i = 0; i < e->n; i++)                      /* ascending in each cell */
    e->ci[e->cs[(e->ry[i] >> k) * e->lw[0] + (e->rx[i] >> k)]++] = i;
  for (i = nc; i > 0; i--) e->cs[i] = e->cs[i - 1];
  e->cs[0] = 0;
  for (i = 0; i < e->nodes; i++) e->cnt[i] = 0;
  for (i = 0; i < e->n; i++) {
    int x = (int)(e->rx[i] >> k), y = (int)(e->ry[i] >> k);
    for (L = 0; L <= e->top; L++, x >>= 1, y >>= 1) e->cnt[e->lo[L] + y * e->lw[L] + x]++;
  }
}

/* Carves e's arrays out of one block of plat_alloc (NULL: no memory):
** the zb_i32 first, then the ints, then the bytes (alignment). */
static void *ear_alloc(ears *e, int n)
{
  unsigned long nc = (unsigned long)e->lw[0] * (unsigned long)e->lh[0];
  unsigned long ni = 7UL * (unsigned long)n + nc + 1 + (unsigned long)e->nodes, nb;
  void *blk;
  int *p;
  e->P = 1;
  while (e->P < n) e->P *= 2;
  nb = (unsigned long)n + 2UL * (unsigned long)e->P;
  blk = plat_alloc(2UL * (unsigned long)n * sizeof(zb_i32) + ni * sizeof(int) + nb);
  if (!blk) return 0;
  e->rx = (zb_i32 *)blk;
  e->ry = e->rx + n;
  p = (int *)(e->ry + n);
  e->nx = p; e->pv = p + n; e->wit = p + 2 * n; e->wn = p + 3 * n;
  e->wp = p + 4 * n; e->wh = p + 5 * n; e->ci = p + 6 * n;
  e->cs = p + 7 * n;
  e->cnt = e->cs + nc + 1;
  e->gone = (unsigned char *)(p + ni);
  e->tree = e->gone + n;
  memset(e->gone, 0, nb);
  return blk;
}

int tess_ears(const fx *X, const fx *Y, int n, int sgn, int *tri, long *work)
{
  ears e;
  void *blk;
  int v, cnt = n, head = 0, nt = 0;
  fx x0 = X[0], x1 = X[0], y0 = Y[0], y1 = Y[0];
  e.X = X; e.Y = Y; e.n = n; e.sgn = sgn; e.work = 0;
  for (v = 1; v < n; v++) {
    if (X[v] < x0) x0 = X[v];
    if (X[v] > x1) x1 = X[v];
    if (Y[v] < y0) y0 = Y[v];
    if (Y[v] > y1) y1 = Y[v];
  }
  ear_size(&e, (zb_u32)x1 - (zb_u32)x0, (zb_u32)y1 - (zb_u32)y0);   /* exact */
  blk = ear_alloc(&e, n);
  if (!blk) return -1;
  ear_fill(&e, x0, y0);
  for (v = 0; v < n; v++) {
    e.nx[v] = v + 1 < n ? v + 1 : 0;
    e.pv[v] = v > 0 ? v - 1 : n - 1;
    e.wit[v] = e.wh[v] = -1;
  }
  if (n > 3) for (v = 0; v < n; v++) ear_test(&e, v);
  while (cnt > 3) {
    int a, c;
    v = ear_first(&e);
    if (v < 0) {                                  /* no ear: fan the rest */
      for (v = e.nx[head]; e.nx[v] != head; v = e.nx[v], nt++) {
        tri[3 * nt] = head; tri[3 * nt + 1] = v; tri[3 * nt + 2] = e.nx[v];
      }
      cnt = 0;
      break;
    }
    a = e.pv[v]; c = e.nx[v];
    tri[3 * nt] = a; tri[3 * nt + 1] = v; tri[3 * nt + 2] = c; nt++;
    e.nx[a] = c; e.pv[c] = a;
    ear_gone(&e, v);
    ear_flag(&e, v, 0);
    if (v == head) head = c;
    if (--cnt > 3) {
      ear_test(&e, a);
      ear_test(&e, c);
      while (e.wh[v] >= 0) ear_test(&e, e.wh[v]);  /* leaves v's list */
    }
  }
  if (cnt == 3) {
    tri[3 * nt] = head; tri[3 * nt + 1] = e.nx[head]; tri[3 * nt + 2] = e.nx[e.nx[head]];
    nt++;
  }
  plat_free(blk);
  if (work) *work = e.work;
  return nt;
}

/* A polygon's triangles: tess_ears in the plane of the dominant axis of
** its normal. */
static int triangulate(tb *b, int base, int nv, v3 nrm, int mat, int prim, int fl)
{
  int ax = 0, sgn, i, nt, ok;
  fx *X = (fx *)plat_alloc((unsigned long)nv * 2 * sizeof(fx));
  int *tri = (int *)plat_alloc((unsigned long)nv * 3 * sizeof(int));
  const tess_vert *V = b->m->verts;
  if (!X || !tri) { plat_free(X); plat_free(tri); return 0; }
  if (fx_abs(nrm.y) >= fx_abs(nrm.x) && fx_abs(nrm.y) >= fx_abs(nrm.z)) ax = 1;
  if (fx_abs(nrm.z) >= fx_abs(nrm.x) && fx_abs(nrm.z) >= fx_abs(nrm.y)) ax = 2;
  sgn = (ax == 0 ? nrm.x : ax == 1 ? nrm.y : nrm.z) >= 0 ? 1 : -1;
  for (i = 0; i < nv; i++) {
    v3 p = V[base + i].p;
    X[i] = ax == 0 ? p.y : ax == 1 ? p.z : p.x;
    X[nv + i] = ax == 0 ? p.z : ax == 1 ? p.x : p.y;
  }
  nt = tess_ears(X, X + nv, nv, sgn, tri, 0);
  plat_free(X);
  ok = nt >= 0 && grow((void **)&b->m->tris, &b->capt, b->m->ntris + nt, sizeof(tess_tri));
  for (i = 0; i < nt && ok; i++)
    ok = add_tri(b, base + tri[3 * i], base + tri[3 * i + 1], base + tri[3 * i + 2],
                 mat, prim, fl);
  plat_free(tri);
  return ok;
}

/* Polygon or patch: copy the vertices (a polygon's normal is its Newell
** normal: counter-clockwise is the front), triangulate. */
static int tess_poly(tb *b, const scn_scene *s, const scn_prim *p, int prim)
{
  const scn_vert *sv = s->verts + p->v0;
  v3 nrm = newell(sv, p->nv), un = v3_unit(nrm);
  int base = b->m->nverts, i;
  if (!grow((void **)&b->m->verts, &b->capv, base + p->nv, sizeof(tess_vert))) return 0;
  for (i = 0; i < p->nv; i++) {
    v3 n = un;
    if (p->kind == SCN_PATCH && v3_maxabs(sv[i].n)) n = sv[i].n;
    if (add_vert(b, sv[i].p, n, 0) < 0) return 0;
  }
  if (v3_maxabs(un) == 0) un = v3_make(0, 0, FX_ONE);
  return triangulate(b, base, p->nv, un, p->mat, prim, TT_TWOSIDED);
}

/* -(a + b + c + d) / 2, floored as fx_sar: the sums of two halves are
** exact when nothing saturates (each of a+b and c+d is then summed with
** its own bit 0), and saturate and count when they do not fit. */
static fx sym2(fx a, fx b, fx c, fx d)
{
  fx s1 = fx_add(a, b), s2 = fx_add(c, d);
  fx h = fx_add(fx_sar(s1, 1), fx_sar(s2, 1));
  /* floor((s1 + s2) / 2) = floor(s1/2) + floor(s2/2) + (both odd) */
  if ((s1 & 1) && (s2 & 1)) h = fx_add(h, 1);
  return fx_sub(0, h);
}

/* Shape operator of a pp mesh from its vertex normals: per triangle the
** normal field n0 + b1 dn1 + b2 dn2 has gradient dn/dP = dn1 g1^T +
** dn2 g2^T, and K = -sym(dn/dP); each vertex averages its triangles
** (t0..t1, whose vertices are v0 and after). */
static int patch_curvature(tess_mesh *m, int t0, int t1, int v0)
{
  int i, j, nv0 = m->nverts - v0;
  int *cnt = (int *)plat_alloc((unsigned long)(nv0 + 1) * sizeof(int));
  tess_vert *V = m->verts + v0;
  if (!cnt) return 0;
  for (i = 0; i < nv0; i++) cnt[i] = 0;
  for (i = t0; i < t1; i++) {
    tess_tri *t = &m->tris[i];
    v3 n0 = m->verts[t->v[0]].n;
    v3 d1 = v3_sub(m->verts[t->v[1]].n, n0), d2 = v3_sub(m->verts[t->v[2]].n, n0);
    v3 g1 = t->g1, g2 = t->g2;
    fx k[6];
    if (t->flags & TT_SLIVER) continue;
    /* the gradients g of a tiny triangle are large (up to 2^14 / unit
    ** per the sliver test): the products and sums saturate and count */
    k[TK_XX] = fx_sub(0, fx_add(fx_mul(d1.x, g1.x), fx_mul(d2.x, g2.x)));
    k[TK_YY] = fx_sub(0, fx_add(fx_mul(d1.y, g1.y), fx_mul(d2.y, g2.y)));
    k[TK_ZZ] = fx_sub(0, fx_add(fx_mul(d1.z, g1.z), fx_mul(d2.z, g2.z)));
    k[TK_XY] = sym2(fx_mul(d1.x, g1.y), fx_mul(d1.y, g1.x), fx_mul(d2.x, g2.y), fx_mul(d2.y, g2.x));
    k[TK_XZ] = sym2(fx_mul(d1.x, g1.z), fx_mul(d1.z, g1.x), fx_mul(d2.x, g2.z), fx_mul(d2.z, g2.x));
    k[TK_YZ] = sym2(fx_mul(d1.y, g1.z), fx_mul(d1.z, g1.y), fx_mul(d2.y, g2.z), fx_mul(d2.z, g2.y));
    for (j = 0; j < 3; j++) {
      tess_vert *v = &m->verts[t->v[j]];
      int c;
      for (c = 0; c < 6; c++) v->k[c] = fx_add(v->k[c], k[c]);
      cnt[t->v[j] - v0]++;
    }
  }
  for (i = 0; i < nv0; i++)
    if (cnt[i] > 1) {
      int c;
      for (c = 0; c < 6; c++) V[i].k[c] = fx_div(V[i].k[c], FX_INT(cnt[i]));
    }
  for (i = 0; i < nv0; i++) {
    int c;
    for (c = 0; c < 6; c++) V[i].k[c] = kcap(V[i].k[c]);
  }
  plat_free(cnt);
  return 1;
}

/* The vertex of a curved patch's triangle v at barycentrics w / L
** (pch_point; a corner is the patch's own vertex).  Its index, -1 on out
** of memory. */
static int patch_vert(tb *b, const int *v, const int *w, int L)
{
  v3 p, n;
  int i;
  for (i = 0; i < 3; i++) if (w[i] == L) return v[i];
  pch_point(b->m->verts, v, w, L, &p, &n);
  return add_vert(b, p, n, 0);
}

/* Do the patch's vertices (v0 and after) have different normals? */
static int patch_curved(const tess_mesh *m, int v0)
{
  int i;
  for (i = v0 + 1; i < m->nverts; i++)
    if (m->verts[i].n.x != m->verts[v0].n.x || m->verts[i].n.y != m->verts[v0].n.y ||
        m->verts[i].n.z != m->verts[v0].n.z) return 1;
  return 0;
}

/* Triangle v (of a curved patch) cut into L^2 parts, L its largest edge's
** parts, g the (L + 1)(L + 2) / 2 grid vertices (row j, column i:
** weights (L - i - j, i, j), row j from j (L + 1) - j (j - 1) / 2) and
** e 3 (SEG_PATCH_MAX + 1) ints.  A point on edge k, which has le[k]
** parts, is the edge's own point nearest it: every triangle along an
** edge meets its neighbour at the edge's points, none between (no
** T-junction); parts that a shared point leaves empty are skipped. */
static int refine_tri(tb *b, const int *v, const int *le, int *g, int *e)
{
  int L = le[0], i, j, k, ok = 1, w[3];
  for (k = 1; k < 3; k++) if (le[k] > L) L = le[k];
  for (k = 0; k < 3 * (SEG_PATCH_MAX + 1); k++) e[k] = -1;
  for (j = 0, k = 0; j <= L && ok; j++)
    for (i = 0; i + j <= L && ok; i++, k++) {
      /* edge 0: v0 v1 (j = 0), 1: v1 v2 (i + j = L), 2: v2 v0 (i = 0) */
      int ed = j == 0 ? 0 : i + j == L ? 1 : i == 0 ? 2 : -1, t, n, *slot;
      w[0] = L - i - j; w[1] = i; w[2] = j;
      if (ed < 0) { ok = (g[k] = patch_vert(b, v, w, L)) >= 0; continue; }
      n = le[ed];
      t = ((ed == 0 ? i : ed == 1 ? j : w[0]) * 2 * n + L) / (2 * L);
      slot = &e[ed * (SEG_PATCH_MAX + 1) + t];
      if (*slot < 0) {
        w[ed] = n - t; w[(ed + 1) % 3] = t; w[(ed + 2) % 3] = 0;
        ok = (*slot = patch_vert(b, v, w, n)) >= 0;
      }
      g[k] = *slot;
    }
  for (j = 0; j < L && ok; j++) {
    int r0 = j * (L + 1) - j * (j - 1) / 2, r1 = r0 + L + 1 - j;
    for (i = 0; i + j < L && ok; i++) {
      int a = g[r0 + i], c = g[r0 + i + 1], d = g[r1 + i];
      if (a != c && c != d && d != a) ok = add_tri(b, a, c, d, b->mat, b->prim, TT_TWOSIDED);
      if (ok && i + j < L - 1) {
        a = g[r1 + i + 1];
        if (a != c && c != d && d != a) ok = add_tri(b, c, a, d, b->mat, b->prim, TT_TWOSIDED);
      }
    }
  }
  return ok;
}

/* A curved patch's triangles (t0 and after) cut into parts whose vertices
** lie on the surface its normals describe (patch_vert), each edge as
** seg_patch_edge says (at most cap): the silhouette, the shadow and the
** mirror's points are the curved surface's, not the facets' (issue 16:
** balls_s1_tess against balls_s1). */
static int refine_patch(tb *b, const seg_opts *o, int t0, int cap)
{
  tess_mesh *m = b->m;
  int nt = m->ntris - t0, t, k, ok = 1, le[3];
  int *c = (int *)plat_alloc((unsigned long)nt * 3 * sizeof(int) + 1);
  int *g = (int *)plat_alloc((unsigned long)(SEG_PATCH_MAX + 1) * (SEG_PATCH_MAX + 2) / 2 * sizeof(int));
  int *e = (int *)plat_alloc(3UL * (SEG_PATCH_MAX + 1) * sizeof(int));
  if (nt <= 0 || !c || !g || !e) { plat_free(c); plat_free(g); plat_free(e); return nt <= 0; }
  for (t = 0; t < nt; t++)
    for (k = 0; k < 3; k++) c[3 * t + k] = m->tris[t0 + t].v[k];
  b->mat = m->tris[t0].mat;
  b->prim = m->tris[t0].prim;
  m->ntris = t0;
  for (t = 0; t < nt && ok; t++) {
    for (k = 0; k < 3; k++)
      le[k] = pch_parts(m->verts, o, c[3 * t + k], c[3 * t + (k + 1) % 3], cap);
    ok = refine_tri(b, c + 3 * t, le, g, e);
  }
  plat_free(c); plat_free(g); plat_free(e);
  return ok;
}

static int build_prims(tb *b, const scn_scene *s, const seg_opts *o, const int *seg,
                       int lv)
{
  tess_mesh *m = b->m;
  int i, ok = 1;
  for (i = 0; i < s->nprims && ok; i++) {
    const scn_prim *p = &s->prims[i];
    int t0 = m->ntris, v0 = m->nverts, nu = seg[2 * i], nv = seg[2 * i + 1];
    switch (p->kind) {
    case SCN_SPHERE: ok = tess_sphere(b, p, nu, nv, i); break;
    case SCN_CONE:   ok = tess_cone(b, p, nu, i); break;
    case SCN_DISH:   ok = tess_dish(b, p, nu, nv, i); break;
    case SCN_CAP:    ok = tess_cap(b, p, nu, nv, i); break;
    default:
      ok = tess_poly(b, s, p, i);
      if (ok && p->kind == SCN_PATCH && lv > 1 && patch_curved(m, v0))
        ok = refine_patch(b, o, t0, lv);
      if (ok && p->kind == SCN_PATCH) ok = patch_curvature(m, t0, m->ntris, v0);
      break;
    }
    if (p->kind >= 0 && p->kind <= SCN_CAP) m->nclass[p->kind] += m->ntris - t0;
  }
  return ok;
}

int tess_build_opts(const scn_scene *s, const seg_opts *o, tess_mesh *m)
{
  tb b;
  int i, ok, lv;
  int *seg = (int *)plat_alloc((unsigned long)(s->nprims + 1) * 2 * sizeof(int));
  m->verts = 0; m->tris = 0; m->nverts = m->ntris = 0;
  m->nrefl = 0; m->refl_prim = 0; m->refl_nprims = 0; m->ndropped = 0;
  m->grp = 0; m->ngrp = 0; m->rgrp = 0;
  for (i = 0; i <= SCN_CAP; i++) m->nclass[i] = 0;
  b.m = m; b.capv = b.capt = 0;
  if (!seg) return 0;
  seg_plan(s, o, seg, &lv);
  ok = build_prims(&b, s, o, seg, lv);
  plat_free(seg);
  /* the arrays cut to their size: doubling's slack (up to half of each)
  ** would be held all through the render */
  ok = ok && fit((void **)&m->verts, &b.capv, m->nverts, sizeof(tess_vert)) &&
       fit((void **)&m->tris, &b.capt, m->ntris, sizeof(tess_tri));
  /* reflectors: the mirror surfaces (srf.h) */
  return ok && srf_group(s, m) && cube_groups(m);
}

int tess_build(const scn_scene *s, int n, tess_mesh *m)
{
  seg_opts o;
  o.n = n <= 0 ? 0 : n < 3 ? 3 : n;
  o.err = ZB_DEF_TESSERR;
  o.views = 0; o.nviews = 0;
  o.maxtris = ZB_TESS_MAXTRIS;
  return tess_build_opts(s, &o, m);
}

void tess_free(tess_mesh *m)
{
  plat_free(m->verts);
  plat_free(m->tris);
  plat_free(m->refl_prim);
  plat_free(m->grp); plat_free(m->rgrp);
  m->grp = 0; m->ngrp = 0; m->rgrp = 0;
  m->verts = 0; m->tris = 0; m->refl_prim = 0; m->refl_nprims = 0;
  m->nverts = m->ntris = m->nrefl = 0;
}

void tess_interp(const tess_mesh *m, const tess_tri *t, const v3 *P, int curv,
                 v3 *n, fx k[6])
{
  const tess_vert *a = &m->verts[t->v[0]], *b = &m->verts[t->v[1]];
  const tess_vert *c = &m->verts[t->v[2]];
  fx b1, b2;
  int i;
  if (t->flags & TT_FLAT) {
    *n = t->n;
    if (k) for (i = 0; i < 6; i++) k[i] = 0;
    return;
  }
  tess_bary(m, t, P, &b1, &b2);
  *n = v3_unit(v3_add(a->n, v3_add(v3_scale(v3_sub(b->n, a->n), b1),
                                   v3_scale(v3_sub(c->n, a->n), b2))));
  if (v3_maxabs(*n) == 0) *n = t->n;
  if (!k) return;
  /* vertex entries lie within +-TESS_KMAX = 512 (kcap) and the weights
  ** are clamped to [-1/2, 3/2] (the light pass samples the centre of a
  ** block of lpstep^2 texels: a point up to a texel outside a small
  ** triangle keeps its own weights; one far outside gets those of a
  ** point half a triangle beyond the edge): the differences stay below
  ** 1024, each product below 1536, the sums below 3584, and k itself
  ** (the combination (1 - b1 - b2) a + b1 b + b2 c) within 5 x 512 --
  ** no overflow here, nor in the light pass's terms of t.K.t (lp.c:
  ** each below 3 x 2560) */
  if (curv) {
    b1 = b1 < -FX_HALF ? -FX_HALF : b1 > FX_ONE + FX_HALF ? FX_ONE + FX_HALF : b1;
    b2 = b2 < -FX_HALF ? -FX_HALF : b2 > FX_ONE + FX_HALF ? FX_ONE + FX_HALF : b2;
  }
  for (i = 0; i < 6; i++) {
    ZB_CHECK(a->k[i] >= -TESS_KMAX && a->k[i] <= TESS_KMAX);
    if (curv)
      k[i] = a->k[i] + fx_mul(b->k[i] - a->k[i], b1) + fx_mul(c->k[i] - a->k[i], b2);
    else
      k[i] = fx_div(a->k[i] + b->k[i] + c->k[i], FX_INT(3));
  }
}

