/*
** pal.c -- linear radiance to an 8-bit palettized image (see pal.h).
**
** Number formats:
**   linear display value  16.16 fx in [0, FX_ONE]: exposure * real radiance,
**                         clipped; what the display curve takes.
**   d88                   displayed value in 8.8, [0, 255*256]: the sRGB
**                         curve before rounding to 8 bits.
**   c8                    displayed 8-bit value 0..255; DAC = 6-bit 0..63.
** The curve is a 1025-entry table (src/pal_curve.h, made by
** bench/gen_curve.py) with linear interpolation: pal_curve8.
**
** Per pixel nothing of that is evaluated.  A channel's c8 is a step
** function of its internal radiance, so pal_make first finds the 255
** radiances where it steps (pal_conv: a few hundred evaluations of the
** exact path) and then converts a channel with a compare, a bucket table
** and usually one more compare; the result equals pal_curve8 of the exact
** 64-bit exposure product.  Pixels of a radiance seen recently skip even
** that (a 1024-entry cache keyed by the three channels).
**
** PAL_RAMPS: entry 0 is the background; the other 255 entries are split
** into ramps of L levels (L = 255 / ramps, at most PAL_RAMP_MAX since a
** 6-bit DAC has no more distinct steps), one ramp per material used, at
** most PAL_MAX_RAMPS of them (the most used materials; the rest share the
** ramp of the nearest base colour).  Ramp r level k shows the ramp's base
** colour scaled so that its brightest channel is displayed at k/(L-1).  A
** pixel's level comes from its linear luminance relative to the ramp
** colour's, through the curve (level = lev[curve8(y / ylum)]), found as
** the number of per-ramp luminance thresholds it reaches; the luminance is
** summed from the three displayed 8-bit channels taken back to linear
** (pal_uncurve8), which is within half a code of the exact value.
**
** PAL_MEDIAN: Heckbert's median cut over a 5-bit-per-channel histogram of
** the displayed colours; palette = mean displayed colour of each box.  The
** cut works on the occupied bins only (cells, with counts and colour
** sums gathered in the one conversion pass).  A pixel maps to its bin's
** box; a bin no pixel occupied (reached only by dithering) maps to the
** palette entry nearest its centre, found once (a search pruned by green
** distance) and cached in the same table.  Dithering adds a 4x4 Bayer
** offset in display space spanning the size of the pixel's box to the
** pixel's 8-bit colour, before the lookup.
*/
#include "pal.h"
#include "plat.h"
#include "pal_curve.h"

#define HBITS 5                         /* histogram bits per channel */
#define HSIZE (1L << (3 * HBITS))       /* 32768 bins                 */
#define DITHER_MAX 32                   /* largest dither span, codes */

/* 8.8 displayed value of a linear display value v (clipped to [0,1]). */
static zb_u32 curve88(fx v)
{
  zb_u32 u, i, f, a, b;
  if (v <= 0) return 0;
  if (v >= FX_ONE) return pal_curvetab[1024];
  u = (zb_u32)v;
  i = u >> 6;
  f = u & 63U;
  a = pal_curvetab[i];
  b = pal_curvetab[i + 1];
  return a + (((b - a) * f) >> 6);      /* b >= a: table is monotonic */
}

/* Display curve to 8 bits: the 8.8 value rounded. */
int pal_curve8(fx v)
{
  return (int)((curve88(v) + 128U) >> 8);
}

/* Inverse of pal_curve8: a linear value that displays as c (table made
** so that pal_curve8(pal_uncurve8(c)) == c). */
fx pal_uncurve8(int c)
{
  if (c < 0) c = 0;
  if (c > 255) c = 255;
  return pal_uncurvetab[c];
}

/* floor(x * ex / 2^s) clipped to [0, FX_ONE], from the exact 64-bit
** product, so that clipping a bright pixel is not counted as an
** arithmetic overflow in fx_overflows (it is the display's job). */
static fx lin_disp(fx x, fx ex, int s)
{
  zb_u32 hi, lo, r;
  if (x <= 0 || ex <= 0) return 0;
  fx_mul64(x, ex, &hi, &lo);            /* both >= 0: product < 2^62 */
  if (s <= 0) {
    if (s < -16 || hi != 0 || lo >= ((zb_u32)FX_ONE >> -s)) return FX_ONE;
    return (fx)(lo << -s);
  }
  if (s >= 64) return 0;
  if (s >= 32) {
    r = hi >> (s - 32);
  } else {
    if ((hi >> s) != 0) return FX_ONE;
    r = ((lo >> s) | (hi << (32 - s))) & 0xFFFFFFFFUL;
  }
  return r >= (zb_u32)FX_ONE ? FX_ONE : (fx)r;
}

/* Shift that turns internal radiance times exposure into a 16.16 linear
** display value: real = internal * 2^rad_log2 / 2^16, times exposure/2^16. */
static int disp_shift(int rad_log2)
{
  if (rad_log2 > 100) rad_log2 = 100;
  if (rad_log2 < -100) rad_log2 = -100;
  return 16 - rad_log2;
}

/* ------------------------------------------------------ display lookup */

/* The per-pixel conversion.  Internal radiance x -> 8-bit displayed value
** c8 = pal_curve8(lin_disp(x, exposure, s)) is a non-decreasing step
** function of x, so it is fully described by 255 thresholds: thr[c] =
** the least x displayed as c or more.  A pixel then costs one compare,
** one shift, one table read and (rarely more than) one more compare per
** channel, with no 64-bit product and no curve interpolation; the result
** is exactly the one of the slow path.  The lookup works on u = x - 1
** in unsigned arithmetic, so that x <= 0 (u >= 2^31 - 1) and x past the
** top threshold fall out with a single compare (u >= lim).  start[]
** holds c8 at the first x of each bucket u >> shift (buckets of at most
** 1/(CBUCKETS/2) of the display range, so that none spans more than a
** few codes even where sRGB is steepest). */
#define CBUCKETS 4096
#define CNONE    0xFFFFFFFFUL           /* threshold never reached     */

/* A rendered image holds far fewer distinct radiances than pixels (flat
** and interpolated shading, background: room.nff has 2476 in 40000), so
** the per-pixel loops cache whole-pixel results, direct-mapped by a hash
** of the three channels (conv_slot; about 84% hits there, and a miss
** costs only the hash and three compares more than no cache).  Every
** entry starts as radiance (0, 0, 0) converted, count 0, ramp -1. */
#define CCACHE_BITS 10
#define CCACHE (1 << CCACHE_BITS)

typedef struct pal_cent {
  fx x[3];                              /* radiance (the key)          */
  int r;                                /* PAL_RAMPS: ramp (key), -1   */
  zb_u32 v;                             /* PAL_MEDIAN: c8 as r << 16 |
                                        ** g << 8 | b; PAL_RAMPS: index */
  long bin;                             /* 5-bit histogram bin of v    */
  unsigned long n;                      /* pixels not yet counted      */
} pal_cent;

typedef struct pal_conv {
  zb_u32 t1[257];                       /* thr[c] - 1; t1[256]: above
                                        ** every u that is looked up  */
  zb_u32 lim;                           /* min(thr[255] - 1, 2^31 - 1) */
  fx vlin[256];                         /* least linear display value
                                        ** shown as c8 or more        */
  unsigned char start[CBUCKETS];        /* c8 of u = bucket << shift   */
  int shift;                            /* bucket of u: u >> shift     */
  pal_cent cache[CCACHE];               /* recent conversions          */
} pal_conv;

/* c8 of internal radiance x (see pal_conv). */
static int conv_c8(const pal_conv *cv, fx x)
{
  zb_u32 u = ((zb_u32)x - 1U) & 0xFFFFFFFFUL;
  int c;
  if (u >= cv->lim) return x <= 0 ? 0 : 255;
  c = cv->start[u >> cv->shift];
  while (u >= cv->t1[c + 1]) c++;       /* stops at 255: u < lim */
  return c;
}

/* Least x in [1, FX_MAX] with lin_disp(x) >= v (v >= 1, reachable at
** FX_MAX), searched outward from the guess g by doubling steps, then by
** bisection: a few steps when the guess is good, 62 at worst. */
static zb_u32 conv_least(fx v, fx ex, int s, zb_u32 g)
{
  zb_u32 lo, hi, mid, step = 1, top = (zb_u32)FX_MAX;
  if (g < 1) g = 1;
  if (g > top) g = top;
  if (lin_disp((fx)g, ex, s) >= v) {    /* lo: lin_disp < v (0: none) */
    hi = g;
    for (;;) {
      if (hi <= step) { lo = 0; break; }
      lo = hi - step;
      if (lin_disp((fx)lo, ex, s) < v) break;
      hi = lo;
      step <<= 1;
    }
  } else {                              /* hi: lin_disp >= v          */
    lo = g;
    for (;;) {
      if (top - lo <= step) { hi = top; break; }
      hi = lo + step;
      if (lin_disp((fx)hi, ex, s) >= v) break;
      lo = hi;
      step <<= 1;
    }
  }
  while (hi - lo > 1) {
    mid = lo + (hi - lo) / 2;
    if (lin_disp((fx)mid, ex, s) >= v) hi = mid; else lo = mid;
  }
  return hi;
}

/* Least linear display value shown as c (1..255) or more: between
** the representatives of c - 1 and c. */
static fx conv_lin(int c)
{
  fx lo = pal_uncurve8(c - 1), hi = pal_uncurve8(c), mid;  /* lo < c <= hi */
  while (hi - lo > 1) {
    mid = lo + (hi - lo) / 2;
    if (pal_curve8(mid) >= c) hi = mid; else lo = mid;
  }
  return hi;
}

/* Fills the lookup for exposure ex and display shift s.  thr[255] is
** found first (guessed from 1); the others are guessed by scaling it by
** their linear display value, which is exact up to rounding. */
static void conv_init(pal_conv *cv, fx ex, int s)
{
  fx vmax = lin_disp(FX_MAX, ex, s), v255 = conv_lin(255), v;
  zb_u32 thr[256], b, u;
  int c;
  thr[0] = 0;
  cv->vlin[0] = 0;
  cv->vlin[255] = v255;
  thr[255] = v255 <= vmax ? conv_least(v255, ex, s, 1) : CNONE;
  for (c = 1; c < 255; c++) {
    v = cv->vlin[c] = conv_lin(c);
    if (v > vmax) { thr[c] = CNONE; continue; }
    thr[c] = conv_least(v, ex, s, thr[255] != CNONE ?
                        (zb_u32)fx_muldiv((zb_i32)thr[255], v, v255) :
                        thr[c - 1]);
  }
  for (c = 1; c < 256; c++) cv->t1[c] = thr[c] - 1U;   /* thr >= 1 */
  cv->t1[0] = 0;
  cv->t1[256] = CNONE;
  cv->lim = thr[255] - 1U < 0x7FFFFFFFUL ? thr[255] - 1U : 0x7FFFFFFFUL;
  /* Looked up: u < lim; its bucket must be < CBUCKETS. */
  for (cv->shift = 0; cv->lim > 0 && ((cv->lim - 1U) >> cv->shift) >= CBUCKETS;
       cv->shift++) {}
  c = 0;
  for (b = 0; b < CBUCKETS; b++) {
    u = b << cv->shift;                 /* < 2^31: shift <= 19 */
    while (c < 255 && u >= cv->t1[c + 1]) c++;
    cv->start[b] = (unsigned char)c;
  }
}

/* Bin of a packed colour. */
static long bin_pk(zb_u32 v)
{
  return (long)(((v >> 9) & 0x7C00U) | ((v >> 6) & 0x3E0U) |
                ((v >> 3) & 0x1FU));
}

/* Fills a cache entry with the 8-bit conversion of radiance x. */
static void conv_fill(const pal_conv *cv, pal_cent *e, const fx x[3])
{
  e->x[0] = x[0]; e->x[1] = x[1]; e->x[2] = x[2];
  e->v = (zb_u32)conv_c8(cv, x[0]) << 16 | (zb_u32)conv_c8(cv, x[1]) << 8 |
         (zb_u32)conv_c8(cv, x[2]);
  e->bin = bin_pk(e->v);
}

/* The cache slot of radiance x (a pixel's three channels). */
static pal_cent *conv_slot(pal_conv *cv, const fx x[3])
{
  zb_u32 h = (zb_u32)x[0] ^ (zb_u32)x[1] << 1 ^ (zb_u32)x[2] << 2;
  return &cv->cache[(h ^ h >> CCACHE_BITS) & (CCACHE - 1)];
}

/* Allocates and fills the lookup. */
static pal_conv *conv_make(const pal_input *in, int s)
{
  static const fx zero[3] = { 0, 0, 0 };
  pal_conv *cv = (pal_conv *)plat_alloc((unsigned long)sizeof *cv);
  int k;
  if (!cv) return 0;
  conv_init(cv, in->exposure, s);
  conv_fill(cv, &cv->cache[0], zero);
  cv->cache[0].r = -1;
  cv->cache[0].n = 0;
  for (k = 1; k < CCACHE; k++) cv->cache[k] = cv->cache[0];
  return cv;
}

/* Rec. 709 luminance weights in 16.16, summing to FX_ONE (65536). */
#define LUMA_R 13933
#define LUMA_G 46871
#define LUMA_B 4732

/* Linear luminance of [0,1] values. */
static fx lum(const fx v[3])
{
  return fx_mul(LUMA_R, v[0]) + fx_mul(LUMA_G, v[1]) + fx_mul(LUMA_B, v[2]);
}

static unsigned char dac6(int c8)
{
  return (unsigned char)((c8 * 63 + 127) / 255);
}

static fx clip01(fx v)
{
  return v < 0 ? 0 : v > FX_ONE ? FX_ONE : v;
}

/* ---------------------------------------------------------------- ramps */

/* Fills the ramp of base colour col (clipped to [0,1]) at entries
** first..first+L-1: brightest channel normalised to 1, level k shown at
** k/(L-1) of full display.  Returns the luminance of the normalised colour
** (> 0), which the pixel levels are measured against. */
static fx ramp_fill(pal_image *out, const fx col[3], int first, int L)
{
  fx n[3], m, s, v;
  int c, k, c8;
  m = clip01(col[0]);
  for (c = 1; c < 3; c++) if (clip01(col[c]) > m) m = clip01(col[c]);
  for (c = 0; c < 3; c++)
    n[c] = m == 0 ? FX_ONE : fx_div(clip01(col[c]), m);  /* <= FX_ONE */
  for (k = 0; k < L; k++) {
    c8 = L > 1 ? (k * 255 + (L - 1) / 2) / (L - 1) : 255;
    s = pal_uncurve8(c8);
    for (c = 0; c < 3; c++) {
      v = fx_mul(n[c], s);
      out->dac[first + k][c] = dac6(pal_curve8(v));
    }
  }
  return lum(n);
}

/* Squared distance of two [0,1] colours, in 16.16 (each term <= 1). */
static fx col_dist(const fx a[3], const fx b[3])
{
  fx d, s = 0;
  int c;
  for (c = 0; c < 3; c++) {
    d = clip01(a[c]) - clip01(b[c]);
    s += fx_mul(d, d);
  }
  return s;
}

/* Per-pixel tables of the ramps.  A pixel's luminance is summed from its
** three displayed 8-bit values (w), then its level is the number of
** thresholds (lev) it reaches, found by a 6-step bisection: no division
** and no curve evaluation per pixel. */
#define RLEV 64                         /* >= PAL_RAMP_MAX, power of 2 */

typedef struct pal_rtab {
  fx w[3][256];                 /* luminance share of channel c shown c8 */
  fx lev[PAL_MAX_RAMPS][RLEV];  /* least luminance at level k; k >= L:
                                ** FX_MAX (never); [0] unused         */
} pal_rtab;

/* ceil(a * b / 2^16) for 0 <= a, b <= FX_ONE. */
static fx mul_ceil(fx a, fx b)
{
  zb_u32 hi, lo;
  fx_mul64(a, b, &hi, &lo);             /* < 2^33: hi <= 1 */
  return (fx)((((hi << 16) | (lo >> 16)) & 0xFFFFFFFFUL) +
              ((lo & 0xFFFFUL) != 0));
}

/* Thresholds of ramp r (L levels, normalised luminance ylum): level k
** is shown when curve(y / ylum) rounds to a code whose level is >= k,
** i.e. y / ylum >= the least linear value of the least such code. */
static void rtab_ramp(pal_rtab *rt, const pal_conv *cv, int r, int L, fx ylum)
{
  int k, c8 = 0;
  for (k = 1; k < RLEV; k++) {
    rt->lev[r][k] = FX_MAX;
    if (k >= L) continue;
    while ((c8 * (L - 1) + 127) / 255 < k) c8++;   /* c8 <= 255 */
    rt->lev[r][k] = mul_ceil(cv->vlin[c8], ylum);
  }
  rt->lev[r][0] = 0;
}

/* Counts each material's pixels (cnt), gives the R most used ones a
** ramp each (rep[r] the material, base[m] = r, in material order) and
** every other used material the ramp of the nearest colour; returns R. */
static int ramps_assign(const pal_input *in, int nm, unsigned long *cnt, int *base,
                        int *rep)
{
  unsigned long np = (unsigned long)in->w * (unsigned long)in->h, p;
  int nused = 0, R, m, r, best;
  fx bd, d;

  for (m = 0; m < nm; m++) { cnt[m] = 0; base[m] = -1; }
  if (!in->mat) cnt[0] = np;
  else
    for (p = 0; p < np; p++)
      if (in->mat[p] >= 0 && in->mat[p] < in->nmats) cnt[in->mat[p]]++;
  for (m = 0; m < nm; m++) if (cnt[m]) nused++;
  R = nused < PAL_MAX_RAMPS ? nused : PAL_MAX_RAMPS;

  /* Ramps go to the R most used materials (base[m] = ramp number, -2
  ** marks a chosen one during the search), in material order. */
  for (r = 0; r < R; r++) {
    best = -1;
    for (m = 0; m < nm; m++)
      if (cnt[m] && base[m] == -1 && (best < 0 || cnt[m] > cnt[best])) best = m;
    base[best] = -2;
  }
  for (m = 0, r = 0; m < nm; m++)
    if (base[m] == -2) { rep[r] = m; base[m] = r++; }
  /* Every other used material shares the ramp of the nearest colour. */
  for (m = 0; m < nm; m++) {
    if (!cnt[m] || base[m] >= 0) continue;
    best = 0; bd = FX_MAX;
    for (r = 0; r < R; r++) {
      d = col_dist(in->matcol[m], in->matcol[rep[r]]);
      if (d < bd) { bd = d; best = r; }
    }
    base[m] = best;
  }
  return R;
}

/* Per pixel: material -> ramp; then, unless cached: 3 conversions and
** lookups -> luminance, 6 compares -> level.  The level bisection relies
** on lev[r][] rising with k. */
static void ramps_index(const pal_input *in, int nm, const int *base, const int *first,
                        pal_conv *cv, const pal_rtab *rt, pal_image *out)
{
  unsigned long np = (unsigned long)in->w * (unsigned long)in->h, p;
  const short *mat = in->mat;
  const fx *src = in->rgb, *T;
  unsigned char *idx = out->idx;
  pal_cent *e;
  int m, r, k;
  fx y;

  for (p = 0; p < np; p++, src += 3) {
    m = mat ? mat[p] : 0;
    /* (unsigned) of a negative material is >= nm: background. */
    if ((unsigned)m >= (unsigned)nm || (r = base[m]) < 0) {
      idx[p] = 0;
      continue;
    }
    e = conv_slot(cv, src);
    if (e->r != r || e->x[0] != src[0] || e->x[1] != src[1] ||
        e->x[2] != src[2]) {
      e->x[0] = src[0]; e->x[1] = src[1]; e->x[2] = src[2];
      e->r = r;
      y = rt->w[0][conv_c8(cv, src[0])] + rt->w[1][conv_c8(cv, src[1])] +
          rt->w[2][conv_c8(cv, src[2])];
      T = rt->lev[r];
      k = 0;
      if (T[k + 32] <= y) k += 32;
      if (T[k + 16] <= y) k += 16;
      if (T[k + 8] <= y) k += 8;
      if (T[k + 4] <= y) k += 4;
      if (T[k + 2] <= y) k += 2;
      if (T[k + 1] <= y) k += 1;
      e->v = (zb_u32)(first[r] + k);
    }
    idx[p] = (unsigned char)e->v;
  }
}

static int ramps_make(const pal_input *in, int s, pal_image *out)
{
  static const fx white[3] = { FX_ONE, FX_ONE, FX_ONE };
  static const fx lw[3] = { LUMA_R, LUMA_G, LUMA_B };
  int nm = in->mat ? in->nmats : 1;
  unsigned long *cnt;
  int rep[PAL_MAX_RAMPS], first[PAL_MAX_RAMPS], *base, R, L, m, r, k;
  const fx *col;
  zb_u32 v;
  pal_conv *cv;
  pal_rtab *rt;

  if (nm < 1) nm = 1;
  cnt = (unsigned long *)plat_alloc((unsigned long)nm * sizeof *cnt);
  base = (int *)plat_alloc((unsigned long)nm * sizeof *base);
  rt = (pal_rtab *)plat_alloc((unsigned long)sizeof *rt);
  cv = cnt && base && rt ? conv_make(in, s) : 0;
  if (!cv) {
    plat_free(cnt); plat_free(base); plat_free(rt);
    return 0;
  }
  R = ramps_assign(in, nm, cnt, base, rep);
  L = R ? 255 / R : 1;
  if (L > PAL_RAMP_MAX) L = PAL_RAMP_MAX;
  for (r = 0; r < R; r++) {
    col = in->mat ? in->matcol[rep[r]] : white;
    first[r] = 1 + r * L;
    rtab_ramp(rt, cv, r, L, ramp_fill(out, col, first[r], L));
  }
  v = (zb_u32)conv_c8(cv, in->bgcol[0]) << 16 |
      (zb_u32)conv_c8(cv, in->bgcol[1]) << 8 |
      (zb_u32)conv_c8(cv, in->bgcol[2]);
  out->dac[0][0] = dac6((int)(v >> 16));
  out->dac[0][1] = dac6((int)((v >> 8) & 255U));
  out->dac[0][2] = dac6((int)(v & 255U));
  for (k = 0; k < 3; k++)
    for (m = 0; m < 256; m++) rt->w[k][m] = fx_mul(lw[k], pal_uncurve8(m));
  ramps_index(in, nm, base, first, cv, rt, out);
  out->ncolors = 1 + R * L;
  plat_free(cnt); plat_free(base); plat_free(rt); plat_free(cv);
  return 1;
}

/* ---------------------------------------------------------- median cut */

/* The median cut works on cells: the occupied bins of the 5-bit
** histogram, each with its pixel count and colour sums, gathered in the
** conversion pass.  A box is a run of cells; splitting it partitions the
** run in place, so a split costs the cells it holds, not its volume. */
typedef struct pal_cell {
  unsigned long n, s[3];                /* pixels; sums of 8-bit r, g, b */
  unsigned char x[3];                   /* bin coordinates, 0..31        */
} pal_cell;

typedef struct pal_box {
  int lo[3], hi[3];                     /* bin ranges, inclusive     */
  unsigned long n;                      /* pixels inside             */
  long first, count;                    /* its run of cells          */
} pal_box;

/* Scratch of the median cut, one allocation. */
typedef struct pal_mwork {
  pal_box box[256];
  int pal8[256][3];                     /* palette, 8-bit RGB          */
  unsigned char del[257 * 16];          /* [(box + 1) * 16 + Bayer cell]:
                                        ** dither offset + 16, codes   */
  unsigned char ord[256];               /* entries by rising green     */
  int from[257];                        /* from[g]: first in ord with
                                        ** green >= g; [256] = n      */
  unsigned short q[3][288];             /* q[k][c + 16]: 5-bit value of
                                        ** c clipped to 0..255, at its
                                        ** place in a bin for channel k */
} pal_mwork;

/* Sets a box's bounds and pixel count from its run of cells. */
static void box_shrink(pal_box *bx, const pal_cell *cell)
{
  long j;
  int c;
  for (c = 0; c < 3; c++) { bx->lo[c] = 1 << HBITS; bx->hi[c] = -1; }
  bx->n = 0;
  for (j = bx->first; j < bx->first + bx->count; j++) {
    bx->n += cell[j].n;
    for (c = 0; c < 3; c++) {
      if (cell[j].x[c] < bx->lo[c]) bx->lo[c] = cell[j].x[c];
      if (cell[j].x[c] > bx->hi[c]) bx->hi[c] = cell[j].x[c];
    }
  }
}

/* Splits box a at the median of its longest side into a and b (both
** keep pixels: the cut lies between the first and last occupied slab). */
static void box_split(pal_box *a, pal_box *b, pal_cell *cell)
{
  unsigned long marg[1 << HBITS], cum = 0;
  int ax = 0, c, t;
  long i, j;
  pal_cell tmp;
  for (c = 1; c < 3; c++)
    if (a->hi[c] - a->lo[c] > a->hi[ax] - a->lo[ax]) ax = c;
  for (t = 0; t < (1 << HBITS); t++) marg[t] = 0;
  for (j = a->first; j < a->first + a->count; j++)
    marg[cell[j].x[ax]] += cell[j].n;
  for (t = a->lo[ax]; t < a->hi[ax] - 1; t++) {
    cum += marg[t];
    if (cum >= a->n - cum) break;
  }
  /* Partition: cells with x[ax] <= t first. */
  i = a->first;
  j = a->first + a->count - 1;
  for (;;) {
    while (i <= j && cell[i].x[ax] <= t) i++;
    while (i <= j && cell[j].x[ax] > t) j--;
    if (i >= j) break;
    tmp = cell[i]; cell[i] = cell[j]; cell[j] = tmp;
  }
  b->first = i;
  b->count = a->first + a->count - i;
  a->count = i - a->first;
  box_shrink(a, cell);
  box_shrink(b, cell);
}

/* Cuts the cells into at most 256 boxes (Heckbert: split the most
** populous box that holds more than one bin); returns how many. */
static int median_cut(pal_box *box, pal_cell *cell, long ncell)
{
  int nbox, i, best;
  box[0].first = 1;                     /* cell[0] is unused */
  box[0].count = ncell;
  box_shrink(&box[0], cell);
  for (nbox = 1; nbox < 256; nbox++) {
    best = -1;
    for (i = 0; i < nbox; i++) {
      if (box[i].count < 2) continue;   /* one cell: one bin */
      if (best < 0 || box[i].n > box[best].n) best = i;
    }
    if (best < 0) break;
    box_split(&box[best], &box[nbox], cell);
  }
  return nbox;
}

/* Orders the n palette entries by green (counting sort) for near_find. */
static void near_init(pal_mwork *w, int n)
{
  int g, i;
  for (g = 0; g < 257; g++) w->from[g] = 0;
  for (i = 0; i < n; i++) w->from[w->pal8[i][1] + 1]++;
  for (g = 1; g < 257; g++) w->from[g] += w->from[g - 1];
  for (i = 0; i < n; i++) {             /* from[g] runs ahead while filling */
    g = w->pal8[i][1];
    w->ord[w->from[g]++] = (unsigned char)i;
  }
  for (g = 256; g > 0; g--) w->from[g] = w->from[g - 1];
  w->from[0] = 0;
}

/* Squared 8-bit RGB distance of entry i to c, kept in (*bd, *best) if
** nearer, or as near with a lower index (what a scan in index order
** finds). */
static void near_try(const pal_mwork *w, int i, const int c[3], long *bd,
                     int *best)
{
  long e0 = w->pal8[i][0] - c[0], e1 = w->pal8[i][1] - c[1],
       e2 = w->pal8[i][2] - c[2], d = e0 * e0 + e1 * e1 + e2 * e2;
  if (*bd < 0 || d < *bd || (d == *bd && i < *best)) { *bd = d; *best = i; }
}

/* Index of the palette entry nearest (8-bit RGB) to colour c, lowest
** index among equals: the scan starts at c's green in the green order
** and walks both ways until the green difference alone exceeds the best
** distance. */
static int near_find(const pal_mwork *w, int n, const int c[3])
{
  long bd = -1, e;
  int best = 0, up = w->from[c[1]], dn = up - 1;
  while (up < n || dn >= 0) {
    if (up < n) {
      e = w->pal8[w->ord[up]][1] - c[1];
      if (bd >= 0 && e * e > bd) up = n;
      else near_try(w, w->ord[up++], c, &bd, &best);
    }
    if (dn >= 0) {
      e = w->pal8[w->ord[dn]][1] - c[1];
      if (bd >= 0 && e * e > bd) dn = -1;
      else near_try(w, w->ord[dn--], c, &bd, &best);
    }
  }
  return best;
}

/* Palette entry + 1 of a bin no pixel occupies: the entry nearest the
** bin's centre, stored in the inverse table so it is searched once. */
static int bin_miss(unsigned short *inv, long bin, const pal_mwork *w, int n)
{
  int ctr[3];
  ctr[0] = (int)((bin >> (2 * HBITS)) << (8 - HBITS)) + (1 << (7 - HBITS));
  ctr[1] = (int)(((bin >> HBITS) & ((1 << HBITS) - 1)) << (8 - HBITS)) +
           (1 << (7 - HBITS));
  ctr[2] = (int)((bin & ((1 << HBITS) - 1)) << (8 - HBITS)) +
           (1 << (7 - HBITS));
  inv[bin] = (unsigned short)(near_find(w, n, ctr) + 1);
  return inv[bin];
}

/* Adds the pixels counted in cache entry e to the cell of its bin
** (inv[bin] = cell index, from 1, while gathering; cell[0] is unused),
** making the cell if new.  The cell array grows by doubling; 0 on out of
** memory. */
static int cell_add(pal_cent *e, unsigned short *inv, pal_cell **cellp,
                    long *ncell, long *cap)
{
  pal_cell *ce, *bigger;
  long j = inv[e->bin];
  if (!e->n) return 1;
  if (!j) {
    if (++*ncell == *cap) {
      *cap = 2 * *cap < HSIZE + 1 ? 2 * *cap : HSIZE + 1;  /* ncell <= HSIZE */
      bigger = (pal_cell *)plat_alloc((unsigned long)*cap * sizeof *bigger);
      if (!bigger) return 0;
      for (j = 1; j < *ncell; j++) bigger[j] = (*cellp)[j];
      plat_free(*cellp);
      *cellp = bigger;
    }
    j = *ncell;
    ce = &(*cellp)[j];
    ce->n = ce->s[0] = ce->s[1] = ce->s[2] = 0;
    ce->x[0] = (unsigned char)(e->v >> (24 - HBITS));
    ce->x[1] = (unsigned char)((e->v >> (16 - HBITS)) & ((1U << HBITS) - 1));
    ce->x[2] = (unsigned char)((e->v >> (8 - HBITS)) & ((1U << HBITS) - 1));
    inv[e->bin] = (unsigned short)j;
  }
  ce = &(*cellp)[j];
  ce->n += e->n;
  ce->s[0] += e->n * (e->v >> 16);
  ce->s[1] += e->n * ((e->v >> 8) & 255U);
  ce->s[2] += e->n * (e->v & 255U);
  e->n = 0;
  return 1;
}

/* Conversion pass: each pixel's bin into bins and (when pk is not 0:
** dithering needs it) its 8-bit display colour, packed as r << 16 |
** g << 8 | b, into pk; the pixels are counted in the conversion cache
** and moved to the cells when an entry is replaced, and at the end.  0
** on out of memory (*cellp is then still the caller's). */
static int median_gather(const pal_input *in, pal_conv *cv,
                         unsigned short *bins, zb_u32 *pk,
                         unsigned short *inv, pal_cell **cellp, long *ncellp)
{
  unsigned long np = (unsigned long)in->w * (unsigned long)in->h, p;
  const short *mat = in->mat;
  const fx *src = in->rgb, *s3;
  unsigned nmats = in->nmats > 0 ? (unsigned)in->nmats : 0;
  long ncell = 0, cap = 256;
  pal_cent *e;
  int k;
  for (p = 0; p < np; p++, src += 3) {
    /* (unsigned) of a negative material is >= nmats: background. */
    s3 = mat && (unsigned)mat[p] >= nmats ? in->bgcol : src;
    e = conv_slot(cv, s3);
    if (e->x[0] != s3[0] || e->x[1] != s3[1] || e->x[2] != s3[2]) {
      if (!cell_add(e, inv, cellp, &ncell, &cap)) return 0;
      conv_fill(cv, e, s3);
    }
    e->n++;
    bins[p] = (unsigned short)e->bin;
    if (pk) pk[p] = e->v;
  }
  for (k = 0; k < CCACHE; k++)
    if (!cell_add(&cv->cache[k], inv, cellp, &ncell, &cap)) return 0;
  *ncellp = ncell;
  return 1;
}

/* From the boxes: the palette (mean colour of each box's pixels), the
** inverse table (box + 1 at every occupied bin, 0 elsewhere: looked up
** on demand) and each box's dither offsets. */
static void median_palette(pal_mwork *w, int nbox, const pal_cell *cell,
                           unsigned short *inv, pal_image *out)
{
  static const unsigned char bayer[16] = {
    0, 8, 2, 10, 12, 4, 14, 6, 3, 11, 1, 9, 15, 7, 13, 5 };
  unsigned long s[3], n;
  int i, k, amp, side;
  long j;
  const pal_box *bx;
  for (i = 0; i < nbox; i++) {
    bx = &w->box[i];
    s[0] = s[1] = s[2] = n = 0;
    for (j = bx->first; j < bx->first + bx->count; j++) {
      for (k = 0; k < 3; k++) s[k] += cell[j].s[k];
      n += cell[j].n;
      inv[((long)cell[j].x[0] << (2 * HBITS)) | ((long)cell[j].x[1] << HBITS) |
          cell[j].x[2]] = (unsigned short)(i + 1);
    }
    for (k = 0; k < 3; k++) {
      w->pal8[i][k] = n ? (int)((s[k] + n / 2) / n) : 0;
      out->dac[i][k] = dac6(w->pal8[i][k]);
    }
    /* Dither span: the box's longest side in codes, at most DITHER_MAX;
    ** offset (2b - 15) / 32 of it, rounded as the 8.8 value c * 256 +
    ** off + 128 then floored, stored + 16 (which also keeps the shift's
    ** operand positive: 15 * DITHER_MAX * 8 < 16 * 256 - 128). */
    amp = 0;
    for (k = 0; k < 3; k++) {
      side = (bx->hi[k] - bx->lo[k] + 1) << (8 - HBITS);
      if (side > amp) amp = side;
    }
    if (amp > DITHER_MAX) amp = DITHER_MAX;
    for (k = 0; k < 16; k++)
      w->del[(i + 1) * 16 + k] = (unsigned char)
        (((2L * bayer[k] - 15) * amp * 8 + 128 + 16 * 256) >> 8);
  }
}

/* Dithered mapping loop, per pixel: the box of the pixel's own bin and
** its Bayer cell give an offset (-15..15 codes, stored + 16, the same on
** all three channels); the q tables clip and bin the shifted colour; the
** bin's entry in the inverse table is the index (searched on a miss). */
static void median_dither(const pal_input *in, const unsigned short *bins,
                          const zb_u32 *pk, unsigned short *inv,
                          const pal_mwork *w, int nbox, unsigned char *idx)
{
  const unsigned short *qr = w->q[0], *qg = w->q[1], *qb = w->q[2];
  const unsigned char *row;
  unsigned long p = 0;
  zb_u32 v;
  unsigned d, e;
  int x, y, wd = in->w, ht = in->h;
  long bin;
  for (y = 0; y < ht; y++) {
    row = w->del + (y & 3) * 4;
    for (x = 0; x < wd; x++, p++) {
      v = pk[p];
      d = row[((unsigned)inv[bins[p]] << 4) + ((unsigned)x & 3U)];
      bin = (long)(qr[(v >> 16) + d] | qg[((v >> 8) & 255U) + d] |
                   qb[(v & 255U) + d]);
      e = inv[bin];
      if (!e) e = (unsigned)bin_miss(inv, bin, w, nbox);
      idx[p] = (unsigned char)(e - 1);
    }
  }
}

static int median_make(const pal_input *in, int s, int dither, pal_image *out)
{
  unsigned long np = (unsigned long)in->w * (unsigned long)in->h, p;
  unsigned short *inv, *bins;
  zb_u32 *pk = 0;
  pal_mwork *w;
  pal_conv *cv = 0;
  pal_cell *cell;
  int nbox, ok = 0, c, k;
  long bin, ncell = 0;

  inv = (unsigned short *)plat_alloc((unsigned long)HSIZE * sizeof *inv);
  w = (pal_mwork *)plat_alloc((unsigned long)sizeof *w);
  bins = (unsigned short *)plat_alloc(np * sizeof *bins);
  if (dither) pk = (zb_u32 *)plat_alloc(np * sizeof *pk);
  cell = (pal_cell *)plat_alloc(256UL * sizeof *cell);
  if (inv && w && bins && (pk || !dither) && cell) cv = conv_make(in, s);
  if (cv) {
    for (bin = 0; bin < HSIZE; bin++) inv[bin] = 0;
    ok = median_gather(in, cv, bins, pk, inv, &cell, &ncell);
  }
  if (ok) {
    nbox = median_cut(w->box, cell, ncell);
    median_palette(w, nbox, cell, inv, out);
    if (dither) {
      near_init(w, nbox);
      for (c = -16; c < 272; c++)
        for (k = 0; k < 3; k++)
          w->q[k][c + 16] = (unsigned short)
            (((c < 0 ? 0 : c > 255 ? 255 : c) >> (8 - HBITS))
             << ((2 - k) * HBITS));
      median_dither(in, bins, pk, inv, w, nbox, out->idx);
    } else {
      for (p = 0; p < np; p++)
        out->idx[p] = (unsigned char)(inv[bins[p]] - 1);
    }
    out->ncolors = nbox;
  }
  plat_free(inv); plat_free(w); plat_free(bins); plat_free(pk);
  plat_free(cell);
  plat_free(cv);
  return ok;
}

/* ------------------------------------------------------------- public */

/* Builds the palettized image: validates the input, allocates the
** indices and runs the chosen palette. */
int pal_make(const pal_input *in, int mode, int dither, pal_image *out)
{
  int i, k, s;
  out->idx = 0;
  out->ncolors = 0;
  out->w = 0;
  out->h = 0;
  for (i = 0; i < 256; i++) for (k = 0; k < 3; k++) out->dac[i][k] = 0;
  if (!in || !in->rgb || in->w <= 0 || in->h <= 0 || in->w > 32767 ||
      in->h > 32767 || (in->mat && in->nmats > 0 && !in->matcol))
    return 0;
  out->idx = (unsigned char *)plat_alloc((unsigned long)in->w *
                                         (unsigned long)in->h);
  if (!out->idx) return 0;
  out->w = in->w;
  out->h = in->h;
  s = disp_shift(in->rad_log2);
  if (mode == PAL_MEDIAN ? median_make(in, s, dither, out)
                         : ramps_make(in, s, out))
    return 1;
  pal_free(out);
  return 0;
}

void pal_free(pal_image *img)
{
  if (!img) return;
  plat_free(img->idx);
  img->idx = 0;
}

/* Grey DAC palette for debug images whose idx holds values 0..255. */
void pal_grey(pal_image *img)
{
  int i;
  for (i = 0; i < 256; i++)
    img->dac[i][0] = img->dac[i][1] = img->dac[i][2] = (unsigned char)(i >> 2);
  img->ncolors = 256;
}
