/*
** mem.h -- the memory budget's plan (mem_*), issue 16: what a render's
** environment maps will hold, estimated before they are built, so that
** the face size and the lean maps are chosen to fit the first time; and
** the ladder of coarser configurations rnd_render falls back on when the
** estimate was short.
**
** The estimate: up to MEM_SAMPLES maps that are not planar (spread over
** the reflectors) are built whole at MEM_SAMPLE_N texels a face and
** freed; their entries a texel (the scene's depth complexity seen from
** them) scale every map to face size n: entries grow as the texels, n^2.
** A map of face size n then holds 6 n^2 list heads, that many times the
** entries a texel, its 8x8 blocks' bounds, half a pool chunk unused, a
** chunk of flux, and (not lean) the mesh's outcodes and cull bits; all of
** them at once during the light passes, the peak (the shading keeps only
** the lit part, mem_compact).  Every face counted as built: an upper
** bound for maps that see nothing on some faces.  Beside them the
** largest light's shadow cube: 4 bytes a texel of each face some run of
** the mesh reaches (its bounding sphere not outside the face).  When the
** estimate does not fit, the plan halves whichever of the maps and the
** cube holds more (the cube only when -q shadow gave its size).
** First, with no map built: the same estimate at the most entries a
** texel can hold (each triangle once, but the reflector's own); when
** that fits as asked, the sampled one would too, and nothing is sampled
** (--stats then shows that one).
*/
#ifndef MEM_H
#define MEM_H

#include "rnd.h"

#define MEM_SAMPLES 4
#define MEM_SAMPLE_N 16

/* Batches (issue 16): the maps are made (mir_trace), lit (every light's
** light pass, in the lights' order) and compacted (mem_finish) a batch at
** a time, in the reflectors' order, so that at any moment only one
** batch's maps are whole and the others not built yet or compacted.  A
** batch takes as many maps as the plan's estimate of a whole map (the
** one above, n and lean as chosen) puts beside what is held when it
** starts (plat_inuse: the compacted maps of the batches before it) and
** what its light passes add (the largest shadow cube as the plan counts
** it, the mirror pixels, the light pass's own; these with the plan's
** quarter off, the maps whole: their upper bound, as the first batch is
** the largest), within 1 / MEM_BATCH_FIT of the budget; at least one.  So when
** the plan's estimate of the peak with every map whole fits in that,
** there is one batch, all the maps, as before batches (test/batch.sh:
** scenes/); the first batches are the largest, the compacted maps
** leaving less room to the later ones.  Each light's shadow buffer is
** made again for each batch (the cost of a batch).  A map's deposits do
** not depend on the batches (lp_run_set), nor its mirror pixels
** (mir_trace): the images are bit-identical to one batch's (test/batch.sh;
** ZBEM_BATCH forces the maps a batch, main.c). */
#define MEM_BATCH_FIT 2
/* ... and at least 1 / MEM_BATCH_MAX of the maps a batch: at most
** MEM_BATCH_MAX batches (and so shadow buffers made MEM_BATCH_MAX times),
** even where a batch then holds more than its share of the budget; and
** when before the first batch not even that many fit their share, while
** the plan's estimate of every map whole fits the budget, one batch of
** all: batches could not bring the peak down to their share, and would
** only make the shadow buffers again (balls_s3's i386 build: 8 -> 1) */
#define MEM_BATCH_MAX 8

/* Under a budget (r->o.mem), after pm_plan has marked the planar maps
** and before the others are set up (zem_init): the face size and lean
** maps whose estimated peak fits, set in r->o (r->st: the estimate, and
** planned when it chose smaller or lean maps; r->bt_*: the estimates the
** batches are made from, bt_map 0: one batch). */
void mem_plan(rnd_ctx *r);
/* The end (exclusive) of the batch of maps that starts at reflector k0,
** when it starts (above; r->o.batch > 0: that many maps that are not
** planar); r->st.batch_maps the most a batch took. */
int mem_batch_end(rnd_ctx *r, int k0);
/* After every light pass of a batch, maps k0..k1 - 1: each map's flux
** becomes irradiance (zem_finalize) and its entries no lookup reads are
** dropped (but with --dump).  0 on out of memory.
**
** Dropping: for the lookups of filter radius k (zem_irradiance) only.
** A lookup whose filter holds no lit entry of its primitive adds
** nothing, so what it reads does not matter; kept are the entries of
** primitives that hold light, in texels within 2k - 1 of a lit one, and,
** when light lies near a face's edge, in the band of 2k + 1 texels
** along every edge (filters cross the seams).  Every list keeps all
** the entries of a primitive or none, so the lookups find what they
** found before: images are bit-identical.  A map that keeps no entry
** keeps no face either.  No trace or build after it. */
int mem_finish(rnd_ctx *r, int k0, int k1);
/* Level k of the retry ladder (rnd_render): t from o, no finer than u
** (the attempt that did not fit); 0 when level k is no coarser than
** level k - 1. */
int mem_coarser(rnd_opts *t, const rnd_opts *o, const rnd_opts *u, int k);

#endif
