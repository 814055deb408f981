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
**     -aa N        N x N samples per pixel (default 1: pixel centres)
**     -b N         mirror bounces followed for eye rays (default 1; the
**                  surface found after the last bounce is shaded diffuse)
**     -s N         Newton seeds per mirror: N x N (default 8)
**     -noerode     keep silhouette pixels in the masks
**     -e K         exposure for -p
**     -v           progress
** What it computes: DESIGN.md sections 3-4 exactly for the analytic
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
#include "rref.h"
#include "rimg.h"

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

static int usage(void) {
  fprintf(stderr, "usage: zref [-o out.pfm|out.exr] [-c prefix] [-p preview.ppm] [-r WxH] "
                  "[-aa N] [-b N] [-s N] [-e K] [-noerode] [-v] scene.nff\n");
  return 2;
}

int main(int argc, char **argv) {
  const char *out = "zref.pfm", *pre = NULL, *prev = NULL, *scene = NULL;
  int w = 0, h = 0, i, erode = 1;
  double expo = -1, t0, t1;
  char err[512];
  rscene s; rimage im; ropts ro = {8, 16}; rrender rr;
  memset(&rr, 0, sizeof rr);
  rr.bounces = 1; rr.aa = 1; rr.refl = rref_refl_exact; rr.ctx = &ro;
  for (i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (!strcmp(a, "-o") && i + 1 < argc) out = argv[++i];
    else if (!strcmp(a, "-c") && i + 1 < argc) pre = argv[++i];
    else if (!strcmp(a, "-p") && i + 1 < argc) prev = argv[++i];
    else if (!strcmp(a, "-r") && i + 1 < argc) { if (sscanf(argv[++i], "%dx%d", &w, &h) != 2) return usage(); }
    else if (!strcmp(a, "-aa") && i + 1 < argc) rr.aa = atoi(argv[++i]);
    else if (!strcmp(a, "-b") && i + 1 < argc) rr.bounces = atoi(argv[++i]);
    else if (!strcmp(a, "-s") && i + 1 < argc) ro.nseed = atoi(argv[++i]);
    else if (!strcmp(a, "-e") && i + 1 < argc) expo = atof(argv[++i]);
    else if (!strcmp(a, "-noerode")) erode = 0;
    else if (!strcmp(a, "-v")) rr.verbose = 1;
    else if (a[0] == '-' || scene) return usage();
    else scene = a;
  }
  if (!scene) return usage();
  if (!rref_load(&s, scene, err, sizeof err)) { fprintf(stderr, "zref: %s\n", err); return 1; }
  if (w <= 0 || h <= 0) { w = s.w; h = s.h; }
  if (expo < 0) expo = s.exposure;
  t0 = now();
  if (!rref_render(&s, &rr, w, h, &im)) { fprintf(stderr, "zref: out of memory\n"); return 1; }
  t1 = now();
  rref_masks(&im, erode);
  fprintf(stderr, "zref: %s %dx%d in %.3f s\n", scene, w, h, t1 - t0);
  if (!rimg_write_set("zref", out, pre, prev, w, h, im.rgb, im.dir, im.refl,
                      im.mask, expo)) return 1;
  rref_image_free(&im);
  rref_free(&s);
  return 0;
}
