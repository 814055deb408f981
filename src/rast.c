/*
** rast.c -- clipping, projection and top-left scan conversion (rast.h).
*/
#include "rast.h"

#define SUB 16                         /* 28.4 subpixel units a pixel */
#define MAXV 12                        /* clipped polygon vertices    */

static void zero_counts(rast_view *v)
{
  v->ntris = v->nspans = v->nedgeon = 0;
}

/* Guard band: pixels beyond each edge of an n-pixel side that a polygon
** may reach unclipped (outcodes, clip2d). */
#define GUARD(n) ((n) / 8 + 2)

/* The guard band's slopes: they keep projected coordinates and the
** 6.26 depth numerator bounded (|L| < 32 needs every slope < 16). */
static int guard(rast_view *v)
{
  fx gx = FX_INT(GUARD(v->w)), gy = FX_INT(GUARD(v->h));
  int i;
  v->ga[0] = fx_div(v->cx + gx, v->f);
  v->ga[1] = fx_div(FX_INT(v->w) + gx - v->cx, v->f);
  v->ga[2] = fx_div(v->cy + gy, v->f);
  v->ga[3] = fx_div(FX_INT(v->h) + gy - v->cy, v->f);
  for (i = 0; i < 4; i++)
    if (v->ga[i] <= 0 || v->ga[i] >= FX_INT(10)) return 0;
  return 1;
}

int rast_setup(rast_view *v, v3 eye, v3 fwd, v3 up, fx fovdeg, int w, int h,
               fx near)
{
  fx t;
  if (w < 1 || h < 1 || w > ZB_MAX_RES || h > ZB_MAX_RES) return 0;
  if (fovdeg <= 0 || fovdeg >= FX_INT(179) || near <= 0) return 0;
  v->eye = eye;
  v->fwd = v3_unit(fwd);
  v->right = v3_unit(v3_cross(v->fwd, up));
  if (v3_maxabs(v->fwd) == 0 || v3_maxabs(v->right) == 0) return 0;
  v->down = v3_cross(v->fwd, v->right);
  t = fx_tan(fx_deg2ang(fovdeg / 2));
  if (t <= 0) return 0;
  v->f = fx_div(FX_INT(h) / 2, t);
  v->cx = FX_INT(w) / 2;
  v->cy = FX_INT(h) / 2;
  v->w = w; v->h = h;
  v->near = near;
  v->face = -1;
  zero_counts(v);
  return guard(v);
}

/* Face frames: fwd and right; down = fwd x right. */
static const signed char face_fwd[6][3] = {
  {1,0,0}, {-1,0,0}, {0,1,0}, {0,-1,0}, {0,0,1}, {0,0,-1} };
static const signed char face_right[6][3] = {
  {0,1,0}, {0,-1,0}, {0,0,1}, {0,0,-1}, {1,0,0}, {-1,0,0} };

void rast_cube_face(rast_view *v, v3 eye, int face, int n, fx near)
{
  const signed char *f = face_fwd[face], *r = face_right[face];
  v->eye = eye;
  v->fwd = v3_make(FX_INT(f[0]), FX_INT(f[1]), FX_INT(f[2]));
  v->right = v3_make(FX_INT(r[0]), FX_INT(r[1]), FX_INT(r[2]));
  v->down = v3_cross(v->fwd, v->right);
  v->f = FX_INT(n) / 2;
  v->cx = v->cy = FX_INT(n) / 2;
  v->w = v->h = n;
  v->near = near;
  v->face = face;
  zero_counts(v);
  guard(v);
}

v3 rast_cube_ray(const rast_view *v, int x2, int y2)
{
  fx sx = fx_div(FX_INT(x2 - v->w), FX_INT(v->w));
  fx sy = fx_div(FX_INT(y2 - v->h), FX_INT(v->h));
  return v3_add(v->fwd, v3_add(v3_scale(v->right, sx), v3_scale(v->down, sy)));
}

#define NEG(a) ((a) == FX_MIN ? FX_MAX : -(a))

v3 rast_face_vec(int face, v3 d)
{
  /* (d.right, d.down, d.fwd), exact; -FX_MIN is taken as FX_MAX */
  switch (face) {
  case 0: return v3_make(d.y, d.z, d.x);
  case 1: return v3_make(NEG(d.y), d.z, NEG(d.x));
  case 2: return v3_make(d.z, d.x, d.y);
  case 3: return v3_make(NEG(d.z), d.x, NEG(d.y));
  case 4: return v3_make(d.x, d.y, d.z);
  default: return v3_make(NEG(d.x), d.y, NEG(d.z));
  }
}

/* The face of the largest component (ties: x before y before z). */
int rast_cube_dir(v3 d, v3 *cam)
{
  fx ax = fx_abs(d.x), ay = fx_abs(d.y), az = fx_abs(d.z);
  int face;
  if (ax >= ay && ax >= az) face = d.x >= 0 ? 0 : 1;
  else if (ay >= az) face = d.y >= 0 ? 2 : 3;
  else face = d.z >= 0 ? 4 : 5;
  *cam = rast_face_vec(face, d);
  return face;
}

void rast_cube_uv(const rast_view *w, v3 cam, fx *u, fx *v)
{
  *u = w->cx + fx_muldiv(w->f, cam.x, cam.z);
  *v = w->cy + fx_muldiv(w->f, cam.y, cam.z);
}

v3 rast_to_cam(const rast_view *v, v3 p)
{
  v3 d = v3_sub(p, v->eye);
  if (v->face >= 0) return rast_face_vec(v->face, d);   /* exact, no products */
  return v3_make(v3_dot(d, v->right), v3_dot(d, v->down), v3_dot(d, v->fwd));
}

/* Outcode of camera-space p: bit k set when p is outside the near plane
** (k = 0) or a side of the guard band (1..4). */
static int outcode(const rast_view *v, v3 p)
{
  int c = 0;
  fx m;
  if (p.z < v->near) c |= 1;
  /* x + m < 0 as x < -m, m - x < 0 as m < x: exact for any coordinates */
  m = fx_mul(v->ga[0], p.z);
  if (m == FX_MIN || p.x < -m) c |= 2;
  if (fx_mul(v->ga[1], p.z) < p.x) c |= 4;
  m = fx_mul(v->ga[2], p.z);
  if (m == FX_MIN || p.y < -m) c |= 8;
  if (fx_mul(v->ga[3], p.z) < p.y) c |= 16;
  return c;
}

/* floor(h:l / 2^s) of a 64-bit product h:l (two's complement), clamped
** to [0, RAST_QMAX]; 10 <= s <= 56 (rast_tri's ksh). */
static zb_i32 q_clamp(zb_u32 h, zb_u32 l, int s)
{
  ZB_CHECK(s >= 10 && s <= 56);
  if (h & 0x80000000UL) return 0;                     /* behind: q < 0 */
  if (s <= 32 && h >= (zb_u32)1 << (s - 2)) return RAST_QMAX;   /* >= 2^30 */
  if (s > 32) return (zb_i32)(h >> (s - 32));         /* < 2^24 */
  if (s == 32) return (zb_i32)h;
  return (zb_i32)((((h << (32 - s)) & 0xFFFFFFFFUL) | (l >> s)) & 0xFFFFFFFFUL);
}

zb_i32 rast_q(const rast_poly *p, int x, int y)
{
  zb_u32 h, l;
  /* |L| < 21 2^26 at every pixel of the view (the guard band's slopes) */
  fx_mul64(p->L00 + x * p->Lx + y * p->Ly, p->kdm, &h, &l);
  return q_clamp(h, l, p->ksh);
}

/* Whether q = floor(L kdm / 2^ksh) at the 28.4 screen point (X, Y) of
** the guard band lies outside [-2^27, 2^30 + 2^27): floor(q / 2^27) =
** floor(L kdm / 2^(ksh + 27)) = floor(t / 2^(ksh - 5)), t the high word. */
FX_INL int q_wild(const rast_poly *p, zb_i32 X, zb_i32 Y)
{
  zb_u32 h, l;
  int s = p->ksh - 5;
  /* |L| < 21 2^26 in the guard band (its slopes): the sum fits */
  zb_i32 L = p->L00 + fx_mulshift(X - SUB / 2, p->Lx, 4) +
             fx_mulshift(Y - SUB / 2, p->Ly, 4), t;
  fx_mul64(L, p->kdm, &h, &l);
  t = fx_s32(h);
  if (s >= 31) return 0;                  /* |q| < 2^26 */
  if (t < 0) return t < -((zb_i32)1 << s);
  return ((zb_u32)t >> s) >= 9;
}

zb_u32 rast_cube_oc(const rast_view face[6], v3 p)
{
  zb_u32 oc = 0;
  int f;
  for (f = 0; f < 6; f++)
    oc |= (zb_u32)outcode(&face[f], rast_to_cam(&face[f], p)) << (5 * f);
  return oc;
}

/* Sutherland-Hodgman against the near plane, in camera space (the
** guard band is clipped exactly in screen space: clip2d). */
static int clip_near(const rast_view *v, v3 *p, int n)
{
  v3 tmp[MAXV];
  int i, m = 0;
  for (i = 0; i < n; i++) {
    v3 a = p[i], b = p[(i + 1) % n];
    fx da = fx_sub(a.z, v->near), db = fx_sub(b.z, v->near);   /* >= 0: in front */
    if (da >= 0) tmp[m++] = a;
    if ((da >= 0) != (db >= 0) && m < MAXV) {
      /* from the inside end, so that the two triangles sharing this
      ** edge compute the very same point (no cracks, no overlap) */
      if (da >= 0) tmp[m++] = v3_add(a, v3_scale(v3_sub(b, a), fx_div(da, fx_sub(da, db))));
      else tmp[m++] = v3_add(b, v3_scale(v3_sub(a, b), fx_div(db, fx_sub(db, da))));
    }
  }
  for (i = 0; i < m; i++) p[i] = tmp[i];
  return m;
}

/* 28.4 screen coordinate c + f a / z (z >= near > 0), the offset
** truncated (towards the centre); points beyond +-2^25 pixels are clamped
** there, far outside any guard band. */
#define PROJ_MAX ((zb_i32)1 << 29)
static zb_i32 proj(fx c, fx f, fx a, fx z)
{
  /* offsets clamped at +-2^25 pixels (fx_proj's own cap is 2^26): the
  ** differences of two coordinates (clip2d) then fit in 32 bits */
  zb_i32 o = fx_proj(f, a, z);
  if (o > PROJ_MAX) o = PROJ_MAX;
  if (o < -PROJ_MAX) o = -PROJ_MAX;
  return (c >> 12) + o;                    /* c is a multiple of 1/2 pixel */
}

/* Sutherland-Hodgman of a screen polygon (28.4) against the guard band
** [lo, hi] on axis k (0: x, 1: y); intersections are exact to rounding
** (64-bit middle) and computed from the inside end, so two triangles that
** share an edge get the same points. */
static int clip2d(zb_i32 *X, zb_i32 *Y, int n, int k, zb_i32 lo, zb_i32 hi)
{
  zb_i32 tx[MAXV], ty[MAXV];
  int side, i, m;
  for (side = 0; side < 2; side++) {
    zb_i32 e = side ? hi : lo;
    m = 0;
    for (i = 0; i < n && m < MAXV - 1; i++) {
      int j = (i + 1) % n;
      zb_i32 ai = k ? Y[i] : X[i], aj = k ? Y[j] : X[j];
      int ini = side ? ai <= e : ai >= e, inj = side ? aj <= e : aj >= e;
      if (ini) { tx[m] = X[i]; ty[m] = Y[i]; m++; }
      if (ini != inj) {
        int a = ini ? i : j, b = ini ? j : i;
        zb_i32 aa = k ? Y[a] : X[a], ab = k ? Y[b] : X[b];
        zb_i32 oa = k ? X[a] : Y[a], ob = k ? X[b] : Y[b];
        zb_i32 o = oa + fx_muldiv(ob - oa, e - aa, ab - aa);
        if (k) { tx[m] = o; ty[m] = e; } else { tx[m] = e; ty[m] = o; }
        m++;
      }
    }
    for (i = 0; i < m; i++) { X[i] = tx[i]; Y[i] = ty[i]; }
    n = m;
    if (n < 3) return n;
  }
  return n;
}

/* ceil(N / D) for D > 0, |N| < 2^30. */
static int ceildiv(zb_i32 N, zb_i32 D)
{
  return (int)-fx_floordiv(-N, D);
}

/* An edge A->B (YB > YA) walked row by row: x is the first pixel column
** whose centre is at or right of the edge on the current row j, ceil(N /
** D) exactly, N = (XA - 8) dy + (16 j + 8 - YA)(XB - XA), D = 16 dy;
** r = x D - N in [0, D).  A row adds S = 16 (XB - XA) = a D + b to N
** (0 <= b < D): x gains a, and one more when b > r. */
typedef struct edge { int x; zb_i32 r, D, a, b; } edge;

static void edge_at(edge *e, zb_i32 XA, zb_i32 YA, zb_i32 XB, zb_i32 YB, int j)
{
  zb_i32 dy = YB - YA, yc = (zb_i32)j * SUB + SUB / 2;
  zb_i32 N = (XA - SUB / 2) * dy + (yc - YA) * (XB - XA), S = SUB * (XB - XA);
  e->D = SUB * dy;
  e->x = ceildiv(N, e->D);
  e->r = (zb_i32)e->x * e->D - N;
  e->a = fx_floordiv(S, e->D);
  e->b = S - e->a * e->D;
}

static void edge_step(edge *e)
{
  e->x += (int)e->a;
  if (e->b > e->r) { e->x++; e->r += e->D - e->b; }
  else e->r -= e->b;
}

int rast_scan(rast_view *v, const rast_poly *p, const zb_i32 *X,
              const zb_i32 *Y, rast_span_fn fn)
{
  int i0 = 0, i1 = 1, i2 = 2, t, j, j0, j1, jm, spans = 0;
  zb_i32 cr;
  edge el, es;                      /* the long edge, the short one */
  if (Y[i1] < Y[i0]) { t = i0; i0 = i1; i1 = t; }
  if (Y[i2] < Y[i0]) { t = i0; i0 = i2; i2 = t; }
  if (Y[i2] < Y[i1]) { t = i1; i1 = i2; i2 = t; }
  cr = (X[i1] - X[i0]) * (Y[i2] - Y[i0]) - (Y[i1] - Y[i0]) * (X[i2] - X[i0]);
  if (cr == 0) return 0;
  j0 = ceildiv(Y[i0] - SUB / 2, SUB);
  j1 = ceildiv(Y[i2] - SUB / 2, SUB);
  jm = ceildiv(Y[i1] - SUB / 2, SUB);
  if (j0 < 0) j0 = 0;
  if (j1 > v->h) j1 = v->h;
  if (j0 >= j1) return 0;
  edge_at(&el, X[i0], Y[i0], X[i2], Y[i2], j0);
  es = el;       /* es is always set at j0 below: this only quiets gcc */
  if (j0 < jm) edge_at(&es, X[i0], Y[i0], X[i1], Y[i1], j0);
  for (j = j0; j < j1; j++) {
    int xl, xs, xr;
    if (j > j0) edge_step(&el);
    if (j == jm || (j == j0 && j0 > jm)) edge_at(&es, X[i1], Y[i1], X[i2], Y[i2], j);
    else if (j > j0) edge_step(&es);
    xl = el.x;
    xs = es.x;
    if (cr > 0) xr = xs;            /* middle vertex right: long edge left */
    else { xr = xl; xl = xs; }
    if (xl < 0) xl = 0;
    if (xr > v->w) xr = v->w;
    if (xl < xr) {
      ZB_CHECK(j >= 0 && j < v->h && xl >= 0 && xr <= v->w);
      if (p->steep) { int x; for (x = xl; x < xr; x++) fn(p, j, x, x + 1); }
      else fn(p, j, xl, xr);
      spans++;
    }
  }
  return spans;
}

/* The depth plane of a triangle of normal n at plane distance dc from the
** eye: q = near/z as L00 + Lx x + Ly y scaled by kdm >> ksh, and its step
** a pixel.  0: too edge-on for the depth scale (the bit lengths of near
** and |dc| more than 15 apart). */
FX_INL int plane_setup(const rast_view *v, rast_poly *poly, v3 n, fx dc)
{
  v3 nc;
  int bk, bd, kt;
  nc = v3_make(v3_dot(n, v->right), v3_dot(n, v->down), v3_dot(n, v->fwd));
  poly->Lx = fx_muldiv(nc.x, (zb_i32)1 << 26, v->f);
  poly->Ly = fx_muldiv(nc.y, (zb_i32)1 << 26, v->f);
  poly->L00 = nc.z * 1024 + fx_mulshift(poly->Lx, FX_HALF - v->cx, 16)
                         + fx_mulshift(poly->Ly, FX_HALF - v->cy, 16);
  bk = fx_bitlen((zb_u32)v->near);
  bd = fx_bitlen((zb_u32)fx_abs(dc));
  kt = 29 - bk + bd;
  if (kt < 14) return 0;
  if (kt <= 30) poly->kdm = fx_muldiv(v->near, (zb_i32)1 << kt, dc);
  else poly->kdm = fx_muldiv(v->near << (kt - 30), (zb_i32)1 << 30, dc);
  poly->ksh = kt - 4;
  {
    /* q step a pixel; a plane so steep that it does not fit (q changes by
    ** more than its range from one pixel to the next) is drawn pixel by
    ** pixel, each pixel exact (rast_scan splits its spans) */
    zb_u32 h, l;
    fx_mul64(poly->Lx, poly->kdm, &h, &l);
    poly->steep = poly->ksh - 2 <= 30 &&
                 (fx_s32(h) >= ((zb_i32)1 << (poly->ksh - 2)) ||
                  fx_s32(h) < -((zb_i32)1 << (poly->ksh - 2)));
    poly->dq = poly->steep ? 0 : fx_mulshift(poly->Lx, poly->kdm, poly->ksh);
  }
  return 1;
}

void rast_pv_set(const rast_view *v, v3 p, rast_pv *o)
{
  v3 c = rast_to_cam(v, p);
  zb_i32 gx = (zb_i32)GUARD(v->w) * SUB, gy = (zb_i32)GUARD(v->h) * SUB;
  o->oc = outcode(v, c);
  o->in = 0;
  o->X = o->Y = 0;
  if (o->oc & 1) return;               /* rast_tri clips it: no box */
  o->X = proj(v->cx, v->f, c.x, c.z);
  o->Y = proj(v->cy, v->f, c.y, c.z);
  /* rast_tri's own guard-band test: inside, the triangle is unclipped */
  o->in = !(o->X < -gx || o->X > (zb_i32)v->w * SUB + gx ||
            o->Y < -gy || o->Y > (zb_i32)v->h * SUB + gy);
}

/* The first pixel (column or row) whose centre is at or beyond 28.4
** coordinate a, ceil((a - SUB/2) / SUB), for a within a guard band
** (|a| < 2^26: the offset keeps the shift's operand non-negative). */
#define PV_OFF ((zb_i32)1 << 26)
#define PV_FIRST(a) ((int)(((a) - SUB / 2 + SUB - 1 + PV_OFF) >> 4) - (int)(PV_OFF >> 4))

/* No centre of pixels [0, n) at or beyond lo and before hi: rast_scan's
** rows ceil((Y - 8) / 16) lie in [PV_FIRST(min), PV_FIRST(max)), and
** each row's span in [PV_FIRST(min X), PV_FIRST(max X)) (every edge's x
** on a row it bounds lies between its ends'), both clamped to [0, n). */
static int pv_empty(zb_i32 a, zb_i32 b, zb_i32 c, int n)
{
  zb_i32 lo = a < b ? a : b, hi = a < b ? b : a;
  int i0, i1;
  if (c < lo) lo = c;
  if (c > hi) hi = c;
  i0 = PV_FIRST(lo); i1 = PV_FIRST(hi);
  if (i0 < 0) i0 = 0;
  if (i1 > n) i1 = n;
  return i0 >= i1;
}

int rast_pv_none(const rast_view *v, const rast_pv *a, const rast_pv *b,
                 const rast_pv *c)
{
  if (a->oc & b->oc & c->oc) return 1;        /* rast_tri's first reject */
  if (!(a->in && b->in && c->in)) return 0;   /* clipped: not known here */
  return pv_empty(a->X, b->X, c->X, v->w) || pv_empty(a->Y, b->Y, c->Y, v->h);
}

/* The depth term of triangle plane n.p = d seen from v's eye into *dc;
** 0 (counted) when culled, or too edge-on for the depth scale (near/|dc|
** >= 2^14 would lose it).  rast_tri's and rast_tri_pv's first tests. */
FX_INL int tri_facing(rast_view *v, v3 n, fx d, int cull, fx *dc)
{
  *dc = fx_sub(d, v3_dot(n, v->eye));
  v->ntris++;
  if (cull && *dc >= 0) return 0;
  if (fx_abs(*dc) == 0 || fx_abs(*dc) < v->near / 16384 + 1) { v->nedgeon++; return 0; }
  return 1;
}

int rast_tri(rast_view *v, v3 a, v3 b, v3 c, v3 n, fx d, int cull,
             rast_span_fn fn, int tri, void *ctx)
{
  v3 p[MAXV];
  zb_i32 X[MAXV], Y[MAXV], tx[3], ty[3];
  rast_poly poly;
  fx dc;
  int m, i, spans = 0;
  if (!tri_facing(v, n, d, cull, &dc)) return 0;
  p[0] = rast_to_cam(v, a);
  p[1] = rast_to_cam(v, b);
  p[2] = rast_to_cam(v, c);
  /* all three outside one plane: nothing to draw, no set-up */
  {
    int o0 = outcode(v, p[0]), o1 = outcode(v, p[1]), o2 = outcode(v, p[2]);
    if (o0 & o1 & o2) return 0;
    /* the near plane clips only a triangle with a vertex in front of it */
    m = (o0 | o1 | o2) & 1 ? clip_near(v, p, 3) : 3;
  }
  if (m < 3) return 0;
  if (!plane_setup(v, &poly, n, dc)) { v->nedgeon++; return 0; }
  poly.dc = dc;
  poly.tri = tri;
  poly.ctx = ctx;
  for (i = 0; i < m; i++) {
    X[i] = proj(v->cx, v->f, p[i].x, p[i].z);
    Y[i] = proj(v->cy, v->f, p[i].y, p[i].z);
  }
  {
    zb_i32 gx = (zb_i32)GUARD(v->w) * SUB, gy = (zb_i32)GUARD(v->h) * SUB;
    int in = 1;
    /* a polygon inside the guard band is its own clip */
    for (i = 0; i < m; i++)
      if (X[i] < -gx || X[i] > (zb_i32)v->w * SUB + gx ||
          Y[i] < -gy || Y[i] > (zb_i32)v->h * SUB + gy) in = 0;
    if (!in) {
      m = clip2d(X, Y, m, 0, -gx, (zb_i32)v->w * SUB + gx);
      if (m >= 3) m = clip2d(X, Y, m, 1, -gy, (zb_i32)v->h * SUB + gy);
    }
    if (m < 3) return 0;
  }
  /* q is linear: over the polygon drawn its extremes are at the vertices.
  ** Their q lies in (0, 2^30] only as far as the triangle's plane passes
  ** through its vertices (a sliver's normal, a plane a hair from the eye)
  ** and the vertices are where the triangle's are (snapped, clipped):
  ** one outside [-2^27, 2^30 + 2^27) and every pixel is drawn exact and
  ** clamped (rast_q); within, q steps across a span within RAST_QSLACK
  ** of [0, 2^30] (rast.h) */
  for (i = 0; i < m && !poly.steep; i++)
    if (q_wild(&poly, X[i], Y[i])) { poly.steep = 1; poly.dq = 0; }
  for (i = 1; i + 1 < m; i++) {
    tx[0] = X[0]; ty[0] = Y[0];
    tx[1] = X[i]; ty[1] = Y[i];
    tx[2] = X[i + 1]; ty[2] = Y[i + 1];
    spans += rast_scan(v, &poly, tx, ty, fn);
  }
  v->nspans += spans;
  return spans;
}

int rast_tri_pv(rast_view *v, const rast_pv *pa, const rast_pv *pb,
                const rast_pv *pc, v3 a, v3 b, v3 c, v3 n, fx d, int cull,
                rast_span_fn fn, int tri, void *ctx)
{
  zb_i32 X[3], Y[3];
  rast_poly poly;
  fx dc;
  int i, spans;
  /* in the guard band (so in front of the near plane): rast_tri's path
  ** without clipping, its projections already made; the same tests in
  ** the same order */
  if (!(pa->in && pb->in && pc->in))
    return rast_tri(v, a, b, c, n, d, cull, fn, tri, ctx);
  if (!tri_facing(v, n, d, cull, &dc)) return 0;
  if (pa->oc & pb->oc & pc->oc) return 0;
  if (!plane_setup(v, &poly, n, dc)) { v->nedgeon++; return 0; }
  poly.dc = dc;
  poly.tri = tri;
  poly.ctx = ctx;
  X[0] = pa->X; X[1] = pb->X; X[2] = pc->X;
  Y[0] = pa->Y; Y[1] = pb->Y; Y[2] = pc->Y;
  for (i = 0; i < 3 && !poly.steep; i++)          /* as rast_tri's */
    if (q_wild(&poly, X[i], Y[i])) { poly.steep = 1; poly.dq = 0; }
  spans = rast_scan(v, &poly, X, Y, fn);
  v->nspans += spans;
  return spans;
}
