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
**     -flux        with -conv: the pixels still apart at -aamax (a
**                  caustic's fold, where E ~ 1/sqrt(distance) and the
**                  sample grid converges like N^-1/2) get their reflected
**                  part in flux form instead (rflux.c: light traced via
**                  the mirrors on an M x M grid of rays per light and
**                  mirror and binned per pixel, converging like 1/M), M =
**                  64, 128, ... until each of them agrees to T between M/2
**                  and M (same test, on the total); direct part at -aamax.
**                  A pixel the grid passed takes its flux form too when
**                  that agrees between M/2 and M (a grid stopped at small
**                  N can miss a fold on both levels: cap.nff 48x48, 12%).
**                  The report adds "flux_pixels=F flux_m=M"; unconverged
**                  counts the pixels apart at the end (flux pixels at M);
**                  a flux pixel's previous value is direct at -aamax/2 +
**                  reflected at M/2
**     -fluxmax M   largest M for -flux (default 4096, 128..65536)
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
** doubled per pixel until N/2 and N agree (see the top); with -flux the
** pixels still apart at -aamax get their reflected part in flux form. */
typedef struct { double tol; int aamax; double agree; long pixels, unconv;
                 long hist[16]; int nmax;
                 int flux, fluxmax, fluxm; long fluxpix; } rconv;

/* Flux form for the region pixels (sel): reflected part by rref_flux at M
** = 64, 128, ... until every pixel the grid left apart (sel 2) agrees to
** tol between M/2 and M (the test on the total dir + reflected), M at
** most -fluxmax.  A pixel then takes its flux form (dir + reflected) when
** it is one of those or its flux form agrees too (a grid that stopped at
** small N can have missed a fold: both N/2 and N on one side of it);
** else it keeps the grid's value.  Its |v_prev - v| and |v| (v_prev =
** direct at N/2 + reflected at M/2) replace the grid's in gd, gt.
** Returns the count of sel-2 pixels still apart, or -1 (memory). */
static long conv_flux(const rscene *s, rimage *im, rconv *cv, const unsigned char *sel,
                      const double *dir, const double *dprev, double mean,
                      double *gd, double *gt) {
  size_t np = (size_t)im->w * im->h, q;
  double *f0 = calloc(np * 3, sizeof(double)), *f1 = calloc(np * 3, sizeof(double)), *tmp;
  long bad = 0;
  int c, M, k = 0;
  if (!f0 || !f1) { free(f0); free(f1); return -1; }
  for (M = 64; M <= cv->fluxmax; M *= 2) {
    tmp = f0; f0 = f1; f1 = tmp;
    rref_flux(s, im->w, im->h, M, sel, f1);
    for (bad = 0, q = 0; q < np; q++) if (sel[q] == 2) {
      double d = 0, tot = 0;
      for (c = 0; c < 3; c++) {
        d += fabs(f1[3 * q + c] - f0[3 * q + c]); tot += fabs(dir[3 * q + c] + f1[3 * q + c]);
      }
      if (!k || d > 0.5 * cv->tol * (tot + mean)) bad++;
    }
    k++; cv->fluxm = M;
    if (!bad) break;
  }
  for (q = 0; q < np; q++) if (sel[q]) {
    double d = 0, tot = 0, e = 0;
    for (c = 0; c < 3; c++) {
      double v = dir[3 * q + c] + f1[3 * q + c];
      d += fabs(dprev[3 * q + c] + f0[3 * q + c] - v); tot += fabs(v);
      e += fabs(f1[3 * q + c] - f0[3 * q + c]);
    }
    if (sel[q] != 2 && (k < 2 || e > 0.5 * cv->tol * (tot + mean))) continue;
    cv->fluxpix++;
    gd[q] = d; gt[q] = tot;
    for (c = 0; c < 3; c++) {
      im->rgb[3 * q + c] = (float)(dir[3 * q + c] + f1[3 * q + c]);
      im->dir[3 * q + c] = (float)dir[3 * q + c];
      im->refl[3 * q + c] = (float)f1[3 * q + c];
    }
  }
  free(f0); free(f1);
  return bad;
}

static int conv_region(const rscene *s, const rrender *rr, rimage *im, rconv *cv) {
  size_t np = (size_t)im->w * im->h, q;
  double mean = 0, sd = 0, sv = 0, *dir = NULL, *dprev = NULL, *gd = NULL, *gt = NULL;
  unsigned char *sel = NULL;
  long n = 0;
  int c;
  for (q = 0; q < np; q++) if (im->mask[3 * q] > 0) {
    n++;
    for (c = 0; c < 3; c++) mean += fabs(im->rgb[3 * q + c]);
  }
  cv->pixels = n; cv->unconv = 0; cv->nmax = 1; memset(cv->hist, 0, sizeof cv->hist);
  cv->fluxm = 0; cv->fluxpix = 0;
  if (!n) { cv->agree = 0; return 1; }
  mean /= n;
  if (cv->flux && (!(sel = calloc(np, 1)) || !(dir = calloc(np * 3, sizeof(double))) ||
                   !(dprev = calloc(np * 3, sizeof(double))) ||
                   !(gd = calloc(np, sizeof(double))) || !(gt = calloc(np, sizeof(double)))))
    return 0;
  for (q = 0; q < np; q++) {
    double v[3], vd[3], d = 0, tot = 0;
    int N, k = 0, i = (int)(q % im->w), j = (int)(q / im->w);
    if (im->mask[3 * q] <= 0) continue;
    for (c = 0; c < 3; c++) { v[c] = im->rgb[3 * q + c]; vd[c] = im->dir[3 * q + c]; }
    for (N = 2; N <= cv->aamax; N *= 2) {
      double rgb[3], dr[3], refl[3];
      int mir, prim;
      rref_pixel(s, rr, im->w, im->h, i, j, N, rgb, dr, refl, &mir, &prim);
      for (d = 0, tot = 0, c = 0; c < 3; c++) {
        d += fabs(rgb[c] - v[c]); tot += fabs(rgb[c]);
        v[c] = rgb[c];
        if (dprev) { dprev[3 * q + c] = vd[c]; dir[3 * q + c] = vd[c] = dr[c]; }
        im->rgb[3 * q + c] = (float)rgb[c];
        im->dir[3 * q + c] = (float)dr[c];
        im->refl[3 * q + c] = (float)refl[c];
      }
      k++;
      if (d <= 0.5 * cv->tol * (tot + mean)) break;
    }
    if (sel) sel[q] = 1;
    if (N > cv->aamax) { cv->unconv++; N /= 2; if (sel) sel[q] = 2; }
    if (N > cv->nmax) cv->nmax = N;
    cv->hist[k < 16 ? k : 15]++;
    if (gd) { gd[q] = d; gt[q] = tot; } else { sd += d; sv += tot; }
  }
  if (sel) {
    cv->unconv = conv_flux(s, im, cv, sel, dir, dprev, mean, gd, gt);
    for (q = 0; q < np; q++) if (sel[q]) { sd += gd[q]; sv += gt[q]; }
  }
  cv->agree = sv > 0 ? sd / sv : 0;
  free(sel); free(dir); free(dprev); free(gd); free(gt);
  return cv->unconv >= 0;
}

static int usage(void) {
  fprintf(stderr, "usage: zref [-o out.pfm|out.exr] [-c prefix] [-p preview.ppm] [-r WxH] "
                  "[-aa N | -conv T [-aamax N] [-flux [-fluxmax M]]] [-b N] [-s N] [-e K] [-noerode] [-v] scene.nff\n");
  return 2;
}

int main(int argc, char **argv) {
  int i;
  double t0, t1;
  char err[512];
  rscene s; rimage im; ropts ro = {8, 16}; rrender rr; rtool t;
  rconv cv = {-1, 64, 0, 0, 0, {0}, 0, 0, 4096, 0, 0};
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
    else if (!strcmp(argv[i], "-flux")) cv.flux = 1;
    else if (!strcmp(argv[i], "-fluxmax") && i + 1 < argc) cv.fluxmax = atoi(argv[++i]);
    else return usage();
  }
  if (!t.scene || (cv.tol >= 0 && rr.aa != 1) || cv.aamax < 2 || cv.aamax > 1024 ||
      (cv.flux && cv.tol < 0) || cv.fluxmax < 128 || cv.fluxmax > 65536) return usage();
  if (!rref_load(&s, t.scene, err, sizeof err)) { fprintf(stderr, "zref: %s\n", err); return 1; }
  if (t.w <= 0 || t.h <= 0) { t.w = s.w; t.h = s.h; }
  if (t.expo < 0) t.expo = s.exposure;
  t0 = rtool_now();
  if (!rref_render(&s, &rr, t.w, t.h, &im)) { fprintf(stderr, "zref: out of memory\n"); return 1; }
  rref_masks(&im, t.erode);
  if (cv.tol >= 0 && !conv_region(&s, &rr, &im, &cv)) {
    fprintf(stderr, "zref: out of memory\n"); return 1;
  }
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
    if (cv.flux) e += sprintf(e, " flux_pixels=%ld flux_m=%d", cv.fluxpix, cv.fluxm);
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
