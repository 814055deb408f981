/*
** rcv.c -- reflected light at the eye's resolution (see rcv.h).
*/
#include "rcv.h"
#include "plat.h"

/* A splat's box: the ellipse's image-space semi-axes are clamped to
** RCV_MAXSIDE pixels (cost; the flux is kept whatever the shape). */
#define RCV_MAXSIDE 32
#define RCV_MAXBOX (RCV_MAXSIDE + 2)
#define RCV_ELIM FX_INT(RCV_MAXSIDE / 2)   /* rcv_extent's clamp */
/* A pixel's visible point is on the receiver's plane when its depth is
** within 1/2^RCV_QTOL of the plane's along the pixel's ray. */
#define RCV_QTOL 6
/* The kernel, chosen by measurement (bench/planar.sh's errors against
** zref on scenes/, 2026-12-18): (1 - x^T C^-1 x)^3 over the beam's
** ellipse grown RCV_GROW / 8 times, widened by a disc of RCV_PIX / 16
** pixels.  The beam's ellipse (lp.c) has the sample's spacing as its
** radius, and the sum of such kernels over a square grid of samples
** ripples: 1 - r^2 at radius 1 (the maps' kernel) by -34% .. +31% (a
** moire at the pixels, which the maps hide under a texel), its square at
** 1.5 by +-3%, its cube at 1.75 by +-0.6% with about the same spread
** (variance R^2 / 2 (k + 2) an axis).  The cube at 1.75 was the best of
** those tried (1 .. 2 times; 1 - r^2, squared, cubed; widened by 1/4 ..
** 3/2 pixels or 1/4 .. 1 map texel: a texel blurs the dish's disc edge
** again, wider kernels spill past it, narrower ones ripple).  3/4 pixel
** is the least that always reaches a pixel centre (at most 0.71 pixels
** away), so no sample is lost. */
#define RCV_GROW 14
#define RCV_PIX 12
/* The gate (rcv_gate): the beam's ellipse times RCV_GATE / 16.  Its
** square of side a (the sample's share of the lit mirror) fits in the
** disc of radius a / sqrt 2 (11.3 / 16) whatever its turn, so such discs
** around a grid of samples leave no gap; a little more keeps the corners
** where four footprints meet covered when the samples are not a perfect
** grid (neighbours' footprints differ, blocks of two sizes meet, a block
** at an occlusion edge is aimed at its lit cells' centroid).  Measured on
** scenes/ (2026-12-18, against zref): at 11.3 the lit interior of cap,
** cup and paper had pixels outside every gate (the nearest gate at up to
** 1.13 times its radius; caustic error +0.17, +0.01, +0.05 points), at
** 12 none (the caustic errors as before within 0.02 points); each 1/16
** more gives back some of the spill (dish's direct error 0.47% at 12,
** 0.49% at 13, 0.60% at 14, 0.80% at 16). */
#define RCV_GATE 12

/* The next generation of the receiver normal's dot products (rcv.h):
** every kept one stale; at the counter's wrap (0 skipped: a never-set
** column's mark), all cleared. */
static void rcv_regen(rcv_buf *b)
{
  int k;
  b->gen = (b->gen + 1) & 0xFFFFFFFFUL;
  if (b->gen == 0) b->gen = 1;
  if (b->gen != 1) return;
  for (k = 0; k < b->w; k++) b->gcol[k] = 0;
  for (k = 0; k < b->h; k++) b->grow[k] = 0;
}

rcv_buf *rcv_new(const tess_mesh *m, const rast_view *cam, const zb_i32 *zq,
                 const int *ztri, const v3 *col, const v3 *row, int w, int h,
                 int grey, int n0)
{
  rcv_buf *b = (rcv_buf *)plat_alloc(sizeof(rcv_buf));
  long k, nt;
  if (!b) return 0;
  b->m = m; b->cam = cam; b->zq = zq; b->ztri = ztri; b->col = col; b->row = row;
  b->w = w; b->h = h;
  b->tw = (w + RCV_T - 1) >> RCV_T_LOG2; b->th = (h + RCV_T - 1) >> RCV_T_LOG2;
  b->nch = grey ? 1 : 3;
  b->n0 = n0 < 1 ? 1 : n0;
  b->k = fx_div(cam->f, FX_INT(b->n0));
  b->k = fx_add(b->k, b->k);
  /* |x / z| beyond which a hit and its splat (RCV_MAXSIDE pixels at
  ** most) lie off the picture whatever the principal point: (w + h +
  ** RCV_MAXSIDE) / f exceeds every pixel's |x / z| plus a splat */
  b->tlim = fx_div(FX_INT(w + h + RCV_MAXSIDE), cam->f);
  b->elim = fx_div(FX_INT(RCV_MAXSIDE / 2), cam->f);
  b->gk = fx_div(FX_INT(8) / 16 * RCV_GATE, FX_INT(RCV_GROW));
  b->oom = 0;
  b->splats = b->pixels = b->missed = 0;
  nt = (long)b->tw * b->th;
  b->tile = (fx **)plat_alloc((unsigned long)nt * sizeof(fx *));
  if (b->tile) for (k = 0; k < nt; k++) b->tile[k] = 0;
  b->cov = (unsigned char *)plat_alloc(RCV_COV_BYTES(w, h));
  b->mcol = (fx *)plat_alloc((unsigned long)w * sizeof(fx));
  b->mrow = (fx *)plat_alloc((unsigned long)h * sizeof(fx));
  b->gcol = (zb_u32 *)plat_alloc((unsigned long)w * sizeof(zb_u32));
  b->grow = (zb_u32 *)plat_alloc((unsigned long)h * sizeof(zb_u32));
  b->ww = (fx *)plat_alloc((unsigned long)RCV_MAXBOX * RCV_MAXBOX * sizeof(fx));
  b->at = (fx **)plat_alloc((unsigned long)RCV_MAXBOX * RCV_MAXBOX * sizeof(fx *));
  if (!b->tile || !b->ww || !b->at || !b->cov || !b->mcol || !b->mrow || !b->gcol || !b->grow) {
    rcv_free(b);
    return 0;
  }
  b->cmh = v3_make(0, 0, 0);                /* no receiver yet */
  b->gen = 0;
  rcv_regen(b);
  for (k = 0; k < (long)RCV_COV_BYTES(w, h); k++) b->cov[k] = 0;
  return b;
}

static void rcv_drop(rcv_buf *b)
{
  long k, nt = (long)b->tw * b->th;
  for (k = 0; k < nt; k++) { plat_free(b->tile[k]); b->tile[k] = 0; }
}

void rcv_free(rcv_buf *b)
{
  if (!b) return;
  if (b->tile) rcv_drop(b);
  plat_free(b->tile); plat_free(b->ww); plat_free(b->at); plat_free(b->cov);
  plat_free(b->mcol); plat_free(b->mrow); plat_free(b->gcol); plat_free(b->grow);
  plat_free(b);
}

int rcv_on(const rcv_buf *b)
{
  return b && !b->oom;
}

/* Pixel (x, y)'s tile and its offset there. */
static long rcv_tile(const rcv_buf *b, int x, int y, long *off)
{
  *off = (((long)(y & (RCV_T - 1)) << RCV_T_LOG2) + (x & (RCV_T - 1))) * b->nch;
  return (long)(y >> RCV_T_LOG2) * b->tw + (x >> RCV_T_LOG2);
}

/* Pixel (x, y)'s channels, its tile made (zeroed) if it has none; NULL
** when out of memory (the buffer is dropped). */
static fx *rcv_pix(rcv_buf *b, int x, int y)
{
  long off, t = rcv_tile(b, x, y, &off), k, n;
  fx *p = b->tile[t];
  if (!p) {
    n = (long)RCV_T * RCV_T * b->nch;
    p = (fx *)plat_alloc((unsigned long)n * sizeof(fx));
    if (!p) { b->oom = 1; rcv_drop(b); return 0; }
    for (k = 0; k < n; k++) p[k] = 0;
    b->tile[t] = p;
  }
  return p + off;
}

/* a / z times f, the image-space extent of a world length a at depth z,
** clamped to RCV_MAXSIDE / 2 pixels without counting an overflow. */
static fx rcv_extent(const rcv_buf *b, fx a, fx z)
{
  fx t, lim = RCV_ELIM;
  if (fx_abs(a) / 256 >= z) return a < 0 ? -lim : lim;
  t = fx_div(a, z);
  if (fx_abs(t) >= b->elim) return t < 0 ? -lim : lim;
  t = fx_mul(b->cam->f, t);
  return t < -lim ? -lim : t > lim ? lim : t;
}

/* rcv_extent by fz = f / z: a fz, clamped the same way (|a| >= alim = z
** RCV_MAXSIDE / 2 f: clamped before the product could overflow) */
static fx rcv_fz(fx fz, fx a, fx alim)
{
  fx lim = RCV_ELIM;
  if (fx_abs(a) >= alim) return a < 0 ? -lim : lim;
  a = fx_mul(fz, a);
  return a < -lim ? -lim : a > lim ? lim : a;
}

/* a - b, saturated without touching the overflow count (rcv_extent
** clamps what it gives at a few pixels anyway) */
static fx rcv_sub(fx a, fx b)
{
  if (b < 0 && a > FX_MAX + b) return FX_MAX;
  if (b > 0 && a < FX_MIN + b) return FX_MIN;
  return a - b;
}

/* The splat's ellipse in pixels around the hit (cam, in the camera's
** frame; ux, uy its x / z and y / z): C = E1 E1^T + E2 E2^T + w^2 I, E1,
** E2 (returned in E) the semi-axes pe projected and grown (RCV_GROW), w
** RCV_PIX; returned as C^-1's entries ixx, ixy, iyy (x^T C^-1 x = ixx x^2
** + 2 ixy x y + iyy y^2) and the box's half-sides. */
static void rcv_ellipse(const rcv_buf *b, v3 cam, fx ux, fx uy, const v3 *pe,
                        fx *inv, fx *hx, fx *hy, fx E[2][2])
{
  const rast_view *c = b->cam;
  fx Cxx, Cyy, Cxy, sc2, det, wd = FX_ONE / 16 * RCV_PIX, fz, alim;
  int k;
  wd = fx_mul(wd, wd);
  /* f / z once, where it fits (else rcv_extent's division each time);
  ** a length of alim or more at depth z is clamped */
  fz = cam.z > c->f / 8192 ? fx_div(c->f, cam.z) : 0;
  alim = fx_mul(b->elim, cam.z);
  for (k = 0; k < 2; k++) {
    v3 d = v3_scale(v3_make(v3_dot(pe[k], c->right), v3_dot(pe[k], c->down),
                            v3_dot(pe[k], c->fwd)), FX_ONE / 8 * RCV_GROW);
    /* d(sx) = f (d.x - (x / z) d.z) / z */
    fx ax = rcv_sub(d.x, fx_mul(ux, d.z)), ay = rcv_sub(d.y, fx_mul(uy, d.z));
    E[k][0] = fz ? rcv_fz(fz, ax, alim) : rcv_extent(b, ax, cam.z);
    E[k][1] = fz ? rcv_fz(fz, ay, alim) : rcv_extent(b, ay, cam.z);
  }
  Cxx = fx_mul(E[0][0], E[0][0]) + fx_mul(E[1][0], E[1][0]) + wd;
  Cyy = fx_mul(E[0][1], E[0][1]) + fx_mul(E[1][1], E[1][1]) + wd;
  Cxy = fx_mul(E[0][0], E[0][1]) + fx_mul(E[1][0], E[1][1]);
  *hx = fx_sqrt(Cxx); *hy = fx_sqrt(Cyy);
  if (*hx > FX_INT(RCV_MAXSIDE / 2)) *hx = FX_INT(RCV_MAXSIDE / 2);
  if (*hy > FX_INT(RCV_MAXSIDE / 2)) *hy = FX_INT(RCV_MAXSIDE / 2);
  /* scaled by the largest diagonal first: det cannot overflow */
  sc2 = Cxx > Cyy ? Cxx : Cyy;
  Cxy = fx_div(Cxy, sc2);
  if (Cxx == sc2) { Cxx = FX_ONE; Cyy = fx_div(Cyy, sc2); }   /* x / x is 1 */
  else { Cyy = FX_ONE; Cxx = fx_div(Cxx, sc2); }
  det = fx_mul(Cxx, Cyy) - fx_mul(Cxy, Cxy);
  if (det < FX_ONE / 4096) det = FX_ONE / 4096;
  det = fx_mul(det, sc2);
  inv[0] = fx_div(Cyy, det); inv[1] = -fx_div(Cxy, det); inv[2] = fx_div(Cxx, det);
}

/* A gate's rows are kept to at most RCV_GMAX (rcv_gate). */
#define RCV_GMAX_LOG2 9
#define RCV_GMAX (1 << RCV_GMAX_LOG2)

/* Is a 2^sh / |d| above RCV_GMAX (a >= 0, 0 <= sh <= 15)?  Shifted by
** the difference of the exponents, as rcv_gate tested a matrix entry and
** each row inline before. */
static int gate_over(fx a, int sh, fx d)
{
  if (sh <= RCV_GMAX_LOG2) return a / ((fx)1 << (RCV_GMAX_LOG2 - sh)) > fx_abs(d);
  return a * ((fx)1 << (sh - RCV_GMAX_LOG2)) > fx_abs(d);
}

/* The gate of a splat whose kernel semi-axes are E (the beam's ellipse
** grown, in pixels): conjugate semi-axes h1, h2 = E gk (RCV_GATE).  Pixel
** offset o is inside when s^2 + t^2 <= 1, (s, t) = H^-1 o, H = [h1 h2];
** g[0..3] are H^-1's rows.  1: the test; 0: no pixel centre inside (a
** zero area: a fold's line); 2: every pixel of the kernel (a semi-axis
** the image clamped: its shape is lost).  A row is scaled down to at
** most RCV_GMAX (a gate thinner than 1 / RCV_GMAX pixels is that thin),
** so that s and t cannot overflow. */
static int rcv_gate(const rcv_buf *b, fx E[2][2], fx *g)
{
  fx h[4], d, m = 0, lim = FX_INT(RCV_MAXSIDE / 2);
  int k, sh = 0;
  for (k = 0; k < 4; k++) {
    if (fx_abs(E[k >> 1][k & 1]) >= lim) return 2;
    h[k] = fx_mul(E[k >> 1][k & 1], b->gk);   /* h1 = (h[0], h[1]), h2 = (h[2], h[3]) */
    if (fx_abs(h[k]) > m) m = fx_abs(h[k]);
  }
  if (!m) return 0;
  /* small ones scaled up by 2^sh to at least half a pixel first: d keeps
  ** its bits */
  while (m < FX_HALF) { m *= 2; sh++; }
  if (sh) for (k = 0; k < 4; k++) h[k] *= (fx)1 << sh;
  d = fx_mul(h[0], h[3]) - fx_mul(h[2], h[1]);
  if (!d) return 0;
  /* rows (h2y, -h2x) / d and (-h1y, h1x) / d, times 2^sh */
  g[0] = h[3]; g[1] = -h[2]; g[2] = -h[1]; g[3] = h[0];
  /* |entry| 2^sh / |d| <= m 2^sh / |d| <= RCV_GMAX: one division */
  if (!gate_over(m, sh, d)) {
    fx q = fx_div(FX_ONE, d);
    for (k = 0; k < 4; k++) g[k] = fx_mul(g[k], q) * ((fx)1 << sh);   /* sh <= 15 */
    return 1;
  }
  for (k = 0; k < 4; k += 2) {            /* a thin gate: row by row */
    fx a = fx_abs(g[k]) > fx_abs(g[k + 1]) ? fx_abs(g[k]) : fx_abs(g[k + 1]);
    /* |row| 2^sh / |d| > RCV_GMAX: the row scaled to RCV_GMAX */
    if (gate_over(a, sh, d)) {
      g[k] = fx_div(g[k], a) * RCV_GMAX; g[k + 1] = fx_div(g[k + 1], a) * RCV_GMAX;
    } else {
      g[k] = fx_div(g[k], d) * ((fx)1 << sh); g[k + 1] = fx_div(g[k + 1], d) * ((fx)1 << sh);
    }
  }
  return 1;
}

/* Is offset (ox, oy) inside gate g (rcv_gate's 1)? */
static int rcv_in(const fx *g, fx ox, fx oy)
{
  fx s = fx_mul(g[0], ox) + fx_mul(g[1], oy), t;
  if (fx_abs(s) > FX_ONE) return 0;
  t = fx_mul(g[2], ox) + fx_mul(g[3], oy);
  if (fx_abs(t) > FX_ONE) return 0;
  return fx_mul(s, s) + fx_mul(t, t) <= FX_ONE;
}

/* Row oy of the ellipse x^T C^-1 x < 1 (inv: rcv_ellipse's) around sx:
** the columns *a .. *b of the box i0 .. i1 that can be inside (its
** span, rounded out); 0 when none.  A box under RCV_SPAN columns is
** scanned whole (the root costs more than it saves: dish.nff's boxes
** are 3 x 3 mostly). */
#define RCV_SPAN 6
static int rcv_span(const fx *inv, fx oy, fx sx, int i0, int i1, int *a, int *b)
{
  fx bq = fx_mul(inv[1], oy), disc, sq, lo, hi;
  *a = i0; *b = i1;
  if (i1 - i0 < RCV_SPAN) return 1;
  disc = fx_mul(bq, bq) - fx_mul(inv[0], fx_mul(inv[2], fx_mul(oy, oy)) - FX_ONE);
  if (disc <= 0) return 0;
  sq = fx_sqrt(disc);
  lo = -bq - sq; hi = -bq + sq;
  /* ox = i + 1/2 - sx in [lo, hi] / ixx (a wide row: the box) */
  if (fx_abs(lo) / 4096 >= inv[0] || fx_abs(hi) / 4096 >= inv[0]) return 1;
  lo = fx_div(lo, inv[0]); hi = fx_div(hi, inv[0]);
  if ((int)fx_floor(sx + lo - FX_HALF) > *a) *a = (int)fx_floor(sx + lo - FX_HALF);
  if ((int)fx_floor(sx + hi - FX_HALF) + 1 < *b) *b = (int)fx_floor(sx + hi - FX_HALF) + 1;
  return *a <= *b;
}

/* Pixel (i, j) (in the picture) against the receiver (surface surf, the
** plane at dcp from the eye along its normal, q = qk |m.d| on it; md =
** m.d of the pixel's ray; mh its unit normal): 1 its visible point is
** on the receiver or on another surface in the same plane (a floor of
** several polygons: the light goes on across their seams), 0 something
** nearer hides it, -1 neither (past the receiver's edge, or nothing
** there). */
static int rcv_sees(const rcv_buf *b, int i, int j, int surf, v3 mh, fx md,
                    fx dcp, fx qk)
{
  long o = (long)j * b->w + i;
  zb_i32 qp, dq;
  int t = b->ztri[o];
  if ((md < 0) != (dcp < 0) || md == 0) return -1;
  /* on the receiver's plane: the pixel's depth is the plane's */
  qp = fx_mul(qk, fx_abs(md));
  dq = b->zq[o] - qp;
  if (t < 0 || dq < -(qp >> RCV_QTOL)) return -1;          /* nothing, or beyond */
  if (dq > qp >> RCV_QTOL) return 0;
  if (TESS_SURF(b->m, &b->m->tris[t]) != surf &&
      v3_dot(b->m->tris[t].n, mh) < FX_ONE - FX_ONE / 256) return 0;
  return 1;
}

/* A box round the gate (rcv_gate), which is made only for a pixel in it
** that no gate covers yet: its half-sides *gx, *gy; the kernel's box
** when the image clamped a semi-axis (rcv_gate's 2). */
static void rcv_gbox(const rcv_buf *b, fx E[2][2], fx *gx, fx *gy)
{
  *gx = fx_abs(E[0][0]) + fx_abs(E[1][0]); *gy = fx_abs(E[0][1]) + fx_abs(E[1][1]);
  if (*gx >= RCV_ELIM || *gy >= RCV_ELIM) *gx = *gy = FX_INT(RCV_MAXBOX);
  else { *gx = fx_mul(*gx, b->gk); *gy = fx_mul(*gy, b->gk); }
}

/* Pixel o (offset ox, oy from the splat's centre) covered, if it is not
** yet and the splat's gate (made here at the first need: *gm -1 until
** then, g its rows) holds it. */
static void rcv_mark(rcv_buf *b, long o, fx ox, fx oy, fx E[2][2], fx *g, int *gm)
{
  int cm = 1 << (int)(o & 7);
  if (b->cov[o >> 3] & cm) return;
  if (*gm < 0) *gm = rcv_gate(b, E, g);
  if (*gm == 2 || (*gm && rcv_in(g, ox, oy))) b->cov[o >> 3] = (unsigned char)(b->cov[o >> 3] | cm);
}

/* The splat's flux val (nominal units of a map of face size n) into its
** nf pixels at[] by weights ww[] / wsum. */
static void rcv_add(rcv_buf *b, int nf, fx wsum, int n, const fx *val)
{
  fx vn[3], **at = b->at, *ww = b->ww;
  int i, ch;
  for (ch = 0; ch < b->nch; ch++)
    vn[ch] = n == b->n0 ? val[ch] : fx_muldiv(val[ch], b->n0 * b->n0, n * n);
  if (b->nch == 1)                  /* one rounding: vn ww / wsum */
    for (i = 0; i < nf; i++) at[i][0] = fx_add(at[i][0], fx_muldiv(vn[0], ww[i], wsum));
  else
    for (i = 0; i < nf; i++) {
      fx share = fx_div(ww[i], wsum), *p = at[i];
      for (ch = 0; ch < 3; ch++) p[ch] = fx_add(p[ch], fx_mul(vn[ch], share));
    }
  b->pixels += (unsigned long)nf;
}

void rcv_splat(rcv_buf *b, int tri, v3 H, v3 mh, const v3 *pe, int n,
               const fx *val)
{
  const rast_view *c = b->cam;
  v3 cam;
  fx inv[3], hx, hy, sx, sy, dcp, qk, wsum = 0, *ww = b->ww;
  fx rowm[RCV_MAXBOX], colq[RCV_MAXBOX], E[2][2], g[4], gbx, gby;
  fx **at = b->at;
  int i, j, i0, i1, j0, j1, nf = 0, surf, gm = -1;
  if (!rcv_on(b)) return;
  cam = rast_to_cam(c, H);
  if (cam.z <= c->near) return;
  dcp = v3_dot(mh, v3_sub(H, c->eye));         /* the plane's offset from the eye */
  if (fx_abs(dcp) <= c->near) return;           /* edge-on to the eye */
  qk = fx_qinv(c->near, fx_abs(dcp));           /* q = qk |m.dir| on the plane */
  b->splats++;
  /* far off the picture (|x / z| beyond tlim): nothing of it is seen */
  if (fx_abs(cam.x) / 1024 >= cam.z || fx_abs(cam.y) / 1024 >= cam.z ||
      fx_abs(sx = fx_div(cam.x, cam.z)) > b->tlim ||
      fx_abs(sy = fx_div(cam.y, cam.z)) > b->tlim) { b->missed++; return; }
  rcv_ellipse(b, cam, sx, sy, pe, inv, &hx, &hy, E);
  rcv_gbox(b, E, &gbx, &gby);
  sx = c->cx + fx_mul(c->f, sx);
  sy = c->cy + fx_mul(c->f, sy);
  i0 = (int)fx_floor(sx - hx); i1 = (int)fx_floor(sx + hx);
  j0 = (int)fx_floor(sy - hy); j1 = (int)fx_floor(sy + hy);
  if (i1 - i0 >= RCV_MAXBOX) i1 = i0 + RCV_MAXBOX - 1;
  if (j1 - j0 >= RCV_MAXBOX) j1 = j0 + RCV_MAXBOX - 1;
  surf = TESS_SURF(b->m, &b->m->tris[tri]);
  /* m . the pixels' rays: kept while the receiver normal stays (a flat
  ** receiver's splats share them) */
  if (mh.x != b->cmh.x || mh.y != b->cmh.y || mh.z != b->cmh.z) { b->cmh = mh; rcv_regen(b); }
  for (i = i0; i <= i1; i++) {
    fx ox = FX_INT(i) + FX_HALF - sx;
    colq[i - i0] = fx_mul(inv[0], fx_mul(ox, ox));   /* the term of ox alone */
    if (i >= 0 && i < b->w) {
      if (b->gcol[i] != b->gen) { b->mcol[i] = v3_dot(mh, b->col[i]); b->gcol[i] = b->gen; }
      rowm[i - i0] = b->mcol[i];
    }
  }
  /* the weights of pixels off the picture, or where something nearer
  ** hides the receiver, are counted (their light is there, unseen);
  ** where the receiver's plane is not (past its edge), not: its light is
  ** kept on the rest */
  for (j = j0; j <= j1; j++) {
    fx oy = FX_INT(j) + FX_HALF - sy, ry = fx_mul(inv[2], fx_mul(oy, oy)), mr = 0;
    fx bq = 2 * fx_mul(inv[1], oy);            /* the mixed term's factor of ox */
    int jin = j >= 0 && j < b->h, ia, ib;
    if (!rcv_span(inv, oy, sx, i0, i1, &ia, &ib)) continue;
    if (jin) {
      if (b->grow[j] != b->gen) { b->mrow[j] = v3_dot(mh, b->row[j]); b->grow[j] = b->gen; }
      mr = b->mrow[j];
    }
    for (i = ia; i <= ib; i++) {
      fx ox = FX_INT(i) + FX_HALF - sx, wt;
      int s;
      wt = FX_ONE - (colq[i - i0] + fx_mul(bq, ox) + ry);
      if (wt <= 0) continue;
      wt = fx_mul(wt, fx_mul(wt, wt));
      s = !jin || i < 0 || i >= b->w ? 0 : rcv_sees(b, i, j, surf, mh, mr + rowm[i - i0], dcp, qk);
      if (s < 0) continue;
      wsum += wt;
      if (!s) continue;                        /* off the picture, or hidden */
      if (!(at[nf] = rcv_pix(b, i, j))) return;   /* out of memory: dropped */
      if (fx_abs(ox) <= gbx && fx_abs(oy) <= gby) rcv_mark(b, (long)j * b->w + i, ox, oy, E, g, &gm);
      ww[nf++] = wt;
    }
  }
  if (!nf || wsum <= 0) { b->missed++; return; }
  rcv_add(b, nf, wsum, n, val);
}

/* Is pixel o's bit set (rcv.h: covered)? */
#define RCV_COVERED(b, o) ((b)->cov[(o) >> 3] & (1 << (int)((o) & 7)))

/* Is pixel (x, y)'s light spill: its centre in no gate, and a neighbour's
** in one (the pixel is just past the edge of a lit footprint that the
** pixels resolve)?  Light that no gate near holds stays: a caustic
** concentrated under a pixel (a focus, a focal line) has no pixel centre
** inside its footprints, and no edge to spill past. */
static int rcv_spill(const rcv_buf *b, int x, int y)
{
  int i, j;
  if (RCV_COVERED(b, (long)y * b->w + x)) return 0;
  for (j = y - 1; j <= y + 1; j++)
    for (i = x - 1; i <= x + 1; i++)
      if (i >= 0 && i < b->w && j >= 0 && j < b->h && RCV_COVERED(b, (long)j * b->w + i))
        return 1;
  return 0;
}

int rcv_block(const rcv_buf *b, int x0, int xe, int y0, int ye)
{
  int tx, ty;
  if (!rcv_on(b) || xe <= x0 || ye <= y0) return 0;
  for (ty = y0 >> RCV_T_LOG2; ty <= (ye - 1) >> RCV_T_LOG2; ty++)
    for (tx = x0 >> RCV_T_LOG2; tx <= (xe - 1) >> RCV_T_LOG2; tx++)
      if (b->tile[(long)ty * b->tw + tx]) return 1;
  return 0;
}

void rcv_irr(const rcv_buf *b, int x, int y, fx *E)
{
  long o = (long)y * b->w + x;
  const fx *p;
  fx md, zeta, km, e[3];
  long off, tl;
  int t = b->ztri[o], ch;
  if (!rcv_on(b) || t < 0) return;
  tl = rcv_tile(b, x, y, &off);
  if (!b->tile[tl]) return;
  p = b->tile[tl] + off;
  /* no light (channels 0, nch / 2 and nch - 1: every channel, 1 or 3),
  ** or the kernels' spill past a lit footprint's edge (rcv.h) */
  if (!(p[0] | p[b->nch - 1] | p[(b->nch - 1) / 2]) || rcv_spill(b, x, y)) return;
  /* E = F (2 f / n0)^2 |m.d| / zeta^2, the pixel's area on its triangle */
  md = fx_abs(v3_dot(b->m->tris[t].n, v3_add(b->row[y], b->col[x])));
  zeta = fx_qinv(b->cam->near, b->zq[o]);
  if (zeta <= 0) return;
  km = fx_mul(b->k, md);
  for (ch = 0; ch < b->nch; ch++) e[ch] = fx_muldiv(fx_muldiv(p[ch], km, zeta), b->k, zeta);
  for (ch = 0; ch < 3; ch++) E[ch] = fx_add(E[ch], e[b->nch == 1 ? 0 : ch]);
}
