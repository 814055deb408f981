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
#include "rref.h"
#include "rimg.h"

static int usage(void) {
  fprintf(stderr, "usage: zref [-o out.pfm|out.exr] [-c prefix] [-p preview.ppm] [-r WxH] "
                  "[-aa N] [-b N] [-s N] [-e K] [-noerode] [-v] scene.nff\n");
  return 2;
}

int main(int argc, char **argv) {
  int i;
  double t0, t1;
  char err[512];
  rscene s; rimage im; ropts ro = {8, 16}; rrender rr; rtool t;
  memset(&rr, 0, sizeof rr);
  rr.bounces = 1; rr.aa = 1; rr.refl = rref_refl_exact; rr.ctx = &ro;
  rtool_init(&t, "zref.pfm");
  for (i = 1; i < argc; i++) {
    int k = rtool_arg(&t, &rr, argc, argv, &i);
    if (k < 0) return usage();
    if (k > 0) continue;
    if (!strcmp(argv[i], "-s") && i + 1 < argc) ro.nseed = atoi(argv[++i]);
    else return usage();
  }
  if (!t.scene) return usage();
  if (!rref_load(&s, t.scene, err, sizeof err)) { fprintf(stderr, "zref: %s\n", err); return 1; }
  if (t.w <= 0 || t.h <= 0) { t.w = s.w; t.h = s.h; }
  if (t.expo < 0) t.expo = s.exposure;
  t0 = rtool_now();
  if (!rref_render(&s, &rr, t.w, t.h, &im)) { fprintf(stderr, "zref: out of memory\n"); return 1; }
  t1 = rtool_now();
  rref_masks(&im, t.erode);
  fprintf(stderr, "zref: %s %dx%d in %.3f s\n", t.scene, t.w, t.h, t1 - t0);
  if (!rimg_write_set("zref", t.out, t.pre, t.prev, t.w, t.h, im.rgb, im.dir, im.refl,
                      im.mask, t.expo)) return 1;
  rref_image_free(&im);
  rref_free(&s);
  return 0;
}
