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
** bench/gen_curve.py) with linear interpolation.
**
** PAL_RAMPS: entry 0 is the background; the other 255 entries are split
** into ramps of L levels (L = 255 / ramps, at most PAL_RAMP_MAX since a
** 6-bit DAC has no more distinct steps), one ramp per material used, at
** most PAL_MAX_RAMPS of them (the most used materials; the rest share the
** ramp of the nearest base colour).  Ramp r level k shows the ramp's base
** colour scaled so that its brightest channel is displayed at k/(L-1).  A
** pixel's level comes from its linear luminance relative to the ramp
** colour's, through the curve: idx = base[material] + level[c8].
**
** PAL_MEDIAN: Heckbert's median cut over a 5-bit-per-channel histogram of
** the displayed colours; palette = mean displayed colour of each box.  A
** pixel maps to its bin's box; a bin no pixel occupied (reached only by
** dithering) maps to the palette entry nearest its centre, found once and
** cached in the same table.  Dithering adds a 4x4 Bayer offset in display
** space (8.8) spanning the size of the pixel's box, before the lookup.
*/
#include "pal.h"
#include "plat.h"
#include "pal_curve.h"

#define HBITS 5                         /* histogram bits per channel */
#define HSIZE (1L << (3 * HBITS))       /* 32768 bins                 */
#define DITHER_MAX 32                   /* largest dither span, codes */

/* ** 8.8 displayed value of a linear display value v (clipped to [0,1]). */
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

/* ** Display curve to 8 bits: the 8.8 value rounded. */
int pal_curve8(fx v)
{
  return (int)((curve88(v) + 128U) >> 8);
}

/* ** Inverse of pal_curve8: a linear value that displays as c (table made
** so that pal_curve8(pal_uncurve8(c)) == c). */
fx pal_uncurve8(int c)
{
  if (c < 0) c = 0;
  if (c > 255) c = 255;
  return pal_uncurvetab[c];
}

/* ** floor(x * ex / 2^s) clipped to [0, FX_ONE], from the exact 64-bit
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

/* ** Shift that turns internal radiance times exposure into a 16.16 linear
** display value: real = internal * 2^rad_log2 / 2^16, times exposure/2^16. */
static int disp_shift(int rad_log2)
{
  if (rad_log2 > 100) rad_log2 = 100;
  if (rad_log2 < -100) rad_log2 = -100;
  return 16 - rad_log2;
}

/* ** The radiance a pixel shows: the background colour where no material
** (or an invalid one) was drawn. */
static const fx *pix_src(const pal_input *in, unsigned long p)
{
  if (in->mat && (in->mat[p] < 0 || in->mat[p] >= in->nmats))
    return in->bgcol;
  return in->rgb + 3 * p;
}

static void pix_lin(const pal_input *in, int s, unsigned long p, fx lin[3])
{
  const fx *src = pix_src(in, p);
  int c;
  for (c = 0; c < 3; c++) lin[c] = lin_disp(src[c], in->exposure, s);
}

/* ** Linear luminance (Rec. 709 weights summing to 65536) of [0,1] values. */
static fx lum(const fx v[3])
{
  return fx_mul(13933, v[0]) + fx_mul(46871, v[1]) + fx_mul(4732, v[2]);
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

/* ** Fills the ramp of base colour col (clipped to [0,1]) at entries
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

/* ** Squared distance of two [0,1] colours, in 16.16 (each term <= 1). */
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

static int ramps_make(const pal_input *in, int s, pal_image *out)
{
  static const fx white[3] = { FX_ONE, FX_ONE, FX_ONE };
  unsigned long np = (unsigned long)in->w * (unsigned long)in->h, p;
  int nm = in->mat ? in->nmats : 1;
  unsigned long *cnt;
  int rep[PAL_MAX_RAMPS], *base, nused = 0, R, L, m, r, best, c8, k;
  fx ylum[PAL_MAX_RAMPS], lin[3], y, t, bd, d;
  unsigned char lev[256];
  fx bg[3];
  const fx *col;

  if (nm < 1) nm = 1;
  cnt = (unsigned long *)plat_alloc((unsigned long)nm * sizeof *cnt);
  base = (int *)plat_alloc((unsigned long)nm * sizeof *base);
  if (!cnt || !base) {
    plat_free(cnt); plat_free(base);
    return 0;
  }
  for (m = 0; m < nm; m++) { cnt[m] = 0; base[m] = -1; }
  for (p = 0; p < np; p++) {
    if (!in->mat) cnt[0]++;
    else if (in->mat[p] >= 0 && in->mat[p] < in->nmats) cnt[in->mat[p]]++;
  }
  for (m = 0; m < nm; m++) if (cnt[m]) nused++;
  R = nused < PAL_MAX_RAMPS ? nused : PAL_MAX_RAMPS;
  L = R ? 255 / R : 1;
  if (L > PAL_RAMP_MAX) L = PAL_RAMP_MAX;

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
  for (r = 0; r < R; r++) {
    col = in->mat ? in->matcol[rep[r]] : white;
    ylum[r] = ramp_fill(out, col, 1 + r * L, L);
  }
  for (m = 0; m < nm; m++) if (base[m] >= 0) base[m] = 1 + base[m] * L;
  for (k = 0; k < 3; k++) bg[k] = lin_disp(in->bgcol[k], in->exposure, s);
  for (k = 0; k < 3; k++) out->dac[0][k] = dac6(pal_curve8(bg[k]));
  for (c8 = 0; c8 < 256; c8++)
    lev[c8] = (unsigned char)((c8 * (L - 1) + 127) / 255);

  for (p = 0; p < np; p++) {
    m = in->mat ? in->mat[p] : 0;
    if (m < 0 || m >= nm || base[m] < 0) { out->idx[p] = 0; continue; }
    pix_lin(in, s, p, lin);
    y = lum(lin);
    r = (base[m] - 1) / L;
    t = y >= ylum[r] ? FX_ONE : fx_div(y, ylum[r]);
    out->idx[p] = (unsigned char)(base[m] + lev[pal_curve8(t)]);
  }
  out->ncolors = 1 + R * L;
  plat_free(cnt); plat_free(base);
  return 1;
}

/* ---------------------------------------------------------- median cut */

typedef struct pal_box {
  int lo[3], hi[3];                     /* bin ranges, inclusive     */
  unsigned long n;                      /* pixels inside             */
} pal_box;

static long bin_of(int r, int g, int b)
{
  return ((long)(r >> (8 - HBITS)) << (2 * HBITS)) |
         ((long)(g >> (8 - HBITS)) << HBITS) | (long)(b >> (8 - HBITS));
}

/* ** Shrinks a box to the bins its pixels occupy and counts them. */
static void box_shrink(pal_box *bx, const zb_u32 *hist)
{
  int lo[3], hi[3], x[3], c;
  unsigned long n = 0;
  for (c = 0; c < 3; c++) { lo[c] = 1 << HBITS; hi[c] = -1; }
  for (x[0] = bx->lo[0]; x[0] <= bx->hi[0]; x[0]++)
    for (x[1] = bx->lo[1]; x[1] <= bx->hi[1]; x[1]++)
      for (x[2] = bx->lo[2]; x[2] <= bx->hi[2]; x[2]++) {
        zb_u32 h = hist[((long)x[0] << (2 * HBITS)) | ((long)x[1] << HBITS) | x[2]];
        if (!h) continue;
        n += h;
        for (c = 0; c < 3; c++) {
          if (x[c] < lo[c]) lo[c] = x[c];
          if (x[c] > hi[c]) hi[c] = x[c];
        }
      }
  for (c = 0; c < 3; c++) { bx->lo[c] = lo[c]; bx->hi[c] = hi[c]; }
  bx->n = n;
}

/* ** Splits box a at the median of its longest side into a and b (both
** keep pixels: the cut lies between the first and last occupied slab). */
static void box_split(pal_box *a, pal_box *b, const zb_u32 *hist)
{
  unsigned long marg[1 << HBITS], cum = 0;
  int ax = 0, c, t, x[3];
  for (c = 1; c < 3; c++)
    if (a->hi[c] - a->lo[c] > a->hi[ax] - a->lo[ax]) ax = c;
  for (t = 0; t < (1 << HBITS); t++) marg[t] = 0;
  for (x[0] = a->lo[0]; x[0] <= a->hi[0]; x[0]++)
    for (x[1] = a->lo[1]; x[1] <= a->hi[1]; x[1]++)
      for (x[2] = a->lo[2]; x[2] <= a->hi[2]; x[2]++)
        marg[x[ax]] +=
          hist[((long)x[0] << (2 * HBITS)) | ((long)x[1] << HBITS) | x[2]];
  for (t = a->lo[ax]; t < a->hi[ax] - 1; t++) {
    cum += marg[t];
    if (cum >= a->n - cum) break;
  }
  *b = *a;
  a->hi[ax] = t;
  b->lo[ax] = t + 1;
  box_shrink(a, hist);
  box_shrink(b, hist);
}

/* ** Index of the palette entry nearest (8-bit RGB) to colour c. */
static int pal_nearest(const int (*pal8)[3], int n, const int c[3])
{
  long bd = -1, d, e;
  int i, k, best = 0;
  for (i = 0; i < n; i++) {
    d = 0;
    for (k = 0; k < 3; k++) { e = pal8[i][k] - c[k]; d += e * e; }
    if (bd < 0 || d < bd) { bd = d; best = i; }
  }
  return best;
}

static void pix_d88(const pal_input *in, int s, unsigned long p, zb_u32 d[3])
{
  fx lin[3];
  int c;
  pix_lin(in, s, p, lin);
  for (c = 0; c < 3; c++) d[c] = curve88(lin[c]);
}

static int median_make(const pal_input *in, int s, int dither, pal_image *out)
{
  static const unsigned char bayer[4][4] = {
    { 0, 8, 2, 10 }, { 12, 4, 14, 6 }, { 3, 11, 1, 9 }, { 15, 7, 13, 5 } };
  unsigned long np = (unsigned long)in->w * (unsigned long)in->h, p;
  zb_u32 *hist, d[3];
  pal_box *box;
  unsigned long (*sum)[4];
  int (*pal8)[3], *amp;
  int nbox, i, k, best, c[3], x, y;
  long bin, off;

  hist = (zb_u32 *)plat_alloc((unsigned long)HSIZE * sizeof *hist);
  box = (pal_box *)plat_alloc(256UL * sizeof *box);
  sum = (unsigned long (*)[4])plat_alloc(256UL * sizeof *sum);
  pal8 = (int (*)[3])plat_alloc(256UL * sizeof *pal8);
  amp = (int *)plat_alloc(256UL * sizeof *amp);
  if (!hist || !box || !sum || !pal8 || !amp) {
    plat_free(hist); plat_free(box); plat_free(sum); plat_free(pal8);
    plat_free(amp);
    return 0;
  }
  for (bin = 0; bin < HSIZE; bin++) hist[bin] = 0;
  for (p = 0; p < np; p++) {
    pix_d88(in, s, p, d);
    hist[bin_of((int)((d[0] + 128) >> 8), (int)((d[1] + 128) >> 8),
                (int)((d[2] + 128) >> 8))]++;
  }
  for (k = 0; k < 3; k++) { box[0].lo[k] = 0; box[0].hi[k] = (1 << HBITS) - 1; }
  box_shrink(&box[0], hist);
  /* Heckbert: split the most populous box that holds more than one bin. */
  for (nbox = 1; nbox < 256; nbox++) {
    best = -1;
    for (i = 0; i < nbox; i++) {
      if (box[i].lo[0] == box[i].hi[0] && box[i].lo[1] == box[i].hi[1] &&
          box[i].lo[2] == box[i].hi[2]) continue;
      if (best < 0 || box[i].n > box[best].n) best = i;
    }
    if (best < 0) break;
    box_split(&box[best], &box[nbox], hist);
  }
  /* The histogram becomes the inverse-colour table: box number + 1 for an
  ** occupied bin, 0 for a bin not yet looked up. */
  for (i = 0; i < nbox; i++) {
    amp[i] = 0;
    for (k = 0; k < 3; k++) {
      int side = (box[i].hi[k] - box[i].lo[k] + 1) << (8 - HBITS);
      if (side > amp[i]) amp[i] = side;
    }
    if (amp[i] > DITHER_MAX) amp[i] = DITHER_MAX;
    for (c[0] = box[i].lo[0]; c[0] <= box[i].hi[0]; c[0]++)
      for (c[1] = box[i].lo[1]; c[1] <= box[i].hi[1]; c[1]++)
        for (c[2] = box[i].lo[2]; c[2] <= box[i].hi[2]; c[2]++) {
          bin = ((long)c[0] << (2 * HBITS)) | ((long)c[1] << HBITS) | c[2];
          if (hist[bin]) hist[bin] = (zb_u32)i + 1;
        }
    for (k = 0; k < 4; k++) sum[i][k] = 0;
  }
  for (p = 0; p < np; p++) {
    pix_d88(in, s, p, d);
    for (k = 0; k < 3; k++) c[k] = (int)((d[k] + 128) >> 8);
    i = (int)hist[bin_of(c[0], c[1], c[2])] - 1;
    for (k = 0; k < 3; k++) sum[i][k] += (unsigned long)c[k];
    sum[i][3]++;
  }
  for (i = 0; i < nbox; i++)
    for (k = 0; k < 3; k++) {
      pal8[i][k] = sum[i][3] ?
        (int)((sum[i][k] + sum[i][3] / 2) / sum[i][3]) : 0;
      out->dac[i][k] = dac6(pal8[i][k]);
    }
  p = 0;
  for (y = 0; y < in->h; y++)
    for (x = 0; x < in->w; x++, p++) {
      pix_d88(in, s, p, d);
      for (k = 0; k < 3; k++) c[k] = (int)((d[k] + 128) >> 8);
      if (dither) {
        i = (int)hist[bin_of(c[0], c[1], c[2])] - 1;
        off = (2L * bayer[y & 3][x & 3] - 15) * amp[i] * 8;  /* 8.8 */
        for (k = 0; k < 3; k++) {
          long v = (long)d[k] + off + 128;       /* rounded to 8 bits */
          c[k] = v < 0 ? 0 : v >= 256L * 255 ? 255 : (int)(v / 256);
        }
      }
      bin = bin_of(c[0], c[1], c[2]);
      if (!hist[bin]) {
        int ctr[3];
        ctr[0] = (int)((bin >> (2 * HBITS)) << (8 - HBITS)) + (1 << (7 - HBITS));
        ctr[1] = (int)(((bin >> HBITS) & ((1 << HBITS) - 1)) << (8 - HBITS)) +
                 (1 << (7 - HBITS));
        ctr[2] = (int)((bin & ((1 << HBITS) - 1)) << (8 - HBITS)) +
                 (1 << (7 - HBITS));
        hist[bin] = (zb_u32)pal_nearest((const int (*)[3])pal8, nbox, ctr) + 1;
      }
      out->idx[p] = (unsigned char)(hist[bin] - 1);
    }
  out->ncolors = nbox;
  plat_free(hist); plat_free(box); plat_free(sum); plat_free(pal8);
  plat_free(amp);
  return 1;
}

/* ------------------------------------------------------------- public */

/* ** Builds the palettized image: validates the input, allocates the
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

/* ** Grey DAC palette for debug images whose idx holds values 0..255. */
void pal_grey(pal_image *img)
{
  int i;
  for (i = 0; i < 256; i++)
    img->dac[i][0] = img->dac[i][1] = img->dac[i][2] = (unsigned char)(i >> 2);
  img->ncolors = 256;
}
