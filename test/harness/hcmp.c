/*
** hcmp.c -- reading zbem's 8-bit images and comparing images (hcmp.h).
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include "hcmp.h"
#include "../ref/rimg.h"

static unsigned char *slurp(const char *path, long *len) {
  FILE *f = fopen(path, "rb");
  unsigned char *b;
  if (!f) return NULL;
  fseek(f, 0, SEEK_END); *len = ftell(f); fseek(f, 0, SEEK_SET);
  b = malloc((size_t)*len + 1);
  if (fread(b, 1, (size_t)*len, f) != (size_t)*len) { free(b); b = NULL; }
  fclose(f);
  return b;
}

static unsigned u16(const unsigned char *p) { return p[0] | (unsigned)p[1] << 8; }
static long s32(const unsigned char *p) {
  unsigned long u = p[0] | (unsigned long)p[1] << 8 | (unsigned long)p[2] << 16 | (unsigned long)p[3] << 24;
  return u >= 0x80000000UL ? (long)(u - 0x80000000UL) - 0x7fffffffL - 1 : (long)u;
}

static float lin(int v, double exposure, int pal6) {
  double c = pal6 ? (v >> 2) / 63.0 : v / 255.0;
  return (float)(rimg_unsrgb(c) / exposure);
}

/* PCX version 5, 8 bits, 1 plane, RLE, 256-colour palette at the end. */
static int read_pcx(const unsigned char *b, long len, double ex, int pal6, int *w,
                    int *h, float **rgb, char *err, int n, const char *path) {
  int x, y, bpl, ww, hh;
  long pos = 128;
  const unsigned char *pal;
  float *im; unsigned char *line;
  if (len < 128 + 769 || b[0] != 10 || b[2] != 1 || b[3] != 8 || b[65] != 1 ||
      b[len - 769] != 12) {
    snprintf(err, n, "%s: not an 8-bit 256-colour PCX", path); return 0;
  }
  ww = (int)u16(b + 8) - (int)u16(b + 4) + 1; hh = (int)u16(b + 10) - (int)u16(b + 6) + 1;
  bpl = (int)u16(b + 66);
  if (ww <= 0 || hh <= 0 || bpl < ww) { snprintf(err, n, "%s: bad PCX header", path); return 0; }
  pal = b + len - 768;
  im = malloc((size_t)ww * hh * 3 * sizeof(float));
  line = malloc((size_t)bpl);
  for (y = 0; y < hh; y++) {
    x = 0;
    while (x < bpl) {
      int c, cnt = 1;
      if (pos >= len - 769) { free(im); free(line); snprintf(err, n, "%s: short PCX data", path); return 0; }
      c = b[pos++];
      if (c >= 0xC0) { cnt = c & 0x3F; c = b[pos++]; }
      while (cnt-- > 0 && x < bpl) line[x++] = (unsigned char)c;
    }
    for (x = 0; x < ww; x++) {
      int k;
      for (k = 0; k < 3; k++) im[((size_t)y * ww + x) * 3 + k] = lin(pal[line[x] * 3 + k], ex, pal6);
    }
  }
  free(line);
  *w = ww; *h = hh; *rgb = im;
  return 1;
}

/* BMP: 8-bit palettized or 24-bit, uncompressed, bottom-up or top-down. */
static int read_bmp(const unsigned char *b, long len, double ex, int pal6, int *w,
                    int *h, float **rgb, char *err, int n, const char *path) {
  long off, hdr, ww, hh, stride, ncol, x, y;
  int bpp, top = 0;
  const unsigned char *pal;
  float *im;
  if (len < 54 || b[0] != 'B' || b[1] != 'M') { snprintf(err, n, "%s: not a BMP", path); return 0; }
  off = s32(b + 10); hdr = s32(b + 14); ww = s32(b + 18); hh = s32(b + 22);
  bpp = (int)u16(b + 28);
  if (hh < 0) { top = 1; hh = -hh; }
  if (s32(b + 30) != 0 || (bpp != 8 && bpp != 24) || ww <= 0 || hh <= 0 || ww > 32768 || hh > 32768) {
    snprintf(err, n, "%s: only uncompressed 8- or 24-bit BMP is read", path); return 0;
  }
  stride = ((ww * bpp / 8) + 3) / 4 * 4;
  if (off + stride * hh > len) { snprintf(err, n, "%s: short BMP data", path); return 0; }
  ncol = s32(b + 46); if (ncol == 0) ncol = 256;
  pal = b + 14 + hdr;
  im = malloc((size_t)ww * hh * 3 * sizeof(float));
  for (y = 0; y < hh; y++) {
    const unsigned char *row = b + off + stride * (top ? y : hh - 1 - y);
    for (x = 0; x < ww; x++) {
      const unsigned char *bgr;
      int k;
      if (bpp == 8) {
        if (row[x] >= ncol) { free(im); snprintf(err, n, "%s: index beyond palette", path); return 0; }
        bgr = pal + 4 * row[x];
      } else bgr = row + 3 * x;
      for (k = 0; k < 3; k++) im[((size_t)y * ww + x) * 3 + k] = lin(bgr[2 - k], ex, bpp == 8 && pal6);
    }
  }
  *w = (int)ww; *h = (int)hh; *rgb = im;
  return 1;
}

/* Binary P6 with maxval 255. */
static int read_ppm(const unsigned char *b, long len, double ex, int *w, int *h,
                    float **rgb, char *err, int n, const char *path) {
  int v[3], k = 0;
  long pos = 2, i;
  float *im;
  if (len < 2 || b[0] != 'P' || b[1] != '6') { snprintf(err, n, "%s: not a P6 PPM", path); return 0; }
  while (k < 3) {
    while (pos < len && (b[pos] == ' ' || b[pos] == '\n' || b[pos] == '\r' || b[pos] == '\t' || b[pos] == '#')) {
      if (b[pos] == '#') while (pos < len && b[pos] != '\n') pos++;
      else pos++;
    }
    v[k] = 0;
    while (pos < len && b[pos] >= '0' && b[pos] <= '9') v[k] = v[k] * 10 + (b[pos++] - '0');
    k++;
  }
  pos++;
  if (v[2] != 255 || v[0] <= 0 || v[1] <= 0 || pos + (long)v[0] * v[1] * 3 > len) {
    snprintf(err, n, "%s: bad PPM", path); return 0;
  }
  im = malloc((size_t)v[0] * v[1] * 3 * sizeof(float));
  for (i = 0; i < (long)v[0] * v[1] * 3; i++) im[i] = lin(b[pos + i], ex, 0);
  *w = v[0]; *h = v[1]; *rgb = im;
  return 1;
}

int hcmp_read(const char *path, double exposure, int pal6, int *w, int *h,
              float **rgb, char *err, int n) {
  long len; unsigned char *b; int ok;
  if (rimg_ext(path, "pfm") || rimg_ext(path, "exr")) return rimg_read(path, w, h, rgb, err, n);
  if (!(exposure > 0)) { snprintf(err, n, "exposure must be > 0"); return 0; }
  b = slurp(path, &len);
  if (!b) { snprintf(err, n, "%s: cannot read", path); return 0; }
  if (rimg_ext(path, "pcx")) ok = read_pcx(b, len, exposure, pal6, w, h, rgb, err, n, path);
  else if (rimg_ext(path, "bmp")) ok = read_bmp(b, len, exposure, pal6, w, h, rgb, err, n, path);
  else if (rimg_ext(path, "ppm")) ok = read_ppm(b, len, exposure, w, h, rgb, err, n, path);
  else { snprintf(err, n, "%s: unknown image kind (pfm exr pcx bmp ppm)", path); ok = 0; }
  free(b);
  return ok;
}

static int inmask(const float *mask, int ch, size_t i) {
  if (!mask) return 1;
  if (ch >= 0) return mask[3 * i + ch] != 0;
  return mask[3 * i] != 0 || mask[3 * i + 1] != 0 || mask[3 * i + 2] != 0;
}

void hcmp_compare(const float *a, const float *b, const float *mask, int ch,
                  int w, int h, double exposure, hcmp_stats *st) {
  size_t i, np = (size_t)w * h;
  double se = 0, ad = 0, ab = 0, mx = 0, sd = 0;
  long cnt = 0;
  int k;
  for (i = 0; i < np; i++) {
    if (!inmask(mask, ch, i)) continue;
    cnt++;
    for (k = 0; k < 3; k++) {
      double x = a[3 * i + k], y = b[3 * i + k], d = x - y;
      double dd = rimg_srgb(exposure * x) - rimg_srgb(exposure * y);
      se += d * d; ad += fabs(d); ab += fabs(y); sd += dd * dd;
      if (fabs(d) > mx) mx = fabs(d);
    }
  }
  st->n = cnt;
  st->rmse = cnt ? sqrt(se / (3.0 * cnt)) : 0;
  st->rel_l1 = ab > 0 ? ad / ab : (ad > 0 ? INFINITY : 0);
  st->max = mx;
  st->psnr = sd > 0 ? 10 * log10(3.0 * cnt / sd) : INFINITY;
}

void hcmp_diff(const float *a, const float *b, const float *mask, int ch,
               int w, int h, double scale, double exposure, float *out) {
  size_t i, np = (size_t)w * h;
  if (scale <= 0) {
    for (i = 0; i < np; i++) if (inmask(mask, ch, i)) {
      double d = fabs(((double)a[3 * i] - b[3 * i] + ((double)a[3 * i + 1] - b[3 * i + 1]) +
                       ((double)a[3 * i + 2] - b[3 * i + 2])) / 3);
      if (d > scale) scale = d;
    }
    if (scale <= 0) scale = 1;
  }
  for (i = 0; i < np; i++) {
    double d = ((double)a[3 * i] - b[3 * i] + ((double)a[3 * i + 1] - b[3 * i + 1]) +
                ((double)a[3 * i + 2] - b[3 * i + 2])) / 3;
    double t = fmin(1, fabs(d) / scale);
    if (!inmask(mask, ch, i)) {
      double g = 0.25 * rimg_srgb(exposure * (b[3 * i] + b[3 * i + 1] + b[3 * i + 2]) / 3);
      out[3 * i] = out[3 * i + 1] = out[3 * i + 2] = (float)rimg_unsrgb(g);
      continue;
    }
    out[3 * i] = (float)(d > 0 ? t : 0);
    out[3 * i + 1] = (float)(0.5 * t * t);
    out[3 * i + 2] = (float)(d < 0 ? t : 0);
  }
}
