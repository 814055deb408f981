/*
** pfmtool -- figures of zbem's linear radiance (PFM) for the hard-case
** tests (test/hard/hard.sh).  C99 + libm, test only.
**
**   pfmtool stat A.pfm            finite=0|1 n=PIXELS sum=S max=M nonzero=K
**   pfmtool cmp A.pfm B.pfm [K]   rel_l1=L max_abs=M: L = sum|K*a - b| / sum|b|
**                                 over every channel of every pixel (K: 1)
**   pfmtool sym A.pfm             rel_l1=L of the image against its left-right
**                                 mirror: sum|a(x) - a(w-1-x)| / sum|a|
**   pfmtool region A.pfm X0 Y0 X1 Y1   sum=S of pixels X0<=x<X1, Y0<=y<Y1
**                                 (row 0 at the top)
**   pfmtool argmax A.pfm [B.pfm]  x=X y=Y v=V: the pixel where the sum of
**                                 the channels of A (minus B's) is largest
**   pfmtool holes A.pfm B.pfm [F] holes=H: of the pixels where A - B (the
**                                 reflected light, B rendered without
**                                 caustics) is below F (default 1/4) of
**                                 the least of its 8 neighbours' (each
**                                 above 1/100 of the image's largest):
**                                 a pixel dark inside lit ones (test/recv.sh)
**   pfmtool edge A.pfm            steps=S mid=M: of the pixels between two
**                                 neighbours (left and right, or above and
**                                 below) whose channel means differ by a
**                                 quarter of the image's largest mean or
**                                 more (a hard edge), S in all, M with a
**                                 mean at least a fifth of that difference
**                                 away from both (an edge blended, as an
**                                 antialiased one is; test/aa.sh)
** Exit status 0; 2 on a usage or file error.  Non-finite values make
** stat say finite=0 and make cmp and sym print rel_l1=nan.
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>

typedef struct img { int w, h; float *p; } img;   /* p: rows top to bottom */

static int rd(const char *path, img *im)
{
  FILE *f = fopen(path, "rb");
  char tag[3] = {0};
  double scale;
  int w, h, c, x, y;
  if (!f) { fprintf(stderr, "pfmtool: cannot open %s\n", path); return 0; }
  if (fscanf(f, "%2s %d %d %lf", tag, &w, &h, &scale) != 4 || strcmp(tag, "PF") ||
      w < 1 || h < 1 || w > 100000 || h > 100000) {
    fprintf(stderr, "pfmtool: %s: not a colour PFM\n", path);
    fclose(f); return 0;
  }
  c = fgetc(f);                       /* the single whitespace after scale */
  (void)c;
  im->w = w; im->h = h;
  im->p = malloc((size_t)w * h * 3 * sizeof(float));
  if (!im->p) { fclose(f); return 0; }
  for (y = 0; y < h; y++) {           /* file rows go bottom to top */
    for (x = 0; x < w * 3; x++) {
      unsigned char b[4];
      unsigned int u;
      float v;
      if (fread(b, 1, 4, f) != 4) {
        fprintf(stderr, "pfmtool: %s: short file\n", path);
        fclose(f); return 0;
      }
      u = scale < 0 ? (unsigned)b[0] | (unsigned)b[1] << 8 | (unsigned)b[2] << 16 | (unsigned)b[3] << 24
                    : (unsigned)b[3] | (unsigned)b[2] << 8 | (unsigned)b[1] << 16 | (unsigned)b[0] << 24;
      memcpy(&v, &u, 4);
      im->p[((size_t)(h - 1 - y) * w) * 3 + x] = v;
    }
  }
  fclose(f);
  return 1;
}

static int usage(void)
{
  fprintf(stderr, "usage: pfmtool stat A | cmp A B [K] | sym A | region A X0 Y0 X1 Y1 | argmax A [B] | edge A | holes A B [F]\n");
  return 2;
}

int main(int argc, char **argv)
{
  img a, b;
  size_t i, n;
  if (argc < 3) return usage();
  if (!rd(argv[2], &a)) return 2;
  n = (size_t)a.w * a.h * 3;
  if (!strcmp(argv[1], "stat") && argc == 3) {
    int fin = 1;
    double s = 0, mx = 0;
    long nz = 0;
    for (i = 0; i < n; i++) {
      double v = a.p[i];
      if (!isfinite(v)) { fin = 0; continue; }
      s += v;
      if (v > mx) mx = v;
      if (v != 0) nz++;
    }
    printf("finite=%d n=%d sum=%.9g max=%.9g nonzero=%ld\n", fin, a.w * a.h, s, mx, nz);
    return 0;
  }
  if (!strcmp(argv[1], "cmp") && (argc == 4 || argc == 5)) {
    double k = argc == 5 ? atof(argv[4]) : 1, num = 0, den = 0, mx = 0;
    if (!rd(argv[3], &b)) return 2;
    if (a.w != b.w || a.h != b.h) { fprintf(stderr, "pfmtool: sizes differ\n"); return 2; }
    for (i = 0; i < n; i++) {
      double d = fabs(k * a.p[i] - b.p[i]);
      num += d; den += fabs(b.p[i]);
      if (d > mx || d != d) mx = d;
    }
    printf("rel_l1=%.9g max_abs=%.9g\n", den > 0 ? num / den : (num > 0 ? INFINITY : 0), mx);
    return 0;
  }
  if (!strcmp(argv[1], "sym") && argc == 3) {
    double num = 0, den = 0;
    int x, y, c;
    for (y = 0; y < a.h; y++)
      for (x = 0; x < a.w; x++)
        for (c = 0; c < 3; c++) {
          double u = a.p[((size_t)y * a.w + x) * 3 + c];
          double v = a.p[((size_t)y * a.w + (a.w - 1 - x)) * 3 + c];
          num += fabs(u - v); den += fabs(u);
        }
    printf("rel_l1=%.9g\n", den > 0 ? num / den : 0);
    return 0;
  }
  if (!strcmp(argv[1], "region") && argc == 7) {
    int x0 = atoi(argv[3]), y0 = atoi(argv[4]), x1 = atoi(argv[5]), y1 = atoi(argv[6]), x, y, c;
    double s = 0;
    for (y = y0 < 0 ? 0 : y0; y < y1 && y < a.h; y++)
      for (x = x0 < 0 ? 0 : x0; x < x1 && x < a.w; x++)
        for (c = 0; c < 3; c++) s += a.p[((size_t)y * a.w + x) * 3 + c];
    printf("sum=%.9g\n", s);
    return 0;
  }
  if (!strcmp(argv[1], "edge") && argc == 3) {
    int x, y, k;
    long steps = 0, mid = 0;
    double top = 0;
    float *m = malloc((size_t)a.w * a.h * sizeof(float));
    if (!m) return 2;
    for (i = 0; i < (size_t)a.w * a.h; i++) {
      m[i] = (a.p[3 * i] + a.p[3 * i + 1] + a.p[3 * i + 2]) / 3;
      if (m[i] > top) top = m[i];
    }
    for (y = 1; y + 1 < a.h; y++)
      for (x = 1; x + 1 < a.w; x++)
        for (k = 0; k < 2; k++) {
          size_t o = (size_t)y * a.w + x, d = k ? (size_t)a.w : 1;
          double u = m[o - d], v = m[o + d], c = m[o], lo = u < v ? u : v;
          double hi = u < v ? v : u;
          if (hi - lo < top / 4) continue;
          steps++;
          if (c >= lo + (hi - lo) / 5 && c <= hi - (hi - lo) / 5) mid++;
        }
    printf("steps=%ld mid=%ld\n", steps, mid);
    free(m);
    return 0;
  }
  if (!strcmp(argv[1], "holes") && (argc == 4 || argc == 5)) {
    double f = argc == 5 ? atof(argv[4]) : 0.25, top = 0;
    int x, y, dx, dy;
    long holes = 0;
    float *m = malloc((size_t)a.w * a.h * sizeof(float));
    if (!m || !rd(argv[3], &b)) { free(m); return 2; }
    if (a.w != b.w || a.h != b.h) { fprintf(stderr, "pfmtool: sizes differ\n"); free(m); return 2; }
    for (i = 0; i < (size_t)a.w * a.h; i++) {
      m[i] = (a.p[3 * i] + a.p[3 * i + 1] + a.p[3 * i + 2] -
              b.p[3 * i] - b.p[3 * i + 1] - b.p[3 * i + 2]) / 3;
      if (m[i] > top) top = m[i];
    }
    for (y = 1; y + 1 < a.h; y++)
      for (x = 1; x + 1 < a.w; x++) {
        double lo = INFINITY;
        for (dy = -1; dy <= 1; dy++)
          for (dx = -1; dx <= 1; dx++)
            if ((dx || dy) && m[(size_t)(y + dy) * a.w + x + dx] < lo)
              lo = m[(size_t)(y + dy) * a.w + x + dx];
        if (lo > top / 100 && m[(size_t)y * a.w + x] < f * lo) holes++;
      }
    printf("holes=%ld\n", holes);
    free(m);
    return 0;
  }
  if (!strcmp(argv[1], "argmax") && (argc == 3 || argc == 4)) {
    int x, y, bx = 0, by = 0;
    double best = -INFINITY;
    if (argc == 4) {
      if (!rd(argv[3], &b)) return 2;
      if (a.w != b.w || a.h != b.h) { fprintf(stderr, "pfmtool: sizes differ\n"); return 2; }
    }
    for (y = 0; y < a.h; y++)
      for (x = 0; x < a.w; x++) {
        size_t o = ((size_t)y * a.w + x) * 3;
        double v = (double)a.p[o] + a.p[o + 1] + a.p[o + 2];
        if (argc == 4) v -= (double)b.p[o] + b.p[o + 1] + b.p[o + 2];
        if (v > best) { best = v; bx = x; by = y; }
      }
    printf("x=%d y=%d v=%.9g\n", bx, by, best);
    return 0;
  }
  return usage();
}
