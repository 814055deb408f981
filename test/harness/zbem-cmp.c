/*
** zbem-cmp -- converts and compares zbem images (test harness; OpenEXR).
**
**   zbem-cmp convert IN OUT [-e K] [-pal6]
**       IN: .pfm .exr (linear radiance) or zbem's .pcx .bmp (8-bit through
**       the palette; radiance = srgb^-1(v/255) / K, K = exposure, default
**       1; -pal6: palette bytes are 6-bit DAC values << 2), .ppm (P6).
**       OUT: .exr .pfm or .ppm (sRGB preview at exposure K).
**   zbem-cmp compare TEST REF [-m MASK [-mc CH]] [-e K] [-pal6] [-noclip]
**                    [-d DIFF.exr|.pfm|.ppm] [-ds SCALE]
**       REF is the reference.  Over all pixels, or the non-zero pixels of
**       MASK (channel CH 0..2, or any channel), prints one line:
**         rmse=R rel_l1=L max=M psnr=P n=N
**       rmse and max of linear radiance (all channels), rel_l1 = sum|a-b| /
**       sum|b|, psnr of the displayed sRGB(K * radiance) images clipped to
**       [0,1] (peak 1; "inf" when they are equal), n = pixels compared.
**       -d writes a false-colour difference image (hcmp.h).
**       -noclip leaves out pixels whose reference displays at or above
**       white (K * radiance >= 1 in a channel): an 8-bit image cannot
**       tell their radiance.
**   zbem-cmp black TEST REF [-t F] [-floor V] [-m MASK] [-v]
**       Seam specks: counts the pixels of TEST that are dark where REF is
**       not, at the pixel nor at any of its 4 neighbours: TEST's channel
**       mean below F (default 0.5) times the least REF channel mean of
**       those 5 (so a silhouette or shadow edge a pixel off does not
**       count; nor where that least REF mean is at most V, default
**       0.005: too dark to tell); -m: not the pixels of MASK's channel 2 (zref's mirror
**       pixels, whose error is the reflection's); prints "black=N" (-v:
**       also each pixel "x y test ref").
** Exit status 0, or 2 on a usage or file error.
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include "hcmp.h"
#include "../ref/rimg.h"

static int usage(void) {
  fprintf(stderr, "usage: zbem-cmp convert IN OUT [-e K] [-pal6]\n"
                  "       zbem-cmp compare TEST REF [-m MASK [-mc CH]] [-e K] [-pal6] [-noclip] [-d DIFF] [-ds SCALE]\n"
                  "       zbem-cmp black TEST REF [-t F] [-floor V] [-m MASK] [-v]\n");
  return 2;
}

static double mean3(const float *p) { return (p[0] + p[1] + p[2]) / 3.0; }

/* zbem-cmp black: TEST darker than F times REF at the pixel and its 4
** neighbours. */
static long count_black(const float *a, const float *b, const float *m, int w, int h,
                        double f, double fl, int verbose) {
  long n = 0;
  int x, y, k;
  static const int dx[5] = {0, 1, -1, 0, 0}, dy[5] = {0, 0, 0, 1, -1};
  for (y = 0; y < h; y++) for (x = 0; x < w; x++) {
    double lo = INFINITY, t = mean3(a + 3 * ((size_t)y * w + x));
    for (k = 0; k < 5; k++) {
      int u = x + dx[k], v = y + dy[k];
      double r;
      if (u < 0 || u >= w || v < 0 || v >= h) continue;
      r = mean3(b + 3 * ((size_t)v * w + u));
      if (r < lo) lo = r;
    }
    if (!(lo > fl) || t >= f * lo) continue;
    if (m && m[3 * ((size_t)y * w + x) + 2] != 0) continue;
    if (verbose) printf("%d %d %.6g %.6g\n", x, y, t, mean3(b + 3 * ((size_t)y * w + x)));
    n++;
  }
  return n;
}

int main(int argc, char **argv) {
  const char *f1 = NULL, *f2 = NULL, *maskp = NULL, *diffp = NULL;
  double ex = 1, ds = 0, bt = 0.5, bf = 0.005;
  int pal6 = 0, ch = -1, i, w1, h1, w2, h2, noclip = 0, verbose = 0;
  float *a, *b, *m = NULL;
  char err[512];
  if (argc < 4) return usage();
  for (i = 2; i < argc; i++) {
    if (!strcmp(argv[i], "-e") && i + 1 < argc) ex = atof(argv[++i]);
    else if (!strcmp(argv[i], "-pal6")) pal6 = 1;
    else if (!strcmp(argv[i], "-noclip")) noclip = 1;
    else if (!strcmp(argv[i], "-v")) verbose = 1;
    else if (!strcmp(argv[i], "-t") && i + 1 < argc) bt = atof(argv[++i]);
    else if (!strcmp(argv[i], "-floor") && i + 1 < argc) bf = atof(argv[++i]);
    else if (!strcmp(argv[i], "-m") && i + 1 < argc) maskp = argv[++i];
    else if (!strcmp(argv[i], "-mc") && i + 1 < argc) ch = atoi(argv[++i]);
    else if (!strcmp(argv[i], "-d") && i + 1 < argc) diffp = argv[++i];
    else if (!strcmp(argv[i], "-ds") && i + 1 < argc) ds = atof(argv[++i]);
    else if (argv[i][0] == '-' && argv[i][1]) return usage();
    else if (!f1) f1 = argv[i];
    else if (!f2) f2 = argv[i];
    else return usage();
  }
  if (!f1 || !f2 || !(ex > 0) || ch > 2) return usage();
  if (!hcmp_read(f1, ex, pal6, &w1, &h1, &a, err, sizeof err)) { fprintf(stderr, "zbem-cmp: %s\n", err); return 2; }
  if (!strcmp(argv[1], "convert")) {
    if (!rimg_write(f2, w1, h1, a, ex, err, sizeof err)) { fprintf(stderr, "zbem-cmp: %s\n", err); return 2; }
    return 0;
  }
  if (strcmp(argv[1], "compare") && strcmp(argv[1], "black")) return usage();
  if (!hcmp_read(f2, ex, pal6, &w2, &h2, &b, err, sizeof err)) { fprintf(stderr, "zbem-cmp: %s\n", err); return 2; }
  if (w1 != w2 || h1 != h2) { fprintf(stderr, "zbem-cmp: sizes differ: %dx%d and %dx%d\n", w1, h1, w2, h2); return 2; }
  if (maskp) {
    int wm, hm;
    if (!hcmp_read(maskp, 1, 0, &wm, &hm, &m, err, sizeof err)) { fprintf(stderr, "zbem-cmp: %s\n", err); return 2; }
    if (wm != w1 || hm != h1) { fprintf(stderr, "zbem-cmp: mask size %dx%d, images %dx%d\n", wm, hm, w1, h1); return 2; }
  }
  if (!strcmp(argv[1], "black")) {
    long n = count_black(a, b, m, w1, h1, bt, bf, verbose);
    printf("black=%ld\n", n);
    return 0;
  }
  if (noclip) {                 /* fold "not clipped" into the mask */
    size_t q, np = (size_t)w1 * h1;
    if (!m) { m = malloc(np * 3 * sizeof(float)); for (q = 0; q < np * 3; q++) m[q] = 1; ch = -1; }
    for (q = 0; q < np; q++)
      if (ex * b[3 * q] >= 1 || ex * b[3 * q + 1] >= 1 || ex * b[3 * q + 2] >= 1)
        m[3 * q] = m[3 * q + 1] = m[3 * q + 2] = 0;
  }
  {
    hcmp_stats st;
    hcmp_compare(a, b, m, ch, w1, h1, ex, &st);
    printf("rmse=%.9g rel_l1=%.9g max=%.9g psnr=%.6g n=%ld\n", st.rmse, st.rel_l1, st.max, st.psnr, st.n);
  }
  if (diffp) {
    float *d = malloc((size_t)w1 * h1 * 3 * sizeof(float));
    hcmp_diff(a, b, m, ch, w1, h1, ds, ex, d);
    if (!rimg_write(diffp, w1, h1, d, 1, err, sizeof err)) { fprintf(stderr, "zbem-cmp: %s\n", err); return 2; }
    free(d);
  }
  return 0;
}
