/*
** fuzz_scene.c -- libFuzzer target for the scene reader and the renderer's
** setup (issue 6, item 2).  Test code (C99), linked with the engine and
** the hosted platform layer under ASan + UBSan:
**   clang -fsanitize=fuzzer,address,undefined (test/hard.mk:
**   make build/fuzz/fuzz_scene; test/fuzz/fuzz.sh runs it).
**
** Each input is a scene file.  scn_parse reads it (inputs over FUZZ_MAXLEN
** = 64 KB are skipped, the reader's own limits are far larger); a scene
** that loads is rendered when it is small (at most FUZZ_MAXPRIMS
** primitives, FUZZ_MAXVERTS vertices, FUZZ_MAXLIGHTS lights), at 1..12
** pixels a side, with the scene's quality knobs capped (shadow 32, zem
** 16, tess 10) or, for half the inputs, every knob (shadow, zem, tess,
** filter, lpstep, curv, palette, dither, planar) picked by the input's hash, then
** palettized.  ZB_CHECK invariants are on (-DZB_CHECKS=1).  So
** every input's work is bounded: a crash, a sanitizer report, a hang
** (libFuzzer -timeout), an allocation above -malloc_limit_mb, or engine
** memory still allocated at the end (plat_inuse, a leak of the engine's
** own books) is a finding.  The bytes themselves pick the effects.
*/
#include <stdint.h>
#include <stddef.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>
#include "scn.h"
#include "rnd.h"
#include "pal.h"
#include "plat.h"
#include "render1.h"

#define FUZZ_MAXLEN    65536
#define FUZZ_MAXPRIMS  48
#define FUZZ_MAXVERTS  400
#define FUZZ_MAXLIGHTS 4

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  scn_scene s;
  rnd_opts o;
  char err[512];
  unsigned long before = plat_inuse();
  if (size > FUZZ_MAXLEN) return 0;
  if (scn_parse(&s, "fuzz", (const char *)data, (long)size, err, (int)sizeof err) &&
      s.nprims <= FUZZ_MAXPRIMS && s.nverts <= FUZZ_MAXVERTS && s.nlights <= FUZZ_MAXLIGHTS) {
    unsigned h = 0;
    size_t i;
    for (i = 0; i < size; i++) h = h * 31u + data[i];
    /* every field known (mem 0: no budget; lean, batch: the render's own
    ** choice), as gen_scene.c does */
    memset(&o, 0, sizeof o);
    /* the input's hash picks the size and every quality knob (small
    ** values, so each input stays quick), or keeps the scene's own */
    o.w = 1 + (int)((h >> 5) % 12);
    o.h = 1 + (int)((h >> 9) % 12);
    o.q = s.q;
    if (h & 32768) {
      o.q.shadow = 1 + (int)((h >> 13) % 32);
      o.q.zem = 1 + (int)((h >> 18) % 16);
      o.q.tess = 3 + (int)((h >> 22) % 8);
      o.q.filter = (int)((h >> 25) % 9);
      o.q.lpstep = 1 + (int)((h >> 28) % 8);
      o.q.curv = (int)((h >> 31) & 1);
      o.q.palette = (int)((h >> 4) & 1);
      o.q.dither = (int)((h >> 3) & 1);
      o.q.planar = (int)((h >> 2) & 1);
      o.q.aa = 1 + (int)((h >> 1) % 3 == 0);   /* a third at 2 x 2 */
    } else {
      if (o.q.shadow > 32 || o.q.shadow <= 0) o.q.shadow = 32;  /* 0: chosen, >= 256 */
      if (o.q.zem > 16) o.q.zem = 16;
      if (o.q.tess > 10) o.q.tess = 10;
    }
    o.effects = (h & 16) ? (int)(h & SCN_FX_ALL) : s.effects;
    o.progress = 0;
    o.dump = 0;
    o.preview = 0;
    o.preview_ctx = 0;
    render1(&s, &o, 0);
  }
  scn_free(&s);
  if (plat_inuse() != before) {
    fprintf(stderr, "fuzz_scene: engine memory leaked: %lu bytes in use, %lu before\n",
            plat_inuse(), before);
    abort();
  }
  return 0;
}
