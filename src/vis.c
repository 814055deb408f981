/*
** vis.c -- the camera's visibility pass (see vis.h): a depth and a
** triangle per pixel, with the exact rule for triangles that cover a
** pixel centre only by the snapping of their vertices.
*/
#include "vis.h"
#include "cube.h"
#include "plat.h"

/* The camera's visibility pass: nearest q wins, the triangle id is kept,
** but for one thing.  Vertices are snapped to 1/16 pixel, depths are the
** exact planes: so a pixel centre within 1/16 pixel outside a triangle's
** edge may be covered by it, and that triangle's plane may be nearer
** there than the surface really seen (issue 14 item 6: room's blue block,
** whose back face, seen from inside, covered centres a hair above the
** top-back edge, where its plane is in front of the top's; it won them
** and was shaded on its unlit side, a black speck).  Exact rule: if
** triangle W is nearer than L at a pixel but lies wholly behind L's plane
** (as the eye sees it), W's point there is in front of L's plane, so it
** is not on W: W covers the pixel only by the snapping, and L wins.  The
** test (behind) is made only where the two depths differ by at most
** what 1/16 pixel of the two planes' slopes gives (near), so that it
** costs nothing where triangles overlap far apart. */
typedef struct vis_ctx {
  rnd_ctx *r;
  zb_i32 *tol;      /* per triangle + 1 ([-1]: none): q per 1/16 pixel */
  int last;         /* the triangle whose tol is tn                     */
  zb_i32 tn;
  zb_i32 tmax;      /* the largest tol so far                           */
} vis_ctx;

#define VIS_TOLMAX ((zb_i32)1 << 26)
#define VIS_EPS (FX_ONE / 256)    /* a vertex in a plane: rounding's part */

/* |L kdm| / 2^(ksh + 4): a depth slope's q over 1/16 pixel, at most
** VIS_TOLMAX. */
static zb_i32 vis_slope(zb_i32 L, zb_i32 kdm, int ksh)
{
  zb_u32 h, l;
  int s = ksh + 4;
  fx_mul64(L, kdm, &h, &l);
  if (h & 0x80000000UL) {                       /* negate h:l */
    l = (~l + 1) & 0xFFFFFFFFUL;
    h = (~h + (l == 0 ? 1 : 0)) & 0xFFFFFFFFUL;
  }
  if (s < 38 && h >= (zb_u32)1 << (s - 6)) return VIS_TOLMAX;
  if (s >= 32) return (zb_i32)(h >> (s - 32));
  return (zb_i32)((((h << (32 - s)) & 0xFFFFFFFFUL) | (l >> s)) & 0xFFFFFFFFUL);
}

/* Triangle b lies wholly behind triangle a's plane as the eye sees it:
** no vertex in front of it, one behind (by more than rounding). */
static int behind(const rnd_ctx *r, int a, int b)
{
  const tess_tri *A, *B;
  fx e, s;
  int j, far = 0;
  if (a < 0 || b < 0) return 0;
  A = &r->mesh.tris[a];
  B = &r->mesh.tris[b];
  e = fx_sub(v3_dot(A->n, r->cam.eye), A->d);
  if (fx_abs(e) <= VIS_EPS) return 0;
  for (j = 0; j < 3; j++) {
    s = fx_sub(v3_dot(A->n, r->mesh.verts[B->v[j]].p), A->d);
    if (e < 0) s = fx_sub(0, s);               /* > 0: the eye's side */
    if (s > VIS_EPS) return 0;
    if (s < -VIS_EPS) far = 1;
  }
  return far;
}

/* A pixel whose depth z and triangle *t the span's (q, triangle tri, q
** per 1/16 pixel tn) may be near: the exact band, and behind there. */
static void vis_near(const vis_ctx *c, zb_i32 *z, int *t, zb_i32 q, int tri,
                     zb_i32 tn)
{
  zb_i32 T = tn + c->tol[*t];
  if (q > *z ? q > *z + T || !behind(c->r, *t, tri)
             : *z <= q + T && behind(c->r, tri, *t)) {
    *z = q; *t = tri;
  }
}

static void vis_span(const rast_poly *p, int y, int x0, int x1)
{
  vis_ctx *c = (vis_ctx *)p->ctx;
  rnd_ctx *r = c->r;
  zb_i32 *zq = r->zq + (long)y * r->o.w;
  int *zt = r->ztri + (long)y * r->o.w;
  zb_i32 q, B, dq = p->dq;
  int x, tri = p->tri;
  if (tri != c->last) {
    zb_i32 t = p->steep ? VIS_TOLMAX : vis_slope(p->Lx, p->kdm, p->ksh);
    if (t < VIS_TOLMAX) t += vis_slope(p->Ly, p->kdm, p->ksh);
    /* and the steps of dq, 1 unit a pixel at most */
    t += r->o.w + 2;
    c->tn = t < VIS_TOLMAX ? t : VIS_TOLMAX;
    c->tol[tri] = c->tn;
    if (c->tn > c->tmax) c->tmax = c->tn;
    c->last = tri;
  }
  /* beyond B = tn + the largest tol so far, no pixel is near */
  B = c->tn + c->tmax;
  for (x = x0, q = rast_q(p, x0, y);; q += dq) {
    zb_i32 z = zq[x];
    ZB_CHECK(q >= -RAST_QSLACK && q <= RAST_QMAX + RAST_QSLACK);
    if (q > z + B) { zq[x] = q; zt[x] = tri; }
    else if (z <= q + B) vis_near(c, zq + x, zt + x, q, tri, c->tn);
    if (++x >= x1) break;
  }
}

/* 0 on out of memory. */
int vis_pass(rnd_ctx *r)
{
  long k, np = (long)r->o.w * r->o.h;
  vis_ctx c;
  c.r = r;
  c.tol = (zb_i32 *)plat_alloc(((unsigned long)r->mesh.ntris + 1) * sizeof(zb_i32));
  if (!c.tol) return 0;
  c.tol[0] = 0;
  c.tol++;
  c.last = -1;
  c.tn = c.tmax = 0;
  for (k = 0; k < np; k++) { r->zq[k] = 0; r->ztri[k] = -1; }
  cube_scan(&r->cam, 0, 0, &r->mesh, 1, 0, vis_span, &c, 0);
  plat_free(c.tol - 1);
  r->st.spans = r->cam.nspans;
  r->st.edgeon = r->cam.nedgeon;
  return 1;
}
