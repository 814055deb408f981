/*
** shd.c -- cube shadow buffers (see shd.h).
*/
#include <string.h>
#include "shd.h"
#include "cube.h"
#include "plat.h"

/* (static so that the depth span inlines it) */
static unsigned encode(zb_i32 q)
{
  zb_u32 u;
  int e;
  if (q <= 0) return 0;
  u = (zb_u32)q;
  e = fx_bitlen(u);
  if (e <= 12) return (unsigned)u;
  return (unsigned)(((zb_u32)(e - 11) << 11) | ((u >> (e - 12)) & 0x7FFU));
}

unsigned shd_encode(zb_i32 q)
{
  return encode(q);
}

zb_i32 shd_decode(unsigned code)
{
  unsigned ex = code >> 11;
  if (ex < 2) return (zb_i32)code;
  return (zb_i32)(((zb_u32)0x800U | (code & 0x7FFU)) << (ex - 1));
}

typedef shd_depth depth_ctx;

/* Depth span: q starts exact and steps by dq (one add a pixel); a
** texel is coded only when q passes the lower bound of what is there,
** and keeps the triangle that wrote it. */
static void depth_span(const rast_poly *p, int y, int x0, int x1)
{
  depth_ctx *c = (depth_ctx *)p->ctx;
  unsigned short *row = c->buf + (long)y * c->n;
  unsigned short *trow = c->tri + (long)y * c->n;
  unsigned tri = (unsigned)p->tri & 0xFFFFU;
  zb_i32 q;
  unsigned long w = 0;
  int x;
  for (x = x0, q = rast_q(p, x0, y);; q += p->dq) {
    unsigned old = row[x];
    ZB_CHECK(q >= -RAST_QSLACK && q <= RAST_QMAX + RAST_QSLACK);
    if (old == 0 || q > shd_decode(old)) {   /* (code 0 is q 0) */
      unsigned code = encode(q);
      if (code > old) { row[x] = (unsigned short)code; trow[x] = (unsigned short)tri; w++; }
    }
    if (++x >= x1) break;
  }
  c->w += w;
}

void shd_span(const rast_poly *p, int y, int x0, int x1)
{
  depth_span(p, y, x0, x1);
}

/* Depth-test limit of shd_lit for tn = 1/cos (0 <= tn <= 8): non-
** decreasing in tn. */
static fx bias_limit(const shd_cube *c, fx tn)
{
  /* relative depth bias: the depth a surface changes across 1.5 texels
  ** (3 / 2n of the face, times 1 + 1/cos, 1/cos >= tan of the incidence
  ** angle, capped at 8 near grazing) plus 1/1024, two steps of the
  ** code's 11-bit mantissa */
  fx rel = fx_muldiv(FX_ONE + tn, 3, 2 * c->n) + FX_ONE / 1024;
  return c->near + fx_mul(c->near, rel);
}

void shd_init(shd_cube *c, const tess_mesh *m, v3 pos, int n, fx near)
{
  int f;
  c->m = m; c->oom = 0;
  c->pos = pos; c->n = n; c->near = near; c->written = 0; c->oc = 0;
  c->exact = c->blocked = 0;
  c->adj = 0; c->rcv = 0;
  c->ids_unique = m->ntris <= 0x10000L;      /* 16-bit ids are indices */
  /* nearer than P by two steps of the code's 11-bit mantissa: nearer */
  c->lim_lo = near + near / 1024;
  c->lim_hi = bias_limit(c, FX_INT(8));
  c->lim_1 = bias_limit(c, FX_ONE);
  for (f = 0; f < 6; f++) {
    c->depth[f] = 0;
    c->tri[f] = 0;
    rast_cube_face(&c->face[f], pos, f, n, near);
  }
}

int shd_face(shd_cube *c, int f)
{
  const tess_mesh *m = c->m;
  depth_ctx dc;
  if (c->depth[f]) return 1;
  if (c->oom) return 0;
  if (!c->oc && !(c->oc = cube_oc(c->face, m))) { c->oom = 1; return 0; }
  if (!shd_face_alloc(c, f, &dc)) return 0;
  cube_scan(&c->face[f], c->oc, f, m, 0, 0, depth_span, &dc, 0);
  c->written += dc.w;
  return 1;
}

int shd_face_alloc(shd_cube *c, int f, shd_depth *dc)
{
  unsigned long nn = (unsigned long)c->n * c->n;
  dc->buf = 0; dc->tri = 0; dc->n = c->n; dc->w = 0;
  if (c->oom) return 0;
  c->depth[f] = (unsigned short *)plat_alloc(nn * 2);
  c->tri[f] = (unsigned short *)plat_alloc(nn * 2);
  if (!c->depth[f] || !c->tri[f]) {
    plat_free(c->depth[f]); c->depth[f] = 0;
    plat_free(c->tri[f]); c->tri[f] = 0;
    c->oom = 1;
    return 0;
  }
  memset(c->depth[f], 0, (size_t)nn * 2);
  dc->buf = c->depth[f]; dc->tri = c->tri[f];
  return 1;
}

void shd_free(shd_cube *c)
{
  int f;
  for (f = 0; f < 6; f++) {
    plat_free(c->depth[f]); c->depth[f] = 0;
    plat_free(c->tri[f]); c->tri[f] = 0;
  }
  plat_free(c->oc);
  c->oc = 0;
}

/* ---- the exact test ---- */

/* Sign of an exact sum. */
static int acc_sign(const fx_acc *s)
{
  if (s->top != 0) return s->top < 0 ? -1 : 1;
  return (s->hi | s->lo) != 0;
}

/* Is |s| < 2^26 (then the low part may still change its sign)? */
static int acc_small(const fx_acc *s)
{
  return (s->top == 0 && s->hi == 0 && s->lo < 0x4000000UL) ||
         (s->top == -1 && s->hi == 0xFFFFFFFFUL && s->lo >= 0xFC000000UL);
}

/* Offsets from P are exact differences of fx coordinates (the box spans
** 2^22 units of 2^-16), kept below 2^23; a direction D below 2^24 (a
** longer one is halved until it fits: the same ray for every triangle). */
#define DLIM ((zb_i32)1 << 23)

static v3 offset(v3 a, v3 p)
{
  v3 d = v3_sub(a, p);
  if (d.x >= DLIM) d.x = DLIM - 1;
  if (d.x <= -DLIM) d.x = 1 - DLIM;
  if (d.y >= DLIM) d.y = DLIM - 1;
  if (d.y <= -DLIM) d.y = 1 - DLIM;
  if (d.z >= DLIM) d.z = DLIM - 1;
  if (d.z <= -DLIM) d.z = 1 - DLIM;
  return d;
}

/* p q - r t (|each| < 2^23) exactly, as h 2^16 + l, 0 <= l < 2^16. */
static void cross_split(zb_i32 p, zb_i32 q, zb_i32 r, zb_i32 t, zb_i32 *h, zb_i32 *l)
{
  fx_acc s;
  fx_acc_zero(&s);
  fx_acc_mul(&s, p, q, 0);
  fx_acc_mul(&s, r, t, 1);
  *h = fx_shr64(s.hi, s.lo, 16);                /* |s| < 2^47: hi:lo is it */
  *l = (zb_i32)(s.lo & 0xFFFFU);
}

/* Sign of D . (A x B): on which side of the edge A B the ray from the
** origin along D passes.  Exact, so that an edge shared by two
** triangles gives them opposite signs and no ray slips between
** (watertight).  First with the cross product floored to units of 2^16
** (v3_cross, |A x B| < 2^47): D . (A x B) = S 2^16 + R, S the exact sum
** D . floor(A x B / 2^16) and 0 <= |R| < 3 2^40, so S decides when
** |S| >= 2^26; else with its 47 bits split at 2^16 (two exact sums). */
static int edge_side(v3 D, v3 A, v3 B)
{
  v3 cr = v3_cross(A, B);
  zb_i32 h[3], l[3], s1;
  fx_acc hs, ls;
  int k;
  fx_acc_zero(&hs);
  fx_acc_mul(&hs, D.x, cr.x, 0);
  fx_acc_mul(&hs, D.y, cr.y, 0);
  fx_acc_mul(&hs, D.z, cr.z, 0);
  if (!acc_small(&hs)) return acc_sign(&hs);
  cross_split(A.y, B.z, A.z, B.y, &h[0], &l[0]);
  cross_split(A.z, B.x, A.x, B.z, &h[1], &l[1]);
  cross_split(A.x, B.y, A.y, B.x, &h[2], &l[2]);
  fx_acc_zero(&hs);
  fx_acc_zero(&ls);
  for (k = 0; k < 3; k++) {
    zb_i32 d = k == 0 ? D.x : k == 1 ? D.y : D.z;
    fx_acc_mul(&hs, d, h[k], 0);                /* < 2^24 2^31: exact */
    fx_acc_mul(&ls, d, l[k], 0);                /* < 2^40 */
  }
  /* D.(A x B) = hs 2^16 + ls, |ls| < 2^42: hs decides when |hs| >= 2^26,
  ** else the sum is formed (|hs 2^16| < 2^42) */
  if (!acc_small(&hs)) return acc_sign(&hs);
  s1 = fx_s32(hs.lo);
  fx_acc_mul(&ls, s1, 0x10000L, 0);
  return acc_sign(&ls);
}

/* The ray from P along D (the segment to its end point E): its direction
** kept below 2^24 (halved until it is: the same ray for every triangle). */
typedef struct shd_seg { v3 P, E, D; int tri; } shd_seg;

/* On which side of each edge of triangle k (edge e joins v[e] and
** v[e + 1]) the ray passes: s[e] = sign of D . (A x B); 1 when it passes
** inside k (all of one sign, edges included). */
static int ray_tri(const shd_cube *c, int k, const shd_seg *g, int *s)
{
  const tess_vert *V = c->m->verts;
  const int *tv = c->m->tris[k].v;
  v3 A = offset(V[tv[0]].p, g->P), B = offset(V[tv[1]].p, g->P), C = offset(V[tv[2]].p, g->P);
  s[0] = edge_side(g->D, A, B);
  s[1] = edge_side(g->D, B, C);
  s[2] = edge_side(g->D, C, A);
  return (s[0] >= 0 && s[1] >= 0 && s[2] >= 0) || (s[0] <= 0 && s[1] <= 0 && s[2] <= 0);
}

/* Does the segment cross k's plane, P farther than SHD_EPS from it (no
** acne from P's own or a coplanar surface)? */
static int crosses(const shd_cube *c, int k, const shd_seg *g)
{
  const tess_tri *t = &c->m->tris[k];
  fx sp = fx_sub(v3_dot(t->n, g->P), t->d), se = fx_sub(v3_dot(t->n, g->E), t->d);
  return sp > SHD_EPS ? se < 0 : sp < -SHD_EPS ? se > 0 : 0;
}

/* Does P lie within SHD_EPS of k's plane? */
static int coplanar(const shd_cube *c, int k, const shd_seg *g)
{
  const tess_tri *t = &c->m->tris[k];
  fx sp = fx_sub(v3_dot(t->n, g->P), t->d);
  return sp <= SHD_EPS && sp >= -SHD_EPS;
}

/* Do triangles a and b share a vertex? */
static int adjacent(const tess_mesh *m, int a, int b)
{
  const int *u = m->tris[a].v, *v = m->tris[b].v;
  int i;
  for (i = 0; i < 3; i++)
    if (u[i] == v[0] || u[i] == v[1] || u[i] == v[2]) return 1;
  return 0;
}

/* Is triangle id one to try: not tried yet (seen[0 .. *ns), which it
** joins while there is room), not P's own triangle nor one touching it? */
/* (48: a bound on the ids remembered, not a derived size; past it an id
** may be tried again, which costs time only: walks stop at SHD_WALK) */
#define SHD_SEEN 48
static int try_id(const shd_cube *c, long id, int tri, long *seen, int *ns)
{
  int k;
  for (k = 0; k < *ns; k++) if (seen[k] == id) return 0;
  if (*ns < SHD_SEEN) seen[(*ns)++] = id;
  return tri < 0 || (id != tri && !adjacent(c->m, (int)id, tri));
}

/* From triangle k (try_id), a walk over the mesh towards the ray: where
** the ray passes outside an edge, to the triangle across it, at most
** SHD_WALK steps.  The edge it came in by tells which side is inside
** (the first triangle: the sign two of its edges share); it leaves by
** another.  A sliver that covers no texel centre (a curved occluder's
** silhouette seen edge-on) is found from a neighbour that does.  1 when
** a triangle the ray passes through blocks the segment. */
#define SHD_WALK 12
static int neighbour(const tess_mesh *m, int *adj, long t, int e);
static int mesh_walk(shd_cube *c, long k, const shd_seg *g, long *seen, int *ns)
{
  int *adj;
  int step, e, in = -1, s[3], o, x;
  if (!c->adj) return 0;
  if (!*c->adj && !(*c->adj = shd_adjacency(c->m))) { c->oom = 1; return 0; }
  adj = *c->adj;
  for (step = 0; step < SHD_WALK; step++) {
    if (step > 0 && !try_id(c, k, g->tri, seen, ns)) return 0;
    if (ray_tri(c, (int)k, g, s)) return crosses(c, (int)k, g);
    o = in >= 0 && s[in] ? s[in] : s[0] + s[1] + s[2] >= 0 ? 1 : -1;
    for (e = 0; e < 3 && (e == in || s[e] * o >= 0); e++) {}
    if (e == 3 || (x = neighbour(c->m, adj, k, e)) < 0) return 0;
    /* the entry edge of x: the one back to k */
    for (in = 0; in < 2 && neighbour(c->m, adj, x, in) != k; in++) {}
    k = x;
  }
  return 0;
}

/* The exact answer where the texels disagree: is the segment P E
** blocked by a triangle stored in the 3 x 3 texels around (i, j), not P's
** own triangle tri nor one touching it?  Those that cross the segment's
** plane are tried first; then walks (mesh_walk) from those that hold
** something nearer than P (code above lo), not in P's plane, where a
** sliver of an occluder may pass.  An id is the triangle's index mod
** 2^16: every triangle of it is tried (one, unless the mesh has more than
** 2^16); a blocker found is a true one anyway. */
static int exact_lit(shd_cube *c, int f, int i, int j, const shd_seg *g, unsigned lo)
{
  long seen[SHD_SEEN], start[9], id;   /* start: one walk a texel */
  int ns = 0, nst = 0, a, b, s[3];
  c->exact++;
  for (b = j - 1; b <= j + 1; b++) {
    if (b < 0 || b >= c->n) continue;
    for (a = i - 1; a <= i + 1; a++) {
      long o = (long)b * c->n + a;
      if (a < 0 || a >= c->n || c->depth[f][o] == 0) continue;
      for (id = c->tri[f][o]; id < c->m->ntris; id += 0x10000L) {
        if (!try_id(c, id, g->tri, seen, &ns)) continue;
        if (crosses(c, (int)id, g) && ray_tri(c, (int)id, g, s)) {
          c->blocked++;
          return 0;
        }
        if (c->depth[f][o] > lo && nst < 9 && !coplanar(c, (int)id, g)) start[nst++] = id;
      }
    }
  }
  ns = 0;
  for (a = 0; a < nst; a++)
    if (try_id(c, start[a], g->tri, seen, &ns) && mesh_walk(c, start[a], g, seen, &ns)) {
      c->blocked++;
      return 0;
    }
  return 1;
}

/* (shd.h) One block: the neighbour across each triangle edge (3 a
** triangle, -2 until asked: neighbour() finds it), then the triangles at
** each vertex (inc[start[v] .. start[v + 1])), start. */
int *shd_adjacency(const tess_mesh *m)
{
  long nt3 = (long)m->ntris * 3, k;
  int *adj = (int *)plat_alloc(((unsigned long)nt3 * 2 + (unsigned long)m->nverts + 2) * sizeof(int));
  int *inc, *start, t, v;
  if (!adj) return 0;
  inc = adj + nt3;
  start = inc + nt3;
  for (k = 0; k < nt3; k++) adj[k] = -2;
  for (v = 0; v <= m->nverts; v++) start[v] = 0;
  for (t = 0; t < m->ntris; t++)
    for (v = 0; v < 3; v++) start[m->tris[t].v[v] + 1]++;
  for (v = 0; v < m->nverts; v++) start[v + 1] += start[v];
  for (t = 0; t < m->ntris; t++)
    for (v = 0; v < 3; v++) inc[start[m->tris[t].v[v]]++] = t;
  for (v = m->nverts; v > 0; v--) start[v] = start[v - 1];
  start[0] = 0;
  return adj;
}

/* The neighbour of triangle t across its edge e (v[e], v[e + 1]): another
** triangle at v[e] that has v[e + 1]; -1 if none.  Found once. */
static int neighbour(const tess_mesh *m, int *adj, long t, int e)
{
  const int *inc = adj + (long)m->ntris * 3, *start = inc + (long)m->ntris * 3;
  const int *tv = m->tris[t].v;
  int a = tv[e], b = tv[(e + 1) % 3], x;
  if (adj[t * 3 + e] != -2) return adj[t * 3 + e];
  adj[t * 3 + e] = -1;
  for (x = start[a]; x < start[a + 1]; x++) {
    const int *u = m->tris[inc[x]].v;
    if (inc[x] != t && (u[0] == b || u[1] == b || u[2] == b)) {
      adj[t * 3 + e] = inc[x];
      break;
    }
  }
  return adj[t * 3 + e];
}

int shd_neighbour(const tess_mesh *m, int *adj, int t, int e)
{
  return neighbour(m, adj, t, e);
}

/* Is the light behind P's own facet, seen from the side its (Phong)
** normal n lights?  Then P lies in the band by a curved surface's
** terminator that the facets cannot resolve: the biased depth test
** keeps it lit as the smooth surface is. */
static int behind_facet(const shd_cube *c, const v3 *P, int tri, const v3 *n)
{
  const tess_tri *t;
  fx sl, sn;
  if (tri < 0 || !n) return 0;
  t = &c->m->tris[tri];
  sl = v3_dot(t->n, v3_sub(c->pos, *P));
  sn = v3_dot(t->n, *n);
  return sn >= 0 ? sl <= 0 : sl >= 0;
}

/* The texel at (i, j) clamped to face f: its offset. */
static long texel_at(const shd_cube *c, int i, int j)
{
  if (i < 0) i = 0;
  if (i >= c->n) i = c->n - 1;
  if (j < 0) j = 0;
  if (j >= c->n) j = c->n - 1;
  return (long)j * c->n + i;
}

/* (shd.h) Where the four texel centres around (u, v) of face f do not all hold a
** surface at P's depth or farther (code <= lo): the texels' classes, 0
** lit (code <= lo, or P's own triangle), 2 in shadow (nearer than P by
** more than the bias at P's incidence), 1 between.  All 2: in shadow;
** some 1 or a mix: the exact test. */
int shd_lit_edge(shd_cube *c, int f, fx u, fx v, const v3 *P, zb_i32 z,
                 fx cosi, int tri, const v3 *n, const v3 *end, unsigned lo)
{
  const unsigned short *d = c->depth[f];
  const unsigned short *ids = c->tri[f];
  unsigned hi;
  long o;
  int i = (int)fx_floor(u - FX_HALF), j = (int)fx_floor(v - FX_HALF), k, nl = 0, ns = 0;
  int own = c->ids_unique ? tri : -1, prim = tri >= 0 ? TESS_SURF(c->m, &c->m->tris[tri]) : -1;
  shd_seg g;
  hi = encode(fx_muldiv(bias_limit(c, cosi <= FX_ONE / 8 ? FX_INT(8) : fx_recip(cosi)),
                        FX_Q_ONE, z));
  for (k = 0; k < 4; k++) {
    o = texel_at(c, i + (k & 1), j + (k >> 1));
    /* P's own surface: its triangle, or another of its surface
    ** (TESS_SURF: its primitive, or its joined reflector) within the bias
    ** (a curved surface's next facet, or the next patch's) */
    if (d[o] <= lo || ids[o] == own || (own >= 0 && d[o] <= hi && TESS_SURF(c->m, &c->m->tris[ids[o]]) == prim))
      nl++;
    else if (d[o] > hi)
      ns++;
  }
  if (nl == 4) return 1;
  if (ns == 4) return 0;
  o = texel_at(c, (int)fx_floor(u), (int)fx_floor(v));
  if (behind_facet(c, P, tri, n))      /* the biased verdict of P's texel */
    return d[o] <= hi || ids[o] == own;
  g.P = *P; g.E = end ? *end : c->pos; g.tri = tri;
  g.D = v3_sub(g.E, g.P);
  while (v3_maxabs(g.D) >= 2 * DLIM)
    g.D = v3_make(fx_sar(g.D.x, 1), fx_sar(g.D.y, 1), fx_sar(g.D.z, 1));
  return exact_lit(c, f, (int)(o % c->n), (int)(o / c->n), &g, lo);
}

int shd_lit(shd_cube *c, const v3 *P, fx cosi, int tri, const v3 *n,
            const v3 *end)
{
  v3 cam;
  int f = rast_cube_dir(v3_sub(*P, c->pos), &cam), i, j, m = c->n - 1, own;
  const unsigned short *r0, *r1;
  unsigned lo;
  fx u, v;
  if (cam.z <= 0 || !shd_face(c, f)) return 1;
  own = c->ids_unique ? tri : -1;
  rast_cube_uv(&c->face[f], cam, &u, &v);
  /* the 2 x 2 texel centres around (u, v): P is lit when none holds a
  ** surface nearer than P by more than the least bias lim_lo (the code
  ** compared: code <= encode(x) exactly when the stored q <= x) or is P's
  ** own triangle; by the face's border, the texels clamped into it */
  i = (int)fx_floor(u - FX_HALF);
  j = (int)fx_floor(v - FX_HALF);
  lo = encode(fx_muldiv(c->lim_lo, FX_Q_ONE, cam.z));
  if ((unsigned)i < (unsigned)m && (unsigned)j < (unsigned)m) {
    long o = (long)j * c->n + i;
    const unsigned short *t0 = c->tri[f] + o, *t1 = t0 + c->n;
    r0 = c->depth[f] + o;
    r1 = r0 + c->n;
    if ((r0[0] <= lo || t0[0] == own) && (r0[1] <= lo || t0[1] == own) &&
        (r1[0] <= lo || t1[0] == own) && (r1[1] <= lo || t1[1] == own)) return 1;
  }
  return shd_lit_edge(c, f, u, v, P, cam.z, cosi, tri, n, end, lo);
}
