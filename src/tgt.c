/*
** tgt.c -- an error target: presets in turn until two agree (see tgt.h).
*/
#include "tgt.h"
#include "plat.h"
#include "fmt.h"

/* A sum of 32-bit values over a picture, exact: 64 bits as two halves. */
typedef struct tgt_sum { zb_u32 hi, lo; } tgt_sum;

static void sum_add(tgt_sum *s, zb_u32 v)
{
  s->lo = (s->lo + v) & 0xFFFFFFFFUL;
  if (s->lo < v) s->hi++;
}

/* n / d as 16.16, at most 32767 (d > 0): both shifted down until they
** fit 31 bits (the ratio keeps its 15 leading bits at least: d >= n/2^15
** or the cap applies). */
static fx sum_ratio(tgt_sum n, tgt_sum d)
{
  while (n.hi || d.hi || n.lo > 0x7FFFFFFFUL || d.lo > 0x7FFFFFFFUL) {
    n.lo = (n.lo >> 1) | ((n.hi & 1) << 31); n.hi >>= 1;
    d.lo = (d.lo >> 1) | ((d.hi & 1) << 31); d.hi >>= 1;
  }
  if (d.lo == 0) return FX_INT(32767);
  if (n.lo / d.lo >= 32767) return FX_INT(32767);
  return fx_muldiv_exact((zb_i32)n.lo, FX_ONE, (zb_i32)d.lo);
}

static zb_u32 mag(fx v) { return v < 0 ? (zb_u32)-(v + 1) + 1 : (zb_u32)v; }

/* The mean of a pixel's three channels (non-negative). */
static zb_u32 mean3(const fx *v)
{
  zb_u32 s = 0;
  int c;
  for (c = 0; c < 3; c++) if (v[c] > 0) s += (zb_u32)v[c] / 3;
  return s;
}

/* Reflected light's 99th percentile over the pixels that have some: a
** histogram of 64 bins up to the largest, the bin's upper edge (within
** 1/64 of the largest: the regions' threshold is 5% of it). */
#define TGT_BINS 64
static zb_u32 refl_p99(const rnd_ctx *r, long np)
{
  unsigned long hist[TGT_BINS], cnt = 0, acc = 0, want;
  zb_u32 mx = 0, v;
  long k;
  int b;
  for (k = 0; k < np; k++)
    if ((v = mean3(r->refl + k * 3)) > mx) mx = v;
  if (mx == 0) return 0;
  for (b = 0; b < TGT_BINS; b++) hist[b] = 0;
  for (k = 0; k < np; k++) {
    v = mean3(r->refl + k * 3);
    if (v == 0) continue;
    b = (int)fx_muldiv_exact((zb_i32)(v & 0x7FFFFFFFUL), TGT_BINS - 1,
                             (zb_i32)(mx & 0x7FFFFFFFUL));
    hist[b]++; cnt++;
  }
  want = cnt - cnt / 100;
  for (b = 0; b < TGT_BINS - 1; b++) {
    acc += hist[b];
    if (acc >= want) break;
  }
  return (zb_u32)fx_muldiv_exact((zb_i32)(mx & 0x7FFFFFFFUL), b + 1, TGT_BINS - 1);
}

fx tgt_diff(const fx *a, const rnd_ctx *r, fx reg[3])
{
  long np = (long)r->o.w * r->o.h, k;
  tgt_sum num[3], den[3];
  zb_u32 ref = refl_p99(r, np);
  fx worst = 0;
  int g, c;
  for (g = 0; g < 3; g++) num[g].hi = num[g].lo = den[g].hi = den[g].lo = 0;
  for (k = 0; k < np; k++) {
    const fx *b = r->rgb + k * 3;
    zb_u32 rf, dr, all;
    if (r->mat[k] < 0) continue;
    if (r->s->mats[r->mat[k]].ks > 0) g = 2;              /* mirror */
    else {
      rf = mean3(r->refl + k * 3);
      all = mean3(b);
      dr = all > rf ? all - rf : 0;
      if (rf > 0 && (rf > ref / 20 || rf > dr / 10)) g = 0;   /* caustic */
      else if (dr > 0 && rf <= dr / 100) g = 1;              /* direct */
      else continue;
    }
    for (c = 0; c < 3; c++) {
      sum_add(&num[g], mag(fx_sub(a[k * 3 + c], b[c])));
      sum_add(&den[g], mag(b[c]));
    }
  }
  for (g = 0; g < 3; g++) {
    reg[g] = (den[g].hi | den[g].lo) ? sum_ratio(num[g], den[g]) : -1;
    if (reg[g] > worst) worst = reg[g];
  }
  return worst;
}

/* The finer picture of the closest pair so far (rgb, mat), kept for the
** end when the target is not reached. */
typedef struct tgt_keep { fx *rgb; short *mat; int level; } tgt_keep;

static int tgt_keep_copy(tgt_keep *kp, const rnd_ctx *r, long np, int k)
{
  long j;
  if (!kp->rgb) {
    kp->rgb = (fx *)plat_alloc((unsigned long)np * 3 * sizeof(fx));
    kp->mat = (short *)plat_alloc((unsigned long)np * sizeof(short));
    if (!kp->rgb || !kp->mat) return 0;
  }
  for (j = 0; j < np * 3; j++) kp->rgb[j] = r->rgb[j];
  for (j = 0; j < np; j++) kp->mat[j] = r->mat[j];
  kp->level = k;
  return 1;
}

/* Not reached: the kept picture replaces the last one in r. */
static void tgt_unkeep(tgt_keep *kp, rnd_ctx *r, tgt_info *info)
{
  fx *t = r->rgb;
  short *m = r->mat;
  if (!kp->rgb || kp->level == info->level) return;
  r->rgb = kp->rgb; r->mat = kp->mat;
  kp->rgb = t; kp->mat = m;
  info->level = kp->level;
}

int tgt_render(rnd_ctx *r, const scn_scene *s, const rnd_opts *o,
               tgt_info *info, char *err, int n)
{
  rnd_opts t = *o;
  fx *prev = 0, least = -1;
  tgt_keep kp;
  unsigned long t0 = plat_us();
  long np = 0, j;
  int k, ok = 1;                  /* 0: a render failed, -1: a copy */
  kp.rgb = 0; kp.mat = 0; kp.level = -1;
  info->level = -1; info->reached = 0; info->renders = 0;
  for (k = 0; k < KNOB_PRESETS - 1; k++) {
    info->est[k] = -1;
    info->reg[k][0] = info->reg[k][1] = info->reg[k][2] = -1;
  }
  t.keep_refl = 1;
  for (k = 0; k < KNOB_PRESETS; k++) {
    knob_preset_set(&t.q, k);
    if (k > 0) rnd_free(r);
    if (!rnd_render(r, s, &t, err, n)) { ok = 0; break; }
    info->renders++;
    info->level = k;
    if (prev) {
      fx e = info->est[k - 1] = tgt_diff(prev, r, info->reg[k - 1]);
      if (e <= o->q.err) { info->reached = 1; break; }
      if (k < KNOB_PRESETS - 1 && (least < 0 || e < least)) {
        least = e;
        if (!tgt_keep_copy(&kp, r, np, k)) { ok = -1; break; }
      } else if (least < 0 || e < least) kp.level = -1;   /* the last wins */
    }
    if (k == KNOB_PRESETS - 1) break;
    if (!prev) {
      np = (long)r->o.w * r->o.h;
      prev = (fx *)plat_alloc((unsigned long)np * 3 * sizeof(fx));
      if (!prev) { ok = -1; break; }
    }
    for (j = 0; j < np * 3; j++) prev[j] = r->rgb[j];
  }
  if (ok > 0 && !info->reached && kp.level >= 0) tgt_unkeep(&kp, r, info);
  if (ok < 0) fmt_str(err, n, "out of memory (err: a copy of a picture)");
  plat_free(prev); plat_free(kp.rgb); plat_free(kp.mat);
  info->us = (plat_us() - t0) & 0xFFFFFFFFUL;
  return ok > 0;
}
