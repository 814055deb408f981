/*
** test_scn.c -- tests of the scene reader (src/scn.c).
**   1. dec_fx: correct rounding (nearest, ties to even) of decimal strings,
**      checked exactly: the two rounding boundaries (2q +- 1) 2^(-k-1) of
**      the result q are expanded into exact decimals (digit arrays, an
**      arithmetic independent of scn.c's binary bignums) and compared
**      digit by digit with the input.  Random strings (short and long,
**      exponents, signs), exact ties, ties +- a tiny amount.
**   2. every SPD scene in bench/scenes/spd loads with the primitive, light,
**      material and vertex counts of an independent token counter, the
**      geo_log2 of an independent double computation, canonical values
**      and NFF light intensities as computed in double.
**   3. canonical scale: a scene x1024 (intensities x2^20) is identical
**      with geo_log2 + 10; x1000 agrees within rounding.
**   4. every bad input in test/bad names the right line and token; a
**      UTF-8 byte-order mark and DOS ^Z end-of-file marks are accepted.
**   5. no leaks, allocation failures, the quality and effects parsers.
** C99 (test code).
*/
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <stdint.h>
#include "scn.h"
#include "knob.h"
#include "dec.h"
#include "plat.h"
#include "tgroup.h"

/* ---- exact decimals: value = digits * 10^e, digits without leading 0 ---- */
#define XD 4000
typedef struct xdec { unsigned char d[XD]; int n; long e; } xdec; /* d[0] most significant */

static void xd_norm(xdec *x)
{
  int i = 0, j;
  while (i < x->n && x->d[i] == 0) i++;
  if (i) { for (j = i; j < x->n; j++) x->d[j - i] = x->d[j]; x->n -= i; }
  if (x->n == 0) x->e = 0;
}

/* v * 2^p exactly */
static void xd_pow2(xdec *x, uint64_t v, int p)
{
  unsigned char t[XD]; int n = 0, i; /* little-endian work */
  while (v) { t[n++] = v % 10; v /= 10; }
  x->e = 0;
  for (; p > 0; p--) {
    int c = 0;
    for (i = 0; i < n; i++) { int y = t[i] * 2 + c; t[i] = y % 10; c = y / 10; }
    if (c) t[n++] = c;
  }
  for (; p < 0; p++) {
    int c = 0;
    for (i = 0; i < n; i++) { int y = t[i] * 5 + c; t[i] = y % 10; c = y / 10; }
    while (c) { t[n++] = c % 10; c /= 10; }
    x->e--;
  }
  x->n = n;
  for (i = 0; i < n; i++) x->d[i] = t[n - 1 - i];
  xd_norm(x);
}

/* parses [+-]digits[.digits][e[+-]digits] (no checks: test inputs) */
static void xd_parse(xdec *x, const char *s, int *neg)
{
  long ex = 0; int point = 0, frac = 0, eneg = 0;
  x->n = 0; *neg = 0;
  if (*s == '+' || *s == '-') *neg = *s++ == '-';
  for (; *s && *s != 'e' && *s != 'E'; s++) {
    if (*s == '.') { point = 1; continue; }
    x->d[x->n++] = *s - '0';
    if (point) frac++;
  }
  if (*s) {
    s++;
    if (*s == '+' || *s == '-') eneg = *s++ == '-';
    for (; *s; s++) ex = ex * 10 + (*s - '0');
  }
  x->e = (eneg ? -ex : ex) - frac;
  xd_norm(x);
}

static int xd_cmp(const xdec *a, const xdec *b)
{
  long la, lb, p;
  if (a->n == 0 || b->n == 0) return (a->n != 0) - (b->n != 0);
  la = a->n - 1 + a->e; lb = b->n - 1 + b->e;
  if (la != lb) return la < lb ? -1 : 1;
  for (p = la; ; p--) {
    long ia = la - p, ib = lb - p;
    int da = ia < a->n ? a->d[ia] : 0, db = ib < b->n ? b->d[ib] : 0;
    if (da != db) return da < db ? -1 : 1;
    if (ia >= a->n && ib >= b->n) return 0;
  }
}

static void xd_str(const xdec *x, char *s)   /* as digits e exp */
{
  int i;
  if (x->n == 0) { strcpy(s, "0"); return; }
  for (i = 0; i < x->n; i++) s[i] = '0' + x->d[i];
  sprintf(s + x->n, "e%ld", x->e);
}

static uint64_t rng = 0x9E3779B97F4A7C15ULL;
static uint64_t rnd(void)
{
  rng ^= rng << 13; rng ^= rng >> 7; rng ^= rng << 17;
  return rng;
}
static long rr(long lo, long hi) { return lo + (long)(rnd() % (uint64_t)(hi - lo + 1)); }

/* Exact verdict on dec_fx(s, k): NULL if right, else a reason. */
static const char *verdict(const char *s, int k, int ok, long q, xdec *x)
{
  int neg;
  xdec lo, hi, lim;
  long a = q < 0 ? -q : q;
  xd_parse(x, s, &neg);
  xd_pow2(&lim, 0xFFFFFFFFULL, -k - 1);        /* (2^32-1) 2^(-k-1) */
  if (!ok) return xd_cmp(x, &lim) >= 0 ? NULL : "rejected an in-range number";
  if (xd_cmp(x, &lim) >= 0) return "accepted an out-of-range number";
  if (x->n && (q < 0) != neg && q != 0) return "wrong sign";
  if (x->n == 0 && q != 0) return "zero not zero";
  xd_pow2(&hi, 2 * (uint64_t)a + 1, -k - 1);
  if (xd_cmp(x, &hi) > 0) return "result too small";
  if (xd_cmp(x, &hi) == 0 && (a & 1)) return "tie not to even (upper)";
  if (a > 0) {
    xd_pow2(&lo, 2 * (uint64_t)a - 1, -k - 1);
    if (xd_cmp(x, &lo) < 0) return "result too large";
    if (xd_cmp(x, &lo) == 0 && (a & 1)) return "tie not to even (lower)";
  }
  return NULL;
}

static void gen_number(char *s, int *k)
{
  int nd, i, pt, t, e, lead;
  char *p = s;
  double lg;
  *k = (int)rr(-30, 90);
  if (rr(0, 3) == 0) *p++ = '-'; else if (rr(0, 9) == 0) *p++ = '+';
  nd = rr(0, 9) == 0 ? (int)rr(25, 400) : (int)rr(1, 20);
  lead = rr(0, 4) == 0 ? (int)rr(1, 5) : 0;
  pt = rr(0, 3) == 0 ? -1 : (int)rr(0, nd + lead);
  /* target: value * 2^k around 2^t */
  t = (int)rr(-4, 34);
  lg = (t - *k) * 0.30103;                       /* log10 of target */
  for (i = 0; i < lead + nd; i++) {
    if (i == pt) *p++ = '.';
    *p++ = (char)(i < lead ? '0' : (i == lead ? '1' + rr(0, 8) : '0' + rr(0, 9)));
  }
  if (pt == lead + nd) *p++ = '.';
  /* the leading digit sits at 10^(intdigits - 1 - lead) */
  {
    int intd = pt < 0 ? lead + nd : pt;
    int posl = intd - 1 - lead;
    e = (int)floor(lg) - posl + (int)rr(-1, 1);
  }
  if (e != 0 || rr(0, 3) == 0) {
    p += sprintf(p, "%c%s%s%d", rr(0, 1) ? 'e' : 'E', e < 0 ? "-" : (rr(0, 1) ? "+" : ""),
                 rr(0, 5) == 0 ? "0" : "", abs(e));
  } else if (pt < 0 && lead + nd > 0 && rr(0, 1)) {
    /* no exponent: ok */
  }
  *p = '\0';
  (void)lg;
}

static void test_num(void)
{
  grp g, gt, gs;
  static char s[6000], s2[6000], tmp[XD + 20];
  static xdec x;
  long i;
  g_begin(&g, "dec_fx random decimals exact rounding");
  g_begin(&gt, "dec_fx exact ties to even, tie +- tiny");
  g_begin(&gs, "dec_fx sign symmetry and syntax");
  for (i = 0; i < 20000; i++) {
    int k, ok;
    fx q = 0;
    const char *v;
    gen_number(s, &k);
    ok = dec_fx(s, (long)strlen(s), k, &q);
    v = verdict(s, k, ok, ok ? q : 0, &x);
    g_ok(&g, v == NULL, "'%.80s' k=%d: %s (got %s %ld)", s, k, v ? v : "", ok ? "ok" : "fail", (long)q);
    if (s[0] != '-' && ok) {
      fx q2 = 0;
      snprintf(s2, sizeof s2, "-%s", s[0] == '+' ? s + 1 : s);
      g_ok(&gs, dec_fx(s2, (long)strlen(s2), k, &q2) && q2 == -q,
              "'%.60s' -> %ld, negated %ld", s, (long)q, (long)q2);
    }
  }
  for (i = 0; i < 3000; i++) {
    int k = (int)rr(0, 70), ok;
    uint64_t q = (uint64_t)rr(0, 0x7FFFFFFEL);
    xdec t;
    fx r = 0;
    long want = (long)((q & 1) ? q + 1 : q);
    char *p;
    int j;
    xd_pow2(&t, 2 * q + 1, -k - 1);           /* the tie (q + 1/2) 2^-k */
    /* write as digits with a point: value = D * 10^e, e < 0 */
    p = s;
    if (t.e >= 0) continue;
    {
      long intd = t.n + t.e;                  /* digits before the point */
      if (intd <= 0) { p += sprintf(p, "0."); for (j = 0; j < -intd; j++) *p++ = '0'; intd = 0; }
      for (j = 0; j < t.n; j++) { if (j == intd && intd > 0) *p++ = '.'; *p++ = '0' + t.d[j]; }
      *p = '\0';
    }
    ok = dec_fx(s, (long)strlen(s), k, &r);
    g_ok(&gt, ok && r == want, "tie '%.60s' k=%d want %ld got %ld", s, k, want, (long)r);
    /* + tiny: append zeros and a 1 */
    snprintf(s2, sizeof s2, "%s%0*d1", s, (int)rr(0, 300), 0);
    ok = dec_fx(s2, (long)strlen(s2), k, &r);
    g_ok(&gt, ok && r == (long)q + 1, "tie+ '%.60s' k=%d want %ld got %ld", s2, k, (long)q + 1, (long)r);
    /* - tiny: the last digit (a 5) becomes 4, then 9s */
    strcpy(s2, s);
    s2[strlen(s2) - 1] = '4';
    for (j = (int)rr(1, 300), p = s2 + strlen(s2); j > 0; j--) *p++ = '9';
    *p = '\0';
    ok = dec_fx(s2, (long)strlen(s2), k, &r);
    g_ok(&gt, ok && r == (long)q, "tie- '%.60s' k=%d want %ld got %ld", s2, k, (long)q, (long)r);
    /* same tie in exponent form: digits e exp */
    xd_str(&t, tmp);
    ok = dec_fx(tmp, (long)strlen(tmp), k, &r);
    g_ok(&gt, ok && r == want, "tie '%.60s' k=%d want %ld got %ld", tmp, k, want, (long)r);
  }
  g_end(&g);
  g_end(&gt);
  {
    static const char *bad[] = { "", ".", "-", "+", "e5", "1e", "1e+", "1.2.3", "1x",
                                 "--1", "0x10", "inf", "nan", " 1", "1 ", "1e5.0", 0 };
    static const struct { const char *s; int k; long want; } good[] = {
      { "1", 16, 65536 }, { "-1", 16, -65536 }, { ".5", 16, 32768 }, { "5.", 0, 5 },
      { "+2.5", 0, 2 }, { "3.5", 0, 4 }, { "-2.5", 0, -2 }, { "1e3", 0, 1000 },
      { "1E-3", 20, 1049 }, { "0.000", 16, 0 }, { "-0", 16, 0 },
      { "32767.99999", 16, 2147483647L }, { "1e-400", 16, 0 },
      { "0000000000000000000000000000000000001.5", 0, 2 }, { 0, 0, 0 }
    };
    fx q;
    for (i = 0; bad[i]; i++)
      g_ok(&gs, !dec_fx(bad[i], (long)strlen(bad[i]), 16, &q), "'%s' accepted", bad[i]);
    for (i = 0; good[i].s; i++) {
      int ok = dec_fx(good[i].s, (long)strlen(good[i].s), good[i].k, &q);
      g_ok(&gs, ok && q == good[i].want, "'%s' k=%d want %ld got %s %ld", good[i].s,
              good[i].k, good[i].want, ok ? "" : "fail", (long)q);
    }
    g_ok(&gs, !dec_fx("32768", 5, 16, &q), "32768 accepted in 16.16");
    g_ok(&gs, !dec_fx("1e999999999999999", 17, 16, &q), "1e999999999999999 accepted");
    g_ok(&gs, dec_fx("1e-999999999999999", 18, 16, &q) && q == 0, "1e-huge not 0");
  }
  {   /* dec_eq: equal values in different texts */
    static const struct { const char *a, *b; int eq; } eqs[] = {
      { "1.50", "15e-1", 1 }, { "0.0", "-0", 1 }, { "1", "-1", 0 }, { "12", "120e-1", 1 },
      { "12", "121e-1", 0 }, { "100", "1e2", 1 }, { "0.001", "1e-3", 1 }, { "1.0001", "1", 0 },
      { "007.50", "7.5000", 1 }, { "7.5", "75", 0 }, { "0", "1e-99", 0 }, { 0, 0, 0 }
    };
    for (i = 0; eqs[i].a; i++) {
      dec_num x, y;
      int ok = dec_parse(eqs[i].a, (long)strlen(eqs[i].a), &x) &&
               dec_parse(eqs[i].b, (long)strlen(eqs[i].b), &y);
      g_ok(&gs, ok && dec_eq(&x, &y) == eqs[i].eq && dec_eq(&y, &x) == eqs[i].eq,
           "dec_eq('%s', '%s') should be %d", eqs[i].a, eqs[i].b, eqs[i].eq);
    }
  }
  g_end(&gs);
}

/* ---- independent reading of NFF text for counts and extents ---- */
typedef struct ref {
  long prims, lights, nff, mats, verts, trans;
  double maxlen, at[3], from[3];
  double lpos[64][3], lcol[64][3]; int lhas[64];
  double f_kd[3], f_col[3];   /* first material */
  int nf;
} ref;

static char **toks(const char *text, long *n, char **base)
{
  long cap = 1024, k = 0;
  char **v = malloc(cap * sizeof *v), *t = strdup(text), *p;
  *base = t;
  for (p = strtok(t, " \t\r\n"); p; p = strtok(NULL, " \t\r\n")) {
    if (k == cap) v = realloc(v, (cap *= 2) * sizeof *v);
    v[k++] = p;
  }
  *n = k;
  return v;
}

static int isword(const char *s) { return s[0] >= 'a' && s[0] <= 'z'; }

static void ref_read(const char *text, ref *r)
{
  long n, i;
  char *base;
  char **t = toks(text, &n, &base);
  memset(r, 0, sizeof *r);
#define MX(v) do { double _v = fabs(v); if (_v > r->maxlen) r->maxlen = _v; } while (0)
  for (i = 0; i < n; i++) {
    const char *w = t[i];
    if (!isword(w)) continue;
    if (!strcmp(w, "from") || !strcmp(w, "at")) {
      double *d = !strcmp(w, "at") ? r->at : r->from;
      int j;
      for (j = 0; j < 3; j++) { d[j] = atof(t[i + 1 + j]); MX(d[j]); }
    } else if (!strcmp(w, "hither")) {
      MX(atof(t[i + 1]));
    } else if (!strcmp(w, "l") || !strcmp(w, "light")) {
      int j;
      if (r->lights < 64) {
        for (j = 0; j < 3; j++) { r->lpos[r->lights][j] = atof(t[i + 1 + j]); MX(r->lpos[r->lights][j]); }
        r->lhas[r->lights] = i + 4 < n && !isword(t[i + 4]);
        if (r->lhas[r->lights]) for (j = 0; j < 3; j++) r->lcol[r->lights][j] = atof(t[i + 4 + j]);
      }
      r->lights++;
      if (w[1] == 0) r->nff++;
    } else if (!strcmp(w, "f")) {
      if (r->mats == 0) {
        int j;
        for (j = 0; j < 3; j++) {
          r->f_col[j] = atof(t[i + 1 + j]);
          r->f_kd[j] = atof(t[i + 4]) * r->f_col[j];
        }
      }
      r->mats++;
      if (atof(t[i + 7]) > 0) r->trans++;
    } else if (!strcmp(w, "s")) {
      int j;
      for (j = 0; j < 3; j++) MX(fabs(atof(t[i + 1 + j])) + fabs(atof(t[i + 4])));
      r->prims++;
    } else if (!strcmp(w, "c")) {
      int j;
      for (j = 0; j < 3; j++) {
        MX(fabs(atof(t[i + 1 + j])) + fabs(atof(t[i + 4])));
        MX(fabs(atof(t[i + 5 + j])) + fabs(atof(t[i + 8])));
      }
      r->prims++;
    } else if (!strcmp(w, "p") || !strcmp(w, "pp")) {
      long nv = atol(t[i + 1]), j, per = w[1] ? 6 : 3;
      for (j = 0; j < nv; j++) {
        int c;
        for (c = 0; c < 3; c++) MX(atof(t[i + 2 + j * per + c]));
      }
      r->verts += nv;
      r->prims++;
    } else if (!strcmp(w, "dish") || !strcmp(w, "cap")) {
      int j;
      for (j = 0; j < 3; j++)
        MX(fabs(atof(t[i + 1 + j])) + fabs(atof(t[i + 7])) + fabs(atof(t[i + 8])));
      r->prims++;
    }
  }
  free(base);
  free(t);
}

static char *slurp(const char *path)
{
  FILE *f = fopen(path, "rb");
  long n;
  char *b;
  if (!f) return NULL;
  fseek(f, 0, SEEK_END); n = ftell(f); fseek(f, 0, SEEK_SET);
  b = malloc(n + 1);
  if (fread(b, 1, n, f) != (size_t)n) n = 0;
  b[n] = 0;
  fclose(f);
  return b;
}

/* least g with m * 2^-g <= 32; *edge when m is within 1e-6 of a boundary */
static int ref_g(double m, int *edge)
{
  double l = log2(m / 32);
  int g = (int)ceil(l);
  *edge = fabs(l - floor(l + 0.5)) < 1e-6;
  return g;
}

static double canon(double w, int g) { return w * ldexp(1, 16 - g); }

static void test_spd(void)
{
  static const char *files[] = { "balls_s1", "balls_s1_tess", "balls_s3", "gears_s1",
                                 "jacks_s1", "jacks_s1_tess", "lattice_s1", "mount_s1",
                                 "rings_s1", "rings_s1_tess2", "sombrero_s1", "teapot_s2",
                                 "teapot_s4", "tetra_s2", "tree_s1", 0 };
  int i;
  for (i = 0; files[i]; i++) {
    char path[256], name[256], err[256];
    char *text;
    ref r;
    scn_scene s;
    int ok, edge, g, j, c;
    snprintf(path, sizeof path, "bench/scenes/spd/%s.nff", files[i]);
    text = slurp(path);
    snprintf(name, sizeof name, "spd %s loads", files[i]);
    if (!text) { t_check(name, 0, "cannot read %s", path); continue; }
    ref_read(text, &r);
    ok = scn_load(&s, path, err, sizeof err);
    t_check(name, ok, "%s", err);
    if (!ok) { scn_free(&s); free(text); continue; }
    snprintf(name, sizeof name, "spd %s counts", files[i]);
    t_check(name, s.nprims == r.prims && s.nlights == r.lights && s.nmats == r.mats &&
          s.nverts == r.verts && s.ntransparent == r.trans,
          "prims %d/%ld lights %d/%ld mats %d/%ld verts %d/%ld transparent %d/%ld",
          s.nprims, r.prims, s.nlights, r.lights, s.nmats, r.mats, s.nverts, r.verts,
          s.ntransparent, r.trans);
    g = ref_g(r.maxlen, &edge);
    snprintf(name, sizeof name, "spd %s geo_log2 (max length %g)", files[i], r.maxlen);
    t_check(name, s.geo_log2 == g || (edge && abs(s.geo_log2 - g) <= 1), "expected %d got %d", g, s.geo_log2);
    /* canonical from/at exactly, as round(w * 2^(16-g)) in double (few digits: exact) */
    {
      double fw[3] = { s.from.x, s.from.y, s.from.z }, aw[3] = { s.at.x, s.at.y, s.at.z };
      int good = 1;
      for (j = 0; j < 3; j++) {
        good &= fw[j] == nearbyint(canon(r.from[j], s.geo_log2));
        good &= aw[j] == nearbyint(canon(r.at[j], s.geo_log2));
      }
      snprintf(name, sizeof name, "spd %s canonical from/at", files[i]);
      t_check(name, good, "from %g %g %g at %g %g %g (g %d)", fw[0], fw[1], fw[2], aw[0], aw[1], aw[2], s.geo_log2);
    }
    /* materials: kd of the first */
    {
      int good = 1;
      for (c = 0; c < 3; c++) good &= s.mats[0].kd[c] == (fx)fmin(65536, nearbyint(r.f_kd[c] * 65536));
      snprintf(name, sizeof name, "spd %s first material kd", files[i]);
      t_check(name, good, "kd %d %d %d want %g %g %g", s.mats[0].kd[0], s.mats[0].kd[1], s.mats[0].kd[2],
            r.f_kd[0] * 65536, r.f_kd[1] * 65536, r.f_kd[2] * 65536);
    }
    /* NFF lights: I = pi c D^2 from the canonical positions, 2^(16 - r) */
    {
      double worst = 0, mx = 0, mxe = 0;
      for (j = 0; j < s.nlights && j < 64; j++) {
        double dx = (s.lights[j].pos.x - s.at.x) / 65536.0, dy = (s.lights[j].pos.y - s.at.y) / 65536.0,
               dz = (s.lights[j].pos.z - s.at.z) / 65536.0;
        double d2 = dx * dx + dy * dy + dz * dz;
        for (c = 0; c < 3; c++) {
          double col = r.lhas[j] ? r.lcol[j][c] : 1 / (2 * sqrt((double)r.nff));
          double want = 3.14159265358979323846 * col * d2 * ldexp(1, 16 - s.rad_log2);
          double ea = 3.14159265358979323846 * col * ldexp(1, 16 - s.rad_log2);   /* E at 'at' */
          if (ea > mxe) mxe = ea;
          double e = fabs(s.lights[j].I[c] - want) / fmax(1, want);
          if (e > worst) worst = e;
          if (s.lights[j].I[c] > mx) mx = s.lights[j].I[c];
        }
      }
      snprintf(name, sizeof name, "spd %s NFF light intensities", files[i]);
      t_check(name, worst < 1e-6, "relative error %g", worst);
      for (c = 0; c < 3; c++) if (s.bg[c] > mxe) mxe = s.bg[c];
      /* scn.c SCN_E_LOG2 -2, SCN_I_LOG2 14: the finer of the largest
      ** irradiance at 'at' (or background) in (1/8, 1/4] and the largest
      ** intensity in (8, 16]; intensities never above 2^14 */
      {
        int e_ok = mxe > 0.125 * 65536.0 * 0.999 && mxe <= 0.25 * 65536.0 * 1.0001;
        int i_ok = mx > 8 * 65536.0 * 0.999 && mx <= 16 * 65536.0 * 1.0001;
        int cap = mx > 8192 * 65536.0 * 0.999 && mx <= 16384 * 65536.0 * 1.0001;
        int finer = (e_ok && mx >= 8 * 65536.0 * 0.999) || (i_ok && mxe >= 0.125 * 65536.0 * 0.999);
        snprintf(name, sizeof name, "spd %s rad_log2: E at 'at' in (1/8, 1/4] or I in (8, 16], the finer", files[i]);
        t_check(name, mx <= 16384 * 65536.0 * 1.0001 && (cap || finer),
              "E %g I %g (r %d)", mxe / 65536, mx / 65536, s.rad_log2);
      }
    }
    scn_free(&s);
    free(text);
    snprintf(name, sizeof name, "spd %s freed", files[i]);
    t_check(name, plat_inuse() == 0, "%lu bytes still in use", plat_inuse());
  }
}

/* ---- canonical scale ---- */
static const char *scale_src =
  "b 0.1 0.2 0.3\n"
  "ambient 0.01 0.02 0.03\n"
  "v from @1500 @-7200 @2250 at @0 @125 @-300 up 0 0.25 1.5 angle 50 hither @10\n"
  "resolution 320 200\n"
  "light @1000 @2000 @3000 $15000 $12000 $9000\n"
  "l @-1000 @2000 @3500\n"
  "l @2000 @0 @900 0.5 0.25 0.125\n"
  "f 0.8 0.7 0.6 0.9 0.5 50 0 1.5\n"
  "s @100 @-200 @333 @250\n"
  "c @0 @0 @0 @75 @0 @0 @1234 @-50\n"
  "p 3 @0 @0 @0 @1000 @0 @0 @0 @1000 @1\n"
  "pp 3 @0 @0 @0 0 0 1 @1000 @0 @0 0 0.1 1 @0 @1000 @1 0.1 0 1\n"
  "dish @0 @0 @-500 0 0 1 @750 @1200\n"
  "cap @300 @300 @0 1 1 0 @-900 @600\n"
  "effects shadows caustics\n"
  "quality shadow 512 zem 32 tess 24 curv off palette ramps dither off filter 2\n";

/* '@n': n/1000 * mul/div (mul: 1 or 1024 or 1000); '$n': intensity n/1000 * mul^2 */
static void scale_text(char *out, long mul)
{
  const char *p = scale_src;
  while (*p) {
    if (*p == '@' || *p == '$') {
      int sq = *p == '$';
      long long n = strtoll(p + 1, (char **)&p, 10) * mul * (sq ? mul : 1);
      long long a = n < 0 ? -n : n;
      out += sprintf(out, "%s%lld.%03lld", n < 0 ? "-" : "", a / 1000, a % 1000);
    } else {
      *out++ = *p++;
    }
  }
  *out = 0;
}

static int v3eq(v3 a, v3 b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

static void test_scale(void)
{
  static char t1[4096], t2[4096], t3[4096];
  char err[256];
  scn_scene a, b, c;
  int ok1, ok2, ok3, i, same;
  scale_text(t1, 1);
  scale_text(t2, 1024);
  scale_text(t3, 1000);
  ok1 = scn_parse(&a, "base", t1, (long)strlen(t1), err, sizeof err);
  t_check("scale: base scene parses", ok1, "%s", err);
  ok2 = scn_parse(&b, "x1024", t2, (long)strlen(t2), err, sizeof err);
  t_check("scale: x1024 scene parses", ok2, "%s", err);
  ok3 = scn_parse(&c, "x1000", t3, (long)strlen(t3), err, sizeof err);
  t_check("scale: x1000 scene parses", ok3, "%s", err);
  if (ok1 && ok2 && ok3) {
    int edge;
    double mx = 7.2 + 0.0; /* the largest length: |from.y| = 7.2 */
    t_check("scale: base geo_log2 from the largest length", a.geo_log2 == ref_g(mx, &edge),
          "expected %d got %d", ref_g(mx, &edge), a.geo_log2);
    t_check("scale: x1024 geo_log2 = base + 10", b.geo_log2 == a.geo_log2 + 10, "%d vs %d", b.geo_log2, a.geo_log2);
    t_check("scale: x1000 geo_log2 = base + 9 or 10", c.geo_log2 - a.geo_log2 == 9 || c.geo_log2 - a.geo_log2 == 10,
          "%d vs %d", c.geo_log2, a.geo_log2);
    same = v3eq(a.from, b.from) && v3eq(a.at, b.at) && v3eq(a.up, b.up) && a.hither == b.hither &&
           a.nprims == b.nprims && a.nverts == b.nverts && a.nlights == b.nlights;
    for (i = 0; same && i < a.nprims; i++)
      same = v3eq(a.prims[i].a, b.prims[i].a) && v3eq(a.prims[i].b, b.prims[i].b) &&
             a.prims[i].ra == b.prims[i].ra && a.prims[i].rb == b.prims[i].rb;
    for (i = 0; same && i < a.nverts; i++) same = v3eq(a.verts[i].p, b.verts[i].p) && v3eq(a.verts[i].n, b.verts[i].n);
    t_check("scale: x1024 canonical geometry identical", same, "differs");
    same = a.rad_log2 == b.rad_log2;
    for (i = 0; same && i < a.nlights; i++)
      same = v3eq(a.lights[i].pos, b.lights[i].pos) && a.lights[i].I[0] == b.lights[i].I[0] &&
             a.lights[i].I[1] == b.lights[i].I[1] && a.lights[i].I[2] == b.lights[i].I[2];
    for (i = 0; same && i < 3; i++) same = a.bg[i] == b.bg[i] && a.ambient[i] == b.ambient[i];
    t_check("scale: x1024 (intensity x2^20) radiometry identical", same, "differs (r %d %d)", a.rad_log2, b.rad_log2);
    {
      double f = 1000.0 / ldexp(1, c.geo_log2 - a.geo_log2), worst = 0;
      for (i = 0; i < a.nverts; i++) {
        double e = fabs(c.verts[i].p.x - a.verts[i].p.x * f) + fabs(c.verts[i].p.y - a.verts[i].p.y * f) +
                   fabs(c.verts[i].p.z - a.verts[i].p.z * f);
        if (e > worst) worst = e;
      }
      for (i = 0; i < a.nprims; i++) {
        double e = fabs(c.prims[i].a.x - a.prims[i].a.x * f) + fabs(c.prims[i].ra - a.prims[i].ra * f);
        if (e > worst) worst = e;
      }
      t_check("scale: x1000 canonical geometry within rounding", worst <= 3, "worst %g units", worst);
    }
    /* the values themselves */
    {
      int g = a.geo_log2;
      double want_light = 15.0 * ldexp(1, 16 - 2 * g - a.rad_log2);
      t_check("scale: sphere centre = round(w 2^(16-g))", a.prims[0].a.z == (fx)nearbyint(canon(0.333, g)),
            "%d vs %g", a.prims[0].a.z, canon(0.333, g));
      t_check("scale: light intensity = I 2^(16-2g-r)", fabs(a.lights[0].I[0] - want_light) <= 0.5,
            "%d vs %g", a.lights[0].I[0], want_light);
      t_check("scale: background = b 2^(16-r)", fabs(a.bg[2] - 0.3 * ldexp(1, 16 - a.rad_log2)) <= 0.5,
            "%d", a.bg[2]);
      t_check("scale: ambient = a 2^(16-r)", fabs(a.ambient[1] - 0.02 * ldexp(1, 16 - a.rad_log2)) <= 0.5,
            "%d", a.ambient[1]);
      t_check("scale: up is unit", fabs(sqrt((double)a.up.y * a.up.y + (double)a.up.z * a.up.z) - 65536) < 4 &&
            a.up.x == 0 && fabs(a.up.y / (double)a.up.z - 0.25 / 1.5) < 1e-4, "%d %d %d", a.up.x, a.up.y, a.up.z);
      t_check("scale: dish axis, cap axis unit", a.prims[4].b.z == 65536 &&
            abs(a.prims[5].b.x - 46341) <= 1 && a.prims[5].b.x == a.prims[5].b.y, "%d %d", a.prims[4].b.z, a.prims[5].b.x);
      t_check("scale: view, quality, effects", a.angle == 50 * 65536 && a.resx == 320 && a.resy == 200 &&
            a.q.shadow == 512 && a.q.zem == 32 && a.q.tess == 24 && a.q.curv == 0 && a.q.palette == 0 &&
            a.q.dither == 0 && a.q.filter == 2 && a.effects == (SCN_FX_SHADOWS | SCN_FX_CAUSTICS) &&
            a.effects_given == 1 && a.exposure == 65536, "angle %d res %dx%d q %d %d %d %d %d %d %d fx %d",
            a.angle, a.resx, a.resy, a.q.shadow, a.q.zem, a.q.tess, a.q.curv, a.q.palette, a.q.dither,
            a.q.filter, a.effects);
      t_check("scale: material", a.mats[0].kd[0] == (fx)nearbyint(0.72 * 65536) && a.mats[0].ks == 32768 &&
            a.mats[0].shine == 50 * 65536 && a.nmats == 1, "kd %d ks %d", a.mats[0].kd[0], a.mats[0].ks);
      t_check("scale: kinds", a.prims[0].kind == SCN_SPHERE && a.prims[1].kind == SCN_CONE &&
            a.prims[2].kind == SCN_POLY && a.prims[3].kind == SCN_PATCH && a.prims[4].kind == SCN_DISH &&
            a.prims[5].kind == SCN_CAP && a.prims[5].ra < 0 && a.prims[1].rb < 0, "kinds");
    }
  }
  scn_free(&a); scn_free(&b); scn_free(&c);
  t_check("scale: no leaks", plat_inuse() == 0, "%lu bytes", plat_inuse());
}

/* ---- defaults ---- */
static void test_defaults(void)
{
  const char *t = "v from 0 -4 1 at 0 0 0\nf 1 1 1 1 0 0 0 0\ns 0 0 0 1\n# no up, angle, hither\n";
  scn_scene s;
  char err[256];
  int ok = scn_parse(&s, "defaults", t, (long)strlen(t), err, sizeof err);
  t_check("defaults parse", ok, "%s", err);
  if (ok)
    t_check("defaults: angle 45, 256x256, up z, exposure 1, effects all, hither > 0, quality",
          s.angle == 45 * 65536 && s.resx == 256 && s.resy == 256 && s.up.z == 65536 && s.up.x == 0 &&
          s.exposure == 65536 && s.effects == SCN_FX_ALL && !s.effects_given && s.hither > 0 &&
          s.hither < 65536 && s.q.shadow == ZB_DEF_SHADOW && s.q.zem == ZB_DEF_ZEM &&
          s.q.tess == ZB_DEF_TESS && s.q.curv == 1 && s.q.palette == 1 && s.q.dither == 1 &&
          s.q.filter == ZB_DEF_FILTER && s.q.lpstep == ZB_DEF_LPSTEP && s.nlights == 0,
          "angle %d res %dx%d hither %d", s.angle, s.resx, s.resy, s.hither);
  scn_free(&s);
  /* primitives before any 'f' get a default material; tokens across lines */
  t = "v\nfrom\n0 -4\n1 at 0 0 0 s 0 0 0 1 f 0.5 0.5 0.5 1 0 0 1 0 c 0 0 0 1\n0 0 1 1 # comment\n";
  ok = scn_parse(&s, "tokens", t, (long)strlen(t), err, sizeof err);
  t_check("tokens not lines, default material, transparent counted", ok && s.nmats == 2 &&
        s.prims[0].mat == 0 && s.prims[1].mat == 1 && s.ntransparent == 1 && s.mats[1].kd[0] == 32768,
        "%s nmats %d", err, s.nmats);
  scn_free(&s);
}

/* ---- bad inputs ---- */
static void test_bad(void)
{
  static const struct { const char *file; int line; const char *tok, *msg; } cases[] = {
    { "unknown", 9, "sphere", "unknown statement" },
    { "missing_num", 9, "f", "expected a number" },
    { "extra_num", 8, "2", "number where a statement" },
    { "range", 8, "1e999", "out of range" },
    { "poly2", 8, "2", "at least 3 vertices" },
    { "up0", 4, "up", "zero-length up" },
    { "dish_axis0", 8, "dish", "zero-length dish axis" },
    { "cap_axis0", 8, "cap", "zero-length cap axis" },
    { "dish_f", 8, "-0.5", "focal length" },
    { "dish_f0", 8, "0", "focal length" },
    { "empty", 1, "<eof>", "empty scene" },
    { "comments", 1, "<eof>", "empty scene" },
    { "garbage", 1, "????", "unknown statement" },
    { "truncated", 11, "<eof>", "expected a number" },
    { "quality_key", 8, "shine", "unknown quality key" },
    { "quality_val", 9, "maybe", "bad quality value" },
    { "quality_tess", 8, "2", "bad quality value" },
    { "effects", 9, "glitter", "unknown effect" },
    { "res0", 4, "0", "resolution out of range" },
    { "resbig", 4, "4096", "resolution out of range" },
    { "hither_neg", 4, "-1", "negative hither" },
    { "noview", 3, "<eof>", "missing view" },
    { "pp_normal0", 10, "0", "zero-length normal" },
    { "cap_rim", 8, "3", "rim radius" },
    { "angle", 8, "angle", "unknown statement" },
    { "angle180", 3, "180", "angle out of range" },
    { "light_col", 8, "<eof>", "expected a number" },
    { "badnum", 8, "1.2.3", "expected a number" },
    { "from_at", 1, "v", "'from' equals 'at'" },
    { "up_par", 2, "v", "parallel to the view" },
    { "from_at_text", 1, "v", "'from' equals 'at'" },
    { "big19", 8, "9999999999999999999", "scene too large" },
    { "scale_view", 8, "1e9", "scene too large for its view" },
    { 0, 0, 0, 0 }
  };
  int i;
  for (i = 0; cases[i].file; i++) {
    char path[256], err[256], want[300], name[300];
    scn_scene s;
    int ok;
    snprintf(path, sizeof path, "test/bad/%s.nff", cases[i].file);
    ok = scn_load(&s, path, err, sizeof err);
    snprintf(want, sizeof want, "%s:%d: ", path, cases[i].line);
    snprintf(name, sizeof name, "bad %s: %s", cases[i].file, cases[i].msg);
    {
      char near[100];
      snprintf(near, sizeof near, "near '%s'", cases[i].tok);
      t_check(name, !ok && strncmp(err, want, strlen(want)) == 0 && strstr(err, cases[i].msg) &&
            strlen(err) >= strlen(near) && !strcmp(err + strlen(err) - strlen(near), near),
            "expected '%s... %s ... %s' got %s '%s'", want, cases[i].msg, near, ok ? "success" : "", err);
    }
    scn_free(&s);
    snprintf(name, sizeof name, "bad %s: nothing leaked", cases[i].file);
    t_check(name, plat_inuse() == 0, "%lu bytes", plat_inuse());
  }
  {
    char err[256];
    scn_scene s;
    int ok = scn_load(&s, "test/bad/no_such_file.nff", err, sizeof err);
    t_check("bad: missing file", !ok && strstr(err, "test/bad/no_such_file.nff") && strstr(err, "cannot open"),
          "got '%s'", err);
    scn_free(&s);
    scn_free(&s);
    t_check("bad: scn_free twice is harmless", plat_inuse() == 0, "leak");
  }
  /* every prefix of a good scene fails cleanly or parses: no crash, no leak */
  {
    char *text = slurp("bench/scenes/spd/balls_s1.nff");
    long n = text ? (long)strlen(text) : 0, cut, bad = 0;
    for (cut = 0; cut < n; cut += 7) {
      scn_scene s;
      char err[128];
      char *copy = malloc(cut + 1);
      memcpy(copy, text, cut);   /* no terminator: the reader must not run past */
      scn_parse(&s, "prefix", copy, cut, err, sizeof err);
      scn_free(&s);
      free(copy);
      if (plat_inuse() != 0) bad++;
    }
    t_check("bad: every prefix of balls parses or fails without leaks", text && bad == 0, "%ld leaks", bad);
    free(text);
  }
  /* random garbage, and random byte flips of a good scene */
  {
    char *text = slurp("bench/scenes/spd/tetra_s2.nff");
    long n = (long)strlen(text), it, bad = 0, okc = 0;
    for (it = 0; it < 3000; it++) {
      scn_scene s;
      char err[128];
      char *b = malloc(n);
      long j;
      memcpy(b, text, n);
      for (j = rr(1, 4); j > 0; j--) b[rr(0, n - 1)] = (char)rr(0, 255);
      if (it % 10 == 0) for (j = 0; j < n; j++) b[j] = (char)rr(0, 255);
      err[0] = 0;
      if (scn_parse(&s, "fuzz", b, n, err, sizeof err)) okc++;
      else if (strncmp(err, "fuzz:", 5) != 0 || !strstr(err, " near '")) bad++;
      scn_free(&s);
      free(b);
      if (plat_inuse() != 0) bad++;
    }
    t_check("bad: 3000 corrupted scenes fail with a located message, no leaks", bad == 0,
          "%ld bad (%ld parsed)", bad, okc);
    free(text);
  }
}

/* ---- a byte-order mark and DOS end-of-file marks are not statements ---- */
static void test_marks(void)
{
  static const char *const texts[] = {
    "\xEF\xBB\xBFv from 0 -4 1 at 0 0 0\ns 0 0 0 1\n",     /* UTF-8 BOM      */
    "v from 0 -4 1 at 0 0 0\r\ns 0 0 0 1\r\n\x1A",          /* trailing ^Z    */
    "\xEF\xBB\xBFv from 0 -4 1 at 0 0 0\ns 0 0 0 1\x1A\x1A\x1A", /* both, CP/M pad */
    "v from 0 -4 1 at 0 0 0\ns 0 0 0 1\n\x1Agarbage after ^Z\n",
    0
  };
  int i;
  for (i = 0; texts[i]; i++) {
    scn_scene s;
    char err[256], name[64];
    int ok = scn_parse(&s, "marks", texts[i], (long)strlen(texts[i]), err, sizeof err);
    snprintf(name, sizeof name, "BOM / ^Z accepted (case %d)", i);
    t_check(name, ok && s.nprims == 1 && s.prims[0].line == 2, "%s", err);
    scn_free(&s);
  }
  {   /* a BOM is only a mark at the start; ^Z before a statement ends it */
    scn_scene s;
    char err[256];
    const char *t = "v from 0 -4 1 at 0 0 0\n\xEF\xBB\xBFs 0 0 0 1\n";
    int ok = scn_parse(&s, "marks", t, (long)strlen(t), err, sizeof err);
    t_check("BOM after the start is an unknown statement", !ok &&
          strstr(err, "marks:2: unknown statement near '???s'"), "%s", ok ? "accepted" : err);
    scn_free(&s);
    t = "\x1Av from 0 -4 1 at 0 0 0\n";
    ok = scn_parse(&s, "marks", t, (long)strlen(t), err, sizeof err);
    t_check("^Z first: an empty scene", !ok && strstr(err, "marks:1: empty scene"), "%s", ok ? "accepted" : err);
    scn_free(&s);
  }
}

/* ---- allocation failures ---- */
static void test_alloc(void)
{
  unsigned long i;
  int bad = 0, failed = 0;
  for (i = 1; i <= 8; i++) {
    scn_scene s;
    char err[256];
    int ok;
    plat_fail_after(i);
    ok = scn_load(&s, "bench/scenes/spd/rings_s1.nff", err, sizeof err);
    plat_fail_after(0);
    if (!ok) { failed++; if (!strstr(err, "out of memory")) bad++; }
    scn_free(&s);
    if (plat_inuse() != 0) bad++;
  }
  t_check("allocation failures: located 'out of memory', no leaks", bad == 0 && failed > 0,
        "%d bad, %d failed", bad, failed);
}

/* ---- command-line parsers ---- */
static void test_cli(void)
{
  /* (named: a positional list went stale as knobs were added) */
  scn_quality q = { .shadow = 1, .zem = 2, .tess = 3, .tesserr = FX_INT(2), .curv = 1,
                    .palette = 1, .dither = 1, .filter = 1, .lpstep = 1, .lpadapt = 1,
                    .planar = 0, .shade = 1, .mirgrid = 1, .recv = 1, .aa = 1, .mem = 0 };
  char err[128];
  t_check("scn_set_quality shadow=1024", knob_set_quality(&q, "shadow=1024", err, sizeof err) && q.shadow == 1024, "%s", err);
  t_check("scn_set_quality lpstep=4", knob_set_quality(&q, "lpstep=4", err, sizeof err) && q.lpstep == 4, "%s", err);
  t_check("scn_set_quality lpstep=0 is out of range", !knob_set_quality(&q, "lpstep=0", err, sizeof err), "accepted");
  t_check("scn_set_quality curv=off palette=ramps dither=0 filter=3 zem=16 tess=8",
        knob_set_quality(&q, "curv=off", err, sizeof err) && knob_set_quality(&q, "palette=ramps", err, sizeof err) &&
        knob_set_quality(&q, "dither=0", err, sizeof err) && knob_set_quality(&q, "filter=3", err, sizeof err) &&
        knob_set_quality(&q, "zem=16", err, sizeof err) && knob_set_quality(&q, "tess=8", err, sizeof err) &&
        q.curv == 0 && q.palette == 0 && q.dither == 0 && q.filter == 3 && q.zem == 16 && q.tess == 8, "%s", err);
  t_check("scn_set_quality unknown key", !knob_set_quality(&q, "shine=3", err, sizeof err) && strstr(err, "shine"), "%s", err);
  t_check("scn_set_quality shade=exact, shade=1; shade=3 is a bad value",
        knob_set_quality(&q, "shade=exact", err, sizeof err) && q.shade == 0 &&
        knob_set_quality(&q, "shade=1", err, sizeof err) && q.shade == 1 &&
        !knob_set_quality(&q, "shade=3", err, sizeof err) && strstr(err, "fast or exact"), "%s", err);
  t_check("scn_set_quality recv=map, recv=screen; recv=pixels is a bad value",
        knob_set_quality(&q, "recv=map", err, sizeof err) && q.recv == 0 &&
        knob_set_quality(&q, "recv=screen", err, sizeof err) && q.recv == 1 &&
        !knob_set_quality(&q, "recv=pixels", err, sizeof err) && strstr(err, "screen or map"), "%s", err);
  t_check("scn_set_quality bad value", !knob_set_quality(&q, "shadow=big", err, sizeof err) && strstr(err, "big") &&
        !knob_set_quality(&q, "shadow=0", err, sizeof err) && !knob_set_quality(&q, "shadow", err, sizeof err) &&
        !knob_set_quality(&q, "curv=maybe", err, sizeof err) && q.shadow == 1024 && q.curv == 0, "%s", err);
  t_check("knob_parse_effects", knob_parse_effects("shadows,caustics", 0, 0) == 3 && knob_parse_effects("all", 0, 0) == 15 &&
        knob_parse_effects("none", 0, 0) == 0 && knob_parse_effects("reflections,highlights", 0, 0) == 12 &&
        knob_parse_effects("shadows,glitter", 0, 0) == -1 && knob_parse_effects("", 0, 0) == -1 &&
        knob_parse_effects("shadows,", 0, 0) == -1, "wrong bits");
}

int main(void)
{
  test_num();
  test_spd();
  test_scale();
  test_defaults();
  test_bad();
  test_marks();
  test_alloc();
  test_cli();
  return t_finish();
}
