/* test_rast.c -- the scan converter's fill rule and depth, checked against
** an independent double-precision model.  C99. */
#include <stdio.h>
#include <stdlib.h>
#include <math.h>
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#include "rast.h"
#include "tgroup.h"

static int W = 61, H = 47;               /* odd, not square */
static unsigned char *cov;
static double *qgot;

static void span(const rast_poly *p, int y, int x0, int x1)
{
  for (int x = x0; x < x1; x++) {
    cov[y * W + x]++;
    qgot[y * W + x] = rast_q(p, x, y) / 1073741824.0;
  }
}

static fx F(double v) { return (fx)llround(v * 65536.0); }
static double D(fx v) { return v / 65536.0; }

static unsigned long long rs = 88172645463325252ULL;
static double rnd(void) { rs ^= rs << 13; rs ^= rs >> 7; rs ^= rs << 17; return (rs >> 11) * (1.0 / 9007199254740992.0); }

/* The view looks along +z from the origin; the plane z = zp holds the
** triangles.  Screen position of a world point: x_s = cx + f x / z. */
static rast_view V;

static void world_of_screen(double xs, double ys, double zp, v3 *p)
{
  /* snap so that the world point projects to a 28.4-representable spot */
  double f = D(V.f), cx = D(V.cx), cy = D(V.cy);
  *p = v3_make(F((xs - cx) * zp / f), F((ys - cy) * zp / f), F(zp));
}

static int inside_tl(double px, double py, const double *X, const double *Y)
{
  /* top-left rule, independent model: edge function w >= 0 on left/top
  ** edges counts, > 0 elsewhere; orientation normalised */
  double area = (X[1]-X[0])*(Y[2]-Y[0]) - (Y[1]-Y[0])*(X[2]-X[0]);
  if (area == 0) return 0;
  int in = 1;
  for (int i = 0; i < 3; i++) {
    int j = (i + 1) % 3;
    double ex = X[j]-X[i], ey = Y[j]-Y[i];
    if (area < 0) { ex = -ex; ey = -ey; }
    double w = ex * (py - Y[i]) - ey * (px - X[i]);
    /* with y down and area > 0 (clockwise on screen), interior has w > 0 */
    int topleft = (ey < 0) || (ey == 0 && ex > 0);
    if (area < 0) topleft = (ey < 0) || (ey == 0 && ex > 0);
    if (!(w > 0 || (w == 0 && topleft))) in = 0;
  }
  return in;
}

int main(int argc, char **argv)
{
  unsigned long long seed = argc > 1 ? strtoull(argv[1], 0, 10) : 12345;
  rs = seed * 2654435761ULL + 1;
  printf("seed %llu\n", seed);
  cov = calloc(W * H, 1);
  qgot = calloc(W * H, sizeof(double));
  if (!rast_setup(&V, v3_make(0,0,0), v3_make(0,0,F(1)), v3_make(0,F(-1),0), F(50), W, H, F(0.5))) {
    t_check("setup", 0, "rast_setup refused the view"); return t_finish();
  }
  /* our up = -y so that down = +y: camera space equals world space */
  t_expect("camera frame right=+x down=+y", fabs(D(V.down.y) - 1) < 1e-4 && fabs(D(V.right.x) - 1) < 1e-4, 1, D(V.down.y));

  /* 1. a fan around an inner point whose rim lies outside the screen
  ** covers every pixel exactly once */
  for (int trial = 0; trial < 20; trial++) {
    int n = 3 + (int)(rnd() * 20);
    double cxp = 5 + rnd() * (W - 10), cyp = 5 + rnd() * (H - 10), zp = 3 + rnd() * 20;
    v3 c, r[32];
    world_of_screen(cxp, cyp, zp, &c);
    for (int i = 0; i < n; i++) {
      double a = 2 * M_PI * (i + rnd() * 0.5) / n, R = 3.0 * (W + H);
      world_of_screen(cxp + R * cos(a), cyp + R * sin(a), zp, &r[i]);
    }
    for (int i = 0; i < W * H; i++) cov[i] = 0;
    for (int i = 0; i < n; i++)
      rast_tri(&V, c, r[i], r[(i + 1) % n], v3_make(0, 0, F(-1)), F(-zp), 0, span, i, 0);
    int bad = 0;
    for (int i = 0; i < W * H; i++) if (cov[i] != 1) bad++;
    char name[64]; snprintf(name, sizeof name, "full-screen fan %d (%d triangles) covers once", trial, n);
    t_expect(name, bad == 0, 0, bad);
  }

  /* 2. random fans in 28.4 screen units straight into the scan converter:
  ** each pixel covered as the exact top-left model says, never twice */
  int mism = 0, twice = 0;
  for (int trial = 0; trial < 400; trial++) {
    int n = 4 + (int)(rnd() * 8);          /* angular gaps < pi: no overlap */
    double cxp = rnd() * W, cyp = rnd() * H;
    zb_i32 X[16], Y[16], CX, CY;
    rast_poly poly = { 0, 0, 0, 0, 0, 0, 0, 0, 0, 0 };
    if (trial % 2 == 0) { cxp = floor(cxp) + 0.5; cyp = floor(cyp) + 0.5; }
    CX = (zb_i32)llround(cxp * 16); CY = (zb_i32)llround(cyp * 16);
    for (int i = 0; i < n; i++) {
      double a = 2 * M_PI * (i + rnd() * 0.4) / n, R = 2 + rnd() * 25;
      double xs = cxp + R * cos(a), ys = cyp + R * sin(a);
      /* half the fans put vertices on pixel centres and rows on centres */
      if (trial % 2 == 0) { xs = floor(xs) + 0.5; ys = floor(ys) + 0.5; }
      X[i] = (zb_i32)llround(xs * 16); Y[i] = (zb_i32)llround(ys * 16);
    }
    for (int i = 0; i < W * H; i++) cov[i] = 0;
    for (int i = 0; i < n; i++) {
      zb_i32 TX[3] = { CX, X[i], X[(i + 1) % n] }, TY[3] = { CY, Y[i], Y[(i + 1) % n] };
      rast_scan(&V, &poly, TX, TY, span);
    }
    for (int y = 0; y < H; y++)
      for (int x = 0; x < W; x++) {
        int want = 0;
        for (int i = 0; i < n; i++) {
          double TX[3] = { CX / 16.0, X[i] / 16.0, X[(i + 1) % n] / 16.0 };
          double TY[3] = { CY / 16.0, Y[i] / 16.0, Y[(i + 1) % n] / 16.0 };
          want += inside_tl(x + 0.5, y + 0.5, TX, TY);
        }
        if (cov[y * W + x] > 1) twice++;
        if (cov[y * W + x] != want) mism++;
      }
  }
  t_expect("random fans: no pixel covered twice", twice == 0, 0, twice);
  t_expect("random fans: coverage equals the exact top-left model", mism == 0, 0, mism);

  /* 3. depth: q = near / z on a tilted plane, against the exact value */
  {
    v3 a, b, c;
    /* plane through three points at different depths */
    double P[3][3] = { { -3, -2, 6 }, { 4, -1, 9 }, { 0, 3, 12 } };
    a = v3_make(F(P[0][0]), F(P[0][1]), F(P[0][2]));
    b = v3_make(F(P[1][0]), F(P[1][1]), F(P[1][2]));
    c = v3_make(F(P[2][0]), F(P[2][1]), F(P[2][2]));
    double e1[3], e2[3], nn[3];
    for (int i = 0; i < 3; i++) { e1[i] = P[1][i] - P[0][i]; e2[i] = P[2][i] - P[0][i]; }
    nn[0] = e1[1]*e2[2]-e1[2]*e2[1]; nn[1] = e1[2]*e2[0]-e1[0]*e2[2]; nn[2] = e1[0]*e2[1]-e1[1]*e2[0];
    double l = sqrt(nn[0]*nn[0]+nn[1]*nn[1]+nn[2]*nn[2]);
    for (int i = 0; i < 3; i++) nn[i] /= l;
    double d = nn[0]*P[0][0]+nn[1]*P[0][1]+nn[2]*P[0][2];
    for (int i = 0; i < W * H; i++) { cov[i] = 0; qgot[i] = -1; }
    rast_tri(&V, a, b, c, v3_make(F(nn[0]), F(nn[1]), F(nn[2])), F(d), 0, span, 0, 0);
    double worst = 0; int cnt = 0;
    for (int y = 0; y < H; y++) for (int x = 0; x < W; x++) if (cov[y*W+x]) {
      double dx = (x + 0.5 - D(V.cx)) / D(V.f), dy = (y + 0.5 - D(V.cy)) / D(V.f);
      double z = d / (nn[0]*dx + nn[1]*dy + nn[2]);
      double q = 0.5 / z, e = fabs(qgot[y*W+x] - q) / q;
      if (e > worst) worst = e;
      cnt++;
    }
    t_expect("depth q = near/z within 2e-4 relative on a tilted plane", cnt > 50 && worst < 2e-4, 2e-4, worst);
  }
  /* 4. back-face culling: the eye on the back side culls when asked */
  {
    v3 a = v3_make(F(-1), F(-1), F(5)), b = v3_make(F(1), F(-1), F(5)), c = v3_make(F(0), F(1), F(5));
    for (int i = 0; i < W * H; i++) cov[i] = 0;
    int s1 = rast_tri(&V, a, b, c, v3_make(0, 0, F(1)), F(5), 1, span, 0, 0);
    int s2 = rast_tri(&V, a, b, c, v3_make(0, 0, F(-1)), F(-5), 1, span, 0, 0);
    t_expect("cull: back side skipped, front side drawn", s1 == 0 && s2 > 0, 1, s2 > 0 && s1 == 0);
  }
  /* 5. near-plane clipping: a triangle crossing z = near draws only the
  ** part in front, and depths stay <= 1 (never nearer than near) */
  {
    v3 a = v3_make(F(-2), F(0), F(0.1)), b = v3_make(F(2), F(0.5), F(0.1)), c = v3_make(F(0), F(-0.5), F(8));
    for (int i = 0; i < W * H; i++) { cov[i] = 0; qgot[i] = 0; }
    /* plane normal of a,b,c */
    double e1[3] = { 4, 0.5, 0 }, e2[3] = { 2, -0.5, 7.9 }, nn[3];
    nn[0] = e1[1]*e2[2]-e1[2]*e2[1]; nn[1] = e1[2]*e2[0]-e1[0]*e2[2]; nn[2] = e1[0]*e2[1]-e1[1]*e2[0];
    double l = sqrt(nn[0]*nn[0]+nn[1]*nn[1]+nn[2]*nn[2]);
    for (int i = 0; i < 3; i++) nn[i] /= l;
    double d = nn[0]*-2 + nn[1]*0 + nn[2]*0.1;
    rast_tri(&V, a, b, c, v3_make(F(nn[0]), F(nn[1]), F(nn[2])), F(d), 0, span, 0, 0);
    double qmax = 0; int cnt = 0;
    for (int i = 0; i < W * H; i++) if (cov[i]) { cnt++; if (qgot[i] > qmax) qmax = qgot[i]; }
    t_expect("near clip: drawn part lies beyond the near plane", cnt > 0 && qmax <= 1.001, 1.0, qmax);
  }
  return t_finish();
}
