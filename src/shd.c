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
** texel is coded only when q passes the lower bound of what is there. */
static void depth_span(const rast_poly *p, int y, int x0, int x1)
{
  depth_ctx *c = (depth_ctx *)p->ctx;
  unsigned short *row = c->buf + (long)y * c->n;
  zb_i32 q;
  unsigned long w = 0;
  int x;
  for (x = x0, q = rast_q(p, x0, y);; q += p->dq) {
    unsigned old = row[x];
    ZB_CHECK(q >= -RAST_QSLACK && q <= RAST_QMAX + RAST_QSLACK);
    if (old == 0 || q > shd_decode(old)) {   /* (code 0 is q 0) */
      unsigned code = encode(q);
      if (code > old) { row[x] = (unsigned short)code; w++; }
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
  c->lim_lo = bias_limit(c, 0);
  c->lim_hi = bias_limit(c, FX_INT(8));
  for (f = 0; f < 6; f++) {
    c->depth[f] = 0;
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
  c->depth[f] = (unsigned short *)plat_alloc((unsigned long)c->n * c->n * 2);
  if (!c->depth[f]) { c->oom = 1; return 0; }
  memset(c->depth[f], 0, (size_t)c->n * c->n * 2);
  dc.buf = c->depth[f]; dc.n = c->n; dc.w = 0;
  cube_scan(&c->face[f], c->oc, f, m, 0, 0, depth_span, &dc, 0);
  c->written += dc.w;
  return 1;
}

void shd_free(shd_cube *c)
{
  int f;
  for (f = 0; f < 6; f++) { plat_free(c->depth[f]); c->depth[f] = 0; }
  plat_free(c->oc);
  c->oc = 0;
}

int shd_lit(shd_cube *c, const v3 *P, fx cosi)
{
  v3 cam;
  int f = rast_cube_dir(v3_sub(*P, c->pos), &cam), i, j;
  zb_i32 qs, qz;
  fx u, v;
  if (cam.z <= 0 || !shd_face(c, f)) return 1;
  rast_cube_uv(&c->face[f], cam, &u, &v);
  i = (int)fx_floor(u);
  j = (int)fx_floor(v);
  if (i < 0) i = 0;
  if (i >= c->n) i = c->n - 1;
  if (j < 0) j = 0;
  if (j >= c->n) j = c->n - 1;
  qs = shd_decode(c->depth[f][(long)j * c->n + i]);
  if (qs == 0) return 1;
  /* stored nearer than P by more than the bias: q_s * z_P > near (1+rel);
  ** the limit lies between those of tn = 0 and 8, so only a depth
  ** between the two needs this pixel's */
  qz = fx_mulshift(qs, cam.z, 30);
  if (qz <= c->lim_lo) return 1;
  if (qz > c->lim_hi) return 0;
  return qz <= bias_limit(c, cosi <= FX_ONE / 8 ? FX_INT(8) : fx_recip(cosi));
}
