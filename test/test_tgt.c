/*
** test_tgt.c -- the error target's measure (src/tgt.c, tgt_diff): the
** relative L1 difference per region of a picture, against sums made here
** in double precision.  The regions are those of tgt.h (as zref's masks):
** a picture of 64 x 32 pixels with a mirror block, a caustic spot, a
** directly lit floor, a faintly reflected band (in neither region) and
** background; then a coarser picture made from it by known changes.
*/
#include <math.h>
#include <stdlib.h>
#include "tgroup.h"
#include "tgt.h"

#define W 64
#define H 32

static fx rgb[W * H * 3], refl[W * H * 3], a[W * H * 3];
static short mat[W * H];

/* relative L1 over the pixels whose region is g (0 caustic, 1 direct, 2
** mirror), the regions as set up below */
static int region(int x, int y)
{
  if (y < 4) return -1;                       /* background */
  if (x < 8) return 2;                        /* mirror */
  if (x >= 20 && x < 24 && y >= 10 && y < 14) return 0;   /* caustic */
  if (x >= 40 && x < 44) return 3;            /* faint band: neither */
  return 1;
}

int main(void)
{
  scn_mat mats[2];
  scn_scene s;
  rnd_ctx r;
  fx reg[3], w;
  double num[3] = { 0 }, den[3] = { 0 };
  int x, y, c, g;
  mats[0].ks = 0;                 /* diffuse */
  mats[1].ks = FX_ONE * 9 / 10;   /* mirror  */
  s.mats = mats; s.nmats = 2;
  r.s = &s; r.o.w = W; r.o.h = H;
  r.rgb = rgb; r.refl = refl; r.mat = mat;
  for (y = 0; y < H; y++)
    for (x = 0; x < W; x++) {
      long k = (long)y * W + x;
      int rg = region(x, y);
      mat[k] = (short)(rg < 0 ? -1 : rg == 2 ? 1 : 0);
      for (c = 0; c < 3; c++) {
        fx d = FX_ONE / 2 + (fx)(x * 97 + c * 13);      /* direct light */
        fx f = rg == 0 ? FX_INT(3) + (fx)(y * 1000) : rg == 3 ? d / 50 : 0;
        refl[k * 3 + c] = f;
        rgb[k * 3 + c] = rg < 0 ? 0 : rg == 2 ? FX_ONE / 3 : d + f;
        /* the coarser picture: caustic 10% low, direct 1% high at odd x,
        ** mirror 5% high, the faint band and background off by half */
        a[k * 3 + c] = rg == 0 ? rgb[k * 3 + c] - f / 10
                     : rg == 1 ? rgb[k * 3 + c] + (x & 1 ? rgb[k * 3 + c] / 100 : 0)
                     : rg == 2 ? rgb[k * 3 + c] + rgb[k * 3 + c] / 20
                     : rgb[k * 3 + c] / 2;
        if (rg >= 0 && rg < 3) {
          num[rg] += fabs((double)a[k * 3 + c] - rgb[k * 3 + c]);
          den[rg] += rgb[k * 3 + c];
        }
      }
    }
  w = tgt_diff(a, &r, reg);
  for (g = 0; g < 3; g++) {
    static const char *nm[3] = { "caustic", "direct", "mirror" };
    char name[64];
    double want = num[g] / den[g], got = reg[g] / 65536.0;
    snprintf(name, sizeof name, "tgt_diff %s region", nm[g]);
    t_report(name, fabs(got - want) <= 1e-4 + 1e-3 * want,
             "want %.6f got %.6f", want, got);
  }
  t_check("tgt_diff returns the largest region's", w == reg[0] && reg[0] > reg[1] && reg[0] > reg[2],
          "worst %d, regions %d %d %d", (int)w, (int)reg[0], (int)reg[1], (int)reg[2]);
  w = tgt_diff(rgb, &r, reg);
  t_check("a picture against itself: 0 everywhere", w == 0 && reg[0] == 0 && reg[1] == 0 && reg[2] == 0,
          "%d %d %d", (int)reg[0], (int)reg[1], (int)reg[2]);
  for (x = 0; x < W * H; x++) if (mat[x] == 1) mat[x] = 0;
  for (x = 0; x < W * H * 3; x++) refl[x] = 0;
  w = tgt_diff(a, &r, reg);
  t_check("no mirror and no reflected light: those regions empty (-1)",
          reg[0] == -1 && reg[2] == -1 && reg[1] > 0, "%d %d %d", (int)reg[0], (int)reg[1], (int)reg[2]);
  return t_finish();
}
