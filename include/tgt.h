/*
** tgt.h -- an error target (-q err=P): the presets low, default, high and
** best rendered in turn until two in a row differ by at most P (tgt_*).
**
** The difference between preset k and the next finer one, k + 1, is an
** estimate of preset k's error: the finer preset's own error is smaller
** (bench/README.txt measures both against the exact reference).  It is
** measured as the bench measures error against zref: relative L1 of the
** linear radiance, sum |a - b| / sum b, in each of three regions of the
** finer picture -- the caustic region (non-mirror pixels whose reflected
** light exceeds 5% of its 99th percentile or 10% of their direct light),
** the direct region (non-mirror pixels with direct light and reflected
** light at most 1% of it) and the mirror pixels -- and the largest of
** the three counts.  The picture kept is the finer one of the pair (it
** is made already and is better).  Under P at no pair: best is kept,
** and reached is 0.
*/
#ifndef TGT_H
#define TGT_H

#include "rnd.h"
#include "knob.h"

typedef struct tgt_info {
  int level;             /* the preset of the picture kept (knob.h)      */
  int reached;           /* 1: est[level - 1] <= P                       */
  int renders;           /* renders made                                 */
  fx est[KNOB_PRESETS - 1];  /* est[k]: preset k's difference from k + 1
                             (the largest region's), -1: not measured    */
  fx reg[KNOB_PRESETS - 1][3];  /* per region: caustic, direct, mirror;
                             -1: the region is empty                     */
  unsigned long us;      /* the renders' time, microseconds              */
} tgt_info;

/* Renders s as rnd_render does (r, o, err, n alike), at the presets from
** low on until the target o->q.err is met (its knobs shadow, zem, tess,
** tesserr, filter, lpstep are the presets'; the others o's).  r holds the
** picture kept, info what was done.  0 on failure, as rnd_render. */
int tgt_render(rnd_ctx *r, const scn_scene *s, const rnd_opts *o,
               tgt_info *info, char *err, int n);

/* The relative L1 difference of radiance a (w*h*3, the coarser picture)
** from r's picture in each region of r's (tgt.h's text): reg[0..2], -1
** for an empty region; returns the largest. */
fx tgt_diff(const fx *a, const rnd_ctx *r, fx reg[3]);

#endif
