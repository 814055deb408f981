/*
** test_harness.c -- tests of the comparison harness (hcmp, rimg, hexr).
** Expected figures come from the perturbation's algebra, not from runs:
**   identical images            rmse = rel_l1 = max = 0, psnr = inf
**   b + c (all displayed white) rmse = max = c, rel_l1 = 3nc / sum b,
**                               psnr = inf (clipped display)
**   1.01 b (b in the linear     rel_l1 = 0.01, rmse = 0.01 rms(b),
**     toe of sRGB)              max = 0.01 max(b), psnr = -10 log10(
**                               mean((12.92 * 0.01 * b)^2))
**   spike s at one value        rmse = s / sqrt(3n), max = s,
**                               rel_l1 = s / sum b
**   masks                       the same over the mask's pixels only
** plus PFM and EXR round trips (orientation, bit-exact floats) and PCX/BMP
** decoding through the palette and the inverse display curve.
*/
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include "hcmp.h"
#include "../ref/rimg.h"
#include "../tgroup.h"

static char tmpdir[256];

static int close_rel(double a, double b, double tol) { return fabs(a - b) <= tol * fabs(b); }

static unsigned rs = 12345;
static double urand(void) { rs = rs * 1103515245u + 12345u; return ((rs >> 8) & 0xffffff) / 16777216.0; }

enum { W = 37, H = 23 };        /* odd, non-square */

static void test_metrics(void) {
  static float a[W * H * 3], b[W * H * 3], m[W * H * 3];
  hcmp_stats st;
  double sum = 0, sq = 0, mx = 0, c = 0.01, s = 0.5, want, dsq = 0;
  int i, n = W * H, nm = 0;
  for (i = 0; i < 3 * n; i++) { b[i] = (float)(0.1 + 0.5 * urand()); sum += b[i]; }
  memcpy(a, b, sizeof a);
  hcmp_compare(a, b, NULL, -1, W, H, 1, &st);
  t_expect("identical: rmse 0", st.rmse == 0, 0, st.rmse);
  t_expect("identical: rel_l1 0", st.rel_l1 == 0, 0, st.rel_l1);
  t_expect("identical: max 0", st.max == 0, 0, st.max);
  t_expect("identical: psnr inf", isinf(st.psnr), INFINITY, st.psnr);
  t_expect("identical: n = pixels", st.n == n, n, (double)st.n);
  /* constant: exposure 10 puts every pixel of both images above white */
  for (i = 0; i < 3 * n; i++) a[i] = (float)(b[i] + c);
  hcmp_compare(a, b, NULL, -1, W, H, 10, &st);
  t_expect("add constant: rmse = c", close_rel(st.rmse, c, 1e-4), c, st.rmse);
  t_expect("add constant: max = c", close_rel(st.max, c, 1e-4), c, st.max);
  want = 3 * n * c / sum;
  t_expect("add constant: rel_l1 = 3nc / sum b", close_rel(st.rel_l1, want, 1e-4), want, st.rel_l1);
  t_expect("add constant: psnr inf when both clip to white", isinf(st.psnr), INFINITY, st.psnr);
  /* scale: values in the linear toe of sRGB (v <= 0.0031308) */
  sum = 0;
  for (i = 0; i < 3 * n; i++) {
    b[i] = (float)(0.0001 + 0.002 * urand()); a[i] = (float)(1.01 * (double)b[i]);
    sum += b[i]; sq += (double)b[i] * b[i]; mx = fmax(mx, b[i]);
    dsq += pow(12.92 * 0.01 * b[i], 2);
  }
  hcmp_compare(a, b, NULL, -1, W, H, 1, &st);
  t_expect("scale 1.01: rel_l1 = 0.01", close_rel(st.rel_l1, 0.01, 1e-4), 0.01, st.rel_l1);
  want = 0.01 * sqrt(sq / (3 * n));
  t_expect("scale 1.01: rmse = 0.01 rms(b)", close_rel(st.rmse, want, 1e-4), want, st.rmse);
  t_expect("scale 1.01: max = 0.01 max(b)", close_rel(st.max, 0.01 * mx, 1e-3), 0.01 * mx, st.max);
  want = -10 * log10(dsq / (3 * n));
  t_expect("scale 1.01: psnr from the sRGB toe slope 12.92", fabs(st.psnr - want) < 1e-3, want, st.psnr);
  /* spike */
  memcpy(a, b, sizeof a);
  a[3 * (7 * W + 11) + 1] += (float)s;
  s = (double)a[3 * (7 * W + 11) + 1] - b[3 * (7 * W + 11) + 1];
  hcmp_compare(a, b, NULL, -1, W, H, 1, &st);
  want = s / sqrt(3.0 * n);
  t_expect("spike: rmse = s / sqrt(3n)", close_rel(st.rmse, want, 1e-6), want, st.rmse);
  t_expect("spike: max = s", close_rel(st.max, s, 1e-6), s, st.max);
  t_expect("spike: rel_l1 = s / sum b", close_rel(st.rel_l1, s / sum, 1e-4), s / sum, st.rel_l1);
  /* mask: the left half's green channel; the spike at x = 11 is inside */
  memset(m, 0, sizeof m);
  for (i = 0; i < n; i++) if (i % W < W / 2) { m[3 * i + 1] = 1; nm++; }
  hcmp_compare(a, b, m, 1, W, H, 1, &st);
  t_expect("mask: n = mask pixels", st.n == nm, nm, (double)st.n);
  want = s / sqrt(3.0 * nm);
  t_expect("mask: spike inside, rmse = s / sqrt(3 n_mask)", close_rel(st.rmse, want, 1e-6), want, st.rmse);
  hcmp_compare(a, b, m, 0, W, H, 1, &st);
  t_expect("mask: empty channel compares nothing", st.n == 0 && st.rmse == 0, 0, (double)st.n);
  for (i = 0; i < n; i++) m[3 * i + 1] = i % W >= W / 2;
  hcmp_compare(a, b, m, -1, W, H, 1, &st);
  t_expect("mask: spike outside gives zero", st.rmse == 0 && st.max == 0 && isinf(st.psnr), 0, st.rmse);
  /* diff image: the spike is the brightest red, masked-out pixels grey */
  {
    static float d[W * H * 3];
    hcmp_diff(a, b, NULL, -1, W, H, 0, 1, d);
    t_expect("diff: spike is full red", d[3 * (7 * W + 11)] == 1 && d[3 * (7 * W + 11) + 2] == 0, 1, d[3 * (7 * W + 11)]);
    t_expect("diff: elsewhere black", d[0] == 0 && d[1] == 0 && d[2] == 0, 0, d[0]);
  }
}

static void test_files(void) {
  static float a[W * H * 3];
  float *b = NULL;
  char path[512], err[512];
  int i, w = 0, h = 0, same;
  FILE *f;
  unsigned char hdr[64];
  for (i = 0; i < 3 * W * H; i++) a[i] = (float)(urand() * 100 - 10);
  a[0] = 1.0f; a[1] = 2.0f; a[2] = 3.0f;                 /* top-left */
  snprintf(path, sizeof path, "%s/t.pfm", tmpdir);
  same = rimg_write_pfm(path, W, H, a, err, sizeof err) && rimg_read(path, &w, &h, &b, err, sizeof err) &&
         w == W && h == H && !memcmp(a, b, sizeof a);
  t_expect("PFM round trip is bit-exact", same, 1, same);
  free(b); b = NULL;
  /* PFM stores the bottom row first: the top-left pixel is the first of the
     last row in the file */
  f = fopen(path, "rb");
  if (f && fread(hdr, 1, 14, f) == 14) {
    unsigned char px[4]; float v;
    fseek(f, (long)14 + (long)(H - 1) * W * 12, SEEK_SET);
    if (fread(px, 1, 4, f) != 4) px[0] = px[1] = px[2] = px[3] = 0;
    v = 0; { unsigned u = px[0] | px[1] << 8 | px[2] << 16 | (unsigned)px[3] << 24; memcpy(&v, &u, 4); }
    t_expect("PFM rows bottom to top, little-endian, scale -1.0",
          !memcmp(hdr, "PF\n37 23\n-1.0\n", 14) && v == 1.0f, 1, v);
  } else t_expect("PFM header readable", 0, 1, 0);
  if (f) fclose(f);
  if (rimg_have_exr()) {
    snprintf(path, sizeof path, "%s/t.exr", tmpdir);
    same = rimg_write_exr(path, W, H, a, err, sizeof err) && rimg_read(path, &w, &h, &b, err, sizeof err) &&
           w == W && h == H && !memcmp(a, b, sizeof a);
    if (!same) printf("  (%s)\n", err);
    t_expect("EXR round trip is bit-exact (float channels)", same, 1, same);
    free(b); b = NULL;
  }
}

static void put16(unsigned char *p, unsigned v) { p[0] = v & 255; p[1] = v >> 8; }
static void put32(unsigned char *p, unsigned long v) { p[0] = v & 255; p[1] = (v >> 8) & 255; p[2] = (v >> 16) & 255; p[3] = (v >> 24) & 255; }

/* An 8-bit image of index(x,y) = (x * 7 + y * 13) % 251 except a run of 70
** equal indices 200 on row 1 (RLE run longer than 63). */
static int idx(int x, int y) { return y == 1 && x < 70 ? 200 : (x * 7 + y * 13) % 251; }

enum { PW = 75, PH = 4 };

/* Reads the 8-bit test image at path through the harness: 1 when it is
** PW x PH, with *worst the largest relative error against the palette's
** colours through the inverse sRGB curve divided by the exposure ex. */
static int read_8bit(const char *path, const unsigned char *pal, double ex, double *worst) {
  int w, h, x, y, i;
  float *im;
  char err[256];
  *worst = 0;
  if (!hcmp_read(path, ex, 0, &w, &h, &im, err, sizeof err) || w != PW || h != PH) {
    printf("  (%s)\n", err);
    return 0;
  }
  for (y = 0; y < PH; y++) for (x = 0; x < PW; x++) for (i = 0; i < 3; i++) {
    double c = pal[idx(x, y) * 3 + i] / 255.0;
    double want = (c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4)) / ex;
    *worst = fmax(*worst, fabs(im[(y * PW + x) * 3 + i] - want) / fmax(want, 1e-6));
  }
  free(im);
  return 1;
}

static void test_8bit(void) {
  static unsigned char buf[65536];
  unsigned char pal[768];
  char path[512];
  double ex = 2, worst = 0;
  int i, x, y, ok;
  long n = 0;
  FILE *f;
  for (i = 0; i < 768; i++) pal[i] = (unsigned char)((i * 37 + 11) % 256);
  /* PCX, RLE: values >= 0xC0 need a count byte even alone */
  memset(buf, 0, 128);
  buf[0] = 10; buf[1] = 5; buf[2] = 1; buf[3] = 8;
  put16(buf + 8, PW - 1); put16(buf + 10, PH - 1); buf[65] = 1; put16(buf + 66, PW + 1);
  n = 128;
  for (y = 0; y < PH; y++) {
    x = 0;
    while (x < PW + 1) {
      int v = x < PW ? idx(x, y) : 0, run = 1;
      while (x + run < PW && run < 63 && idx(x + run, y) == v) run++;
      if (run > 1 || v >= 0xC0) { buf[n++] = (unsigned char)(0xC0 | run); }
      buf[n++] = (unsigned char)v; x += run;
    }
  }
  buf[n++] = 12; memcpy(buf + n, pal, 768); n += 768;
  snprintf(path, sizeof path, "%s/t.pcx", tmpdir);
  f = fopen(path, "wb"); fwrite(buf, 1, (size_t)n, f); fclose(f);
  ok = read_8bit(path, pal, ex, &worst);
  t_expect("PCX: palette + inverse sRGB / exposure (rel err < 1e-6)", ok && worst < 1e-6, 0, worst);
  /* BMP 8-bit, bottom-up, rows padded to 4 bytes, BGRA palette */
  {
    long stride = (PW + 3) / 4 * 4, off = 14 + 40 + 1024;
    memset(buf, 0, (size_t)(off + stride * PH));
    buf[0] = 'B'; buf[1] = 'M'; put32(buf + 2, (unsigned long)(off + stride * PH)); put32(buf + 10, (unsigned long)off);
    put32(buf + 14, 40); put32(buf + 18, PW); put32(buf + 22, PH); put16(buf + 26, 1); put16(buf + 28, 8);
    put32(buf + 46, 256);
    for (i = 0; i < 256; i++) { buf[54 + 4 * i] = pal[3 * i + 2]; buf[55 + 4 * i] = pal[3 * i + 1]; buf[56 + 4 * i] = pal[3 * i]; }
    for (y = 0; y < PH; y++) for (x = 0; x < PW; x++) buf[off + stride * (PH - 1 - y) + x] = (unsigned char)idx(x, y);
    snprintf(path, sizeof path, "%s/t.bmp", tmpdir);
    f = fopen(path, "wb"); fwrite(buf, 1, (size_t)(off + stride * PH), f); fclose(f);
    ok = read_8bit(path, pal, ex, &worst);
    t_expect("BMP: bottom-up rows, palette, inverse sRGB / exposure", ok && worst < 1e-6, 0, worst);
  }
  /* pal6: byte 252 = DAC 63 = white */
  {
    double c = rimg_unsrgb(1.0);
    t_expect("sRGB inverse of 1 is 1", c == 1, 1, c);
    c = rimg_srgb(rimg_unsrgb(0.5));
    t_expect("sRGB curve inverts", fabs(c - 0.5) < 1e-12, 0.5, c);
  }
}

int main(void) {
  const char *t = getenv("TMPDIR");
  snprintf(tmpdir, sizeof tmpdir, "%s/test_harnessXXXXXX", t ? t : "/tmp");
  if (!mkdtemp(tmpdir)) { t_check("mkdtemp", 0, "%s", tmpdir); return t_finish(); }
  test_metrics();
  test_files();
  test_8bit();
  {
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    if (system(cmd) != 0) printf("(could not remove %s)\n", tmpdir);
  }
  return t_finish();
}
