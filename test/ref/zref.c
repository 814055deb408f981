/*
** zref -- the exact reference image of a zbem scene (test/bench only).
**
**   zref [options] scene.nff
**     -o FILE      total linear radiance, .pfm or .exr (default zref.pfm)
**     -c PREFIX    also PREFIX_direct, PREFIX_refl, PREFIX_mask (same kind):
**                  direct+ambient part and reflected-light part of the
**                  non-mirror pixels; mask R caustic, G direct, B mirror
**     -p FILE.ppm  sRGB preview at the scene's exposure (or -e)
**     -r WxH       image size (default: the scene's resolution)
**     -aa N        N x N samples per pixel (default 1: pixel centres), a
**                  box filter over the pixel (rref_pixel)
**     -conv T      the caustic region (mask R, found at pixel centres)
**                  converged: each of its pixels at N x N samples, N =
**                  2, 4, 8, ... until N/2 and N agree to T there, i.e.
**                  |v_N/2 - v_N| <= T (v_N + mean v) / 2 summed over the
**                  channels (so sum |v_N/2 - v_N| <= T sum v_N over the
**                  region), N at most -aamax; every other pixel at its
**                  centre (-aa 1).  T = 0: every region pixel at -aamax.
**                  Reports on stderr, and in PREFIX_conv.txt with -c:
**                  "conv: tol=T pixels=P agree=A aa_max=N unconverged=U
**                  hist=N:count,...", A = sum |v_N/2 - v_N| / sum v_N
**                  over the region at each pixel's final N
**     -aamax N     largest N for -conv (default 64)
**     -b N         mirror bounces followed for eye rays (default 1; the
**                  surface found after the last bounce is shaded diffuse)
**     -s N         Newton seeds per mirror: N x N (default 8)
**     -noerode     keep silhouette pixels in the masks
**     -e K         exposure for -p
**     -v           progress
** What it computes: doc/DESIGN.txt sections 3-4 exactly for the analytic
** mirrors: direct light with ray-cast shadows, ambient, reflected light
** summed over every specular path light -> mirror -> point (one mirror
** bounce), mirrors shown by ray-traced reflection.  Not included: Phong
** highlights, light that meets two mirrors before a diffuse surface,
** transmission.  Prints the render time on stderr.
*/
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <math.h>
#include "rref.h"
#include "rimg.h"

/* -conv: the caustic region's pixels re-rendered at N x N samples, N
** doubled per pixel until N/2 and N agree (see the top). */
typedef struct { double tol; int aamax; double agree; long pixels, unconv;
                 long hist[16]; int nmax; } rconv;

static void conv_region(const rscene *s, const rrender *rr, rimage *im, rconv *cv) {
  size_t np = (size_t)im->w * im->h, q;
  double mean = 0, sd = 0, sv = 0;
  long n = 0;
  int c;
  for (q = 0; q < np; q++) if (im->mask[3 * q] > 0) {
    n++;
    for (c = 0; c < 3; c++) mean += fabs(im->rgb[3 * q + c]);
  }
  cv->pixels = n; cv->unconv = 0; cv->nmax = 1; memset(cv->hist, 0, sizeof cv->hist);
  if (!n) { cv->agree = 0; return; }
  mean /= n;
  for (q = 0; q < np; q++) {
    double v[3], d = 0, tot = 0;
    int N, k = 0, i = (int)(q % im->w), j = (int)(q / im->w);
    if (im->mask[3 * q] <= 0) continue;
    for (c = 0; c < 3; c++) v[c] = im->rgb[3 * q + c];
    for (N = 2; N <= cv->aamax; N *= 2) {
      double rgb[3], dir[3], refl[3];
      int mir, prim;
      rref_pixel(s, rr, im->w, im->h, i, j, N, rgb, dir, refl, &mir, &prim);
      for (d = 0, tot = 0, c = 0; c < 3; c++) {
        d += fabs(rgb[c] - v[c]); tot += fabs(rgb[c]);
        v[c] = rgb[c];
        im->rgb[3 * q + c] = (float)rgb[c];
        im->dir[3 * q + c] = (float)dir[c];
        im->refl[3 * q + c] = (float)refl[c];
      }
      k++;
      if (d <= 0.5 * cv->tol * (tot + mean)) break;
    }
    if (N > cv->aamax) { cv->unconv++; N /= 2; }
    if (N > cv->nmax) cv->nmax = N;
    cv->hist[k < 16 ? k : 15]++;
    sd += d; sv += tot;
  }
  cv->agree = sv > 0 ? sd / sv : 0;
}

static int usage(void) {
  fprintf(stderr, "usage: zref [-o out.pfm|out.exr] [-c prefix] [-p preview.ppm] [-r WxH] "
                  "[-aa N | -conv T [-aamax N]] [-b N] [-s N] [-e K] [-noerode] [-v] scene.nff\n");
  return 2;
}

int main(int argc, char **argv) {
  int i;
  double t0, t1;
  char err[512];
  rscene s; rimage im; ropts ro = {8, 16}; rrender rr; rtool t;
  rconv cv = {-1, 64, 0, 0, 0, {0}, 0};
  memset(&rr, 0, sizeof rr);
  rr.bounces = 1; rr.aa = 1; rr.refl = rref_refl_exact; rr.ctx = &ro;
  rtool_init(&t, "zref.pfm");
  for (i = 1; i < argc; i++) {
    int k = rtool_arg(&t, &rr, argc, argv, &i);
    if (k < 0) return usage();
    if (k > 0) continue;
    if (!strcmp(argv[i], "-s") && i + 1 < argc) ro.nseed = atoi(argv[++i]);
    else if (!strcmp(argv[i], "-conv") && i + 1 < argc) cv.tol = atof(argv[++i]);
    else if (!strcmp(argv[i], "-aamax") && i + 1 < argc) cv.aamax = atoi(argv[++i]);
    else return usage();
  }
  if (!t.scene || (cv.tol >= 0 && rr.aa != 1) || cv.aamax < 2 || cv.aamax > 1024) return usage();
  if (!rref_load(&s, t.scene, err, sizeof err)) { fprintf(stderr, "zref: %s\n", err); return 1; }
  if (t.w <= 0 || t.h <= 0) { t.w = s.w; t.h = s.h; }
  if (t.expo < 0) t.expo = s.exposure;
  t0 = rtool_now();
  if (!rref_render(&s, &rr, t.w, t.h, &im)) { fprintf(stderr, "zref: out of memory\n"); return 1; }
  rref_masks(&im, t.erode);
  if (cv.tol >= 0) conv_region(&s, &rr, &im, &cv);
  t1 = rtool_now();
  fprintf(stderr, "zref: %s %dx%d in %.3f s\n", t.scene, t.w, t.h, t1 - t0);
  if (cv.tol >= 0) {
    char line[512], *e = line;
    int k;
    FILE *f;
    e += sprintf(e, "conv: tol=%g pixels=%ld agree=%.6g aa_max=%d unconverged=%ld hist=",
                 cv.tol, cv.pixels, cv.agree, cv.nmax, cv.unconv);
    for (k = 1; k < 16; k++)
      if (cv.hist[k]) e += sprintf(e, "%s%d:%ld", e[-1] == '=' ? "" : ",", 1 << k, cv.hist[k]);
    fprintf(stderr, "zref: %s\n", line);
    if (t.pre) {
      char path[1024];
      snprintf(path, sizeof path, "%s_conv.txt", t.pre);
      if (!(f = fopen(path, "w")) || fprintf(f, "%s\n", line) < 0 || fclose(f)) {
        fprintf(stderr, "zref: cannot write %s\n", path); return 1;
      }
    }
  }
  if (!rimg_write_set("zref", t.out, t.pre, t.prev, t.w, t.h, im.rgb, im.dir, im.refl,
                      im.mask, t.expo)) return 1;
  rref_image_free(&im);
  rref_free(&s);
  return 0;
}
