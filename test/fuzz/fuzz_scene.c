/*
** fuzz_scene.c -- libFuzzer target for the scene reader and the renderer's
** setup (issue 6, item 2).  Test code (C99), linked with the engine and
** the hosted platform layer under ASan + UBSan:
**   clang -fsanitize=fuzzer,address,undefined (test/hard.mk:
**   make build/fuzz/fuzz_scene; test/fuzz/fuzz.sh runs it).
**
** Each input is a scene file.  scn_parse reads it (inputs over FUZZ_MAXLEN
** bytes are skipped, the reader's own limits are far larger); a scene
** that loads is rendered when it is small (at most FUZZ_MAXPRIMS
** primitives, FUZZ_MAXVERTS vertices, FUZZ_MAXLIGHTS lights), at 8x8
** pixels with 16-texel shadow faces, 8-texel environment maps and at
** most 8 segments around curved primitives, whatever its 'resolution'
** and 'quality' ask, then palettized the way its 'quality' says.  So
** every input's work is bounded: a crash, a sanitizer report, a hang
** (libFuzzer -timeout), an allocation above -malloc_limit_mb, or engine
** memory still allocated at the end (plat_inuse, a leak of the engine's
** own books) is a finding.  The bytes themselves pick the effects.
*/
#include <stdint.h>
#include <stddef.h>
#include <stdlib.h>
#include <stdio.h>
#include "scn.h"
#include "rnd.h"
#include "pal.h"
#include "plat.h"

#define FUZZ_MAXLEN    8192
#define FUZZ_MAXPRIMS  48
#define FUZZ_MAXVERTS  400
#define FUZZ_MAXLIGHTS 4

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  scn_scene s;
  rnd_ctx r;
  rnd_opts o;
  char err[512];
  unsigned long before = plat_inuse();
  if (size > FUZZ_MAXLEN) return 0;
  if (scn_parse(&s, "fuzz", (const char *)data, (long)size, err, (int)sizeof err) &&
      s.nprims <= FUZZ_MAXPRIMS && s.nverts <= FUZZ_MAXVERTS && s.nlights <= FUZZ_MAXLIGHTS) {
    unsigned h = 0;
    size_t i;
    for (i = 0; i < size; i++) h = h * 31u + data[i];
    o.w = o.h = 8;
    o.q = s.q;
    o.q.shadow = 16;
    o.q.zem = 8;
    if (o.q.tess > 8) o.q.tess = 8;
    if (o.q.filter > 2) o.q.filter = 2;
    o.effects = (h & 16) ? (int)(h & SCN_FX_ALL) : s.effects;
    o.progress = 0;
    o.dump = 0;
    o.preview = 0;
    o.preview_ctx = 0;
    fx_clear();
    if (rnd_render(&r, &s, &o, err, (int)sizeof err)) {
      pal_input in;
      pal_image im;
      fx (*mc)[3] = plat_alloc((unsigned long)(s.nmats + 1) * sizeof *mc);
      int k, c;
      if (mc) {
        for (k = 0; k < s.nmats; k++)
          for (c = 0; c < 3; c++) mc[k][c] = s.mats[k].kd[c];
        in.w = o.w; in.h = o.h; in.rgb = r.rgb; in.mat = r.mat;
        in.matcol = (const fx (*)[3])mc; in.nmats = s.nmats;
        for (c = 0; c < 3; c++) in.bgcol[c] = s.bg[c];
        in.exposure = s.exposure; in.rad_log2 = s.rad_log2;
        if (pal_make(&in, o.q.palette, o.q.dither, &im)) pal_free(&im);
        plat_free(mc);
      }
    }
    rnd_free(&r);
  }
  scn_free(&s);
  if (plat_inuse() != before) {
    fprintf(stderr, "fuzz_scene: engine memory leaked: %lu bytes in use, %lu before\n",
            plat_inuse(), before);
    abort();
  }
  return 0;
}
