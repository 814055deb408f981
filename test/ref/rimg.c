/*
** rimg.c -- PFM and PPM files and the sRGB curve (see rimg.h).  Bytes are
** written one by one, so the byte order is explicit.
*/
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <math.h>
#include "rimg.h"

int rimg_ext(const char *path, const char *ext) {
  size_t a = strlen(path), b = strlen(ext);
  return a > b && path[a - b - 1] == '.' && !strcasecmp(path + a - b, ext);
}

double rimg_srgb(double v) {
  if (!(v > 0)) return 0;
  if (v >= 1) return 1;
  return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1 / 2.4) - 0.055;
}

double rimg_unsrgb(double c) {
  if (!(c > 0)) return 0;
  if (c >= 1) return 1;
  return c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4);
}

static void put_f32le(FILE *f, float v) {
  unsigned char b[4]; unsigned int u;
  memcpy(&u, &v, 4);
  b[0] = u & 255; b[1] = (u >> 8) & 255; b[2] = (u >> 16) & 255; b[3] = u >> 24;
  fwrite(b, 1, 4, f);
}

static float get_f32(const unsigned char *b, int big) {
  unsigned int u = big ? ((unsigned)b[0] << 24 | (unsigned)b[1] << 16 | (unsigned)b[2] << 8 | b[3])
                       : ((unsigned)b[3] << 24 | (unsigned)b[2] << 16 | (unsigned)b[1] << 8 | b[0]);
  float v; memcpy(&v, &u, 4); return v;
}

int rimg_write_pfm(const char *path, int w, int h, const float *rgb, char *err, int n) {
  FILE *f = fopen(path, "wb");
  int x, y, c;
  if (!f) { snprintf(err, n, "%s: cannot write", path); return 0; }
  fprintf(f, "PF\n%d %d\n-1.0\n", w, h);
  for (y = h - 1; y >= 0; y--)
    for (x = 0; x < w; x++)
      for (c = 0; c < 3; c++) put_f32le(f, rgb[((size_t)y * w + x) * 3 + c]);
  if (fclose(f) != 0) { snprintf(err, n, "%s: write failed", path); return 0; }
  return 1;
}

/* Reads a header token (skipping whitespace and # comments). */
static int pnm_tok(FILE *f, char *buf, int n) {
  int ch, i = 0;
  do { ch = getc(f); if (ch == '#') while (ch != '\n' && ch != EOF) ch = getc(f); }
  while (ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r');
  while (ch != EOF && ch != ' ' && ch != '\t' && ch != '\n' && ch != '\r') {
    if (i < n - 1) buf[i++] = (char)ch;
    ch = getc(f);
  }
  buf[i] = 0;
  return i > 0;
}

int rimg_read_pfm(const char *path, int *w, int *h, float **rgb, char *err, int n) {
  FILE *f = fopen(path, "rb");
  char t[64], sw[64], sh[64], ss[64];
  int x, y, c, nc, big;
  unsigned char b[4];
  float *im;
  if (!f) { snprintf(err, n, "%s: cannot open", path); return 0; }
  if (!pnm_tok(f, t, 64) || (strcmp(t, "PF") && strcmp(t, "Pf")) || !pnm_tok(f, sw, 64) ||
      !pnm_tok(f, sh, 64) || !pnm_tok(f, ss, 64)) {
    fclose(f); snprintf(err, n, "%s: not a PFM file", path); return 0;
  }
  nc = t[1] == 'F' ? 3 : 1;
  *w = atoi(sw); *h = atoi(sh); big = atof(ss) > 0;
  if (*w <= 0 || *h <= 0 || *w > 1 << 15 || *h > 1 << 15) {
    fclose(f); snprintf(err, n, "%s: bad PFM size", path); return 0;
  }
  im = malloc((size_t)*w * *h * 3 * sizeof(float));
  for (y = *h - 1; y >= 0; y--)
    for (x = 0; x < *w; x++)
      for (c = 0; c < nc; c++) {
        if (fread(b, 1, 4, f) != 4) {
          free(im); fclose(f); snprintf(err, n, "%s: short PFM file", path); return 0;
        }
        im[((size_t)y * *w + x) * 3 + c] = get_f32(b, big);
        if (nc == 1) im[((size_t)y * *w + x) * 3 + 1] = im[((size_t)y * *w + x) * 3 + 2] =
                       im[((size_t)y * *w + x) * 3];
      }
  fclose(f);
  *rgb = im;
  return 1;
}

int rimg_write_ppm(const char *path, int w, int h, const float *rgb, double exposure,
                   char *err, int n) {
  FILE *f = fopen(path, "wb");
  size_t i;
  if (!f) { snprintf(err, n, "%s: cannot write", path); return 0; }
  fprintf(f, "P6\n%d %d\n255\n", w, h);
  for (i = 0; i < (size_t)w * h * 3; i++)
    putc((int)floor(255 * rimg_srgb(exposure * rgb[i]) + 0.5), f);
  if (fclose(f) != 0) { snprintf(err, n, "%s: write failed", path); return 0; }
  return 1;
}

int rimg_write(const char *path, int w, int h, const float *rgb, double exposure,
               char *err, int n) {
  if (rimg_ext(path, "exr")) return rimg_write_exr(path, w, h, rgb, err, n);
  if (rimg_ext(path, "ppm")) return rimg_write_ppm(path, w, h, rgb, exposure, err, n);
  return rimg_write_pfm(path, w, h, rgb, err, n);
}

int rimg_read(const char *path, int *w, int *h, float **rgb, char *err, int n) {
  if (rimg_ext(path, "exr")) return rimg_read_exr(path, w, h, rgb, err, n);
  return rimg_read_pfm(path, w, h, rgb, err, n);
}

int rimg_write_set(const char *prog, const char *out, const char *pre,
                   const char *prev, int w, int h, const float *rgb,
                   const float *dir, const float *refl, const float *mask,
                   double expo)
{
  char err[512], path[1024];
  const float *b[3];
  const char *nm[3] = {"direct", "refl", "mask"};
  const char *ext = rimg_ext(out, "exr") ? "exr" : "pfm";
  int i;
  b[0] = dir; b[1] = refl; b[2] = mask;
  if (!rimg_write(out, w, h, rgb, expo, err, sizeof err)) {
    fprintf(stderr, "%s: %s\n", prog, err); return 0;
  }
  if (pre)
    for (i = 0; i < 3; i++) {
      snprintf(path, sizeof path, "%s_%s.%s", pre, nm[i], ext);
      if (!rimg_write(path, w, h, b[i], 1, err, sizeof err)) {
        fprintf(stderr, "%s: %s\n", prog, err); return 0;
      }
    }
  if (prev && !rimg_write_ppm(prev, w, h, rgb, expo, err, sizeof err)) {
    fprintf(stderr, "%s: %s\n", prog, err); return 0;
  }
  return 1;
}
