/*
** render1.h -- one render of a parsed scene, as zbem makes it (the
** passes, then the palette), for the two fuzzers (fuzz_scene.c,
** gen_scene.c).  Test code (C99); every buffer is freed before it returns.
*/
#ifndef RENDER1_H
#define RENDER1_H

#include "scn.h"
#include "rnd.h"
#include "pal.h"
#include "plat.h"

/* Renders s with o and palettizes the picture; 1 if the render succeeded.
** cast: NULL, or a count the render's mirror pixels traced on the mesh
** (mir.h, quality mirtrace) are added to, so a run can say it tried them. */
static int render1(const scn_scene *s, const rnd_opts *o, unsigned long *cast)
{
  rnd_ctx r;
  char err[512];
  int ok;
  fx_clear();
  ok = rnd_render(&r, s, o, err, (int)sizeof err);
  if (ok && cast) *cast += r.st.mirror_cast;
  if (ok) {
    pal_input in;
    pal_image im;
    fx (*mc)[3] = plat_alloc((unsigned long)(s->nmats + 1) * sizeof *mc);
    int m, c;
    if (mc) {
      for (m = 0; m < s->nmats; m++)
        for (c = 0; c < 3; c++) mc[m][c] = s->mats[m].kd[c];
      in.w = o->w; in.h = o->h; in.rgb = r.rgb; in.mat = r.mat;
      in.matcol = (const fx (*)[3])mc; in.nmats = s->nmats;
      for (c = 0; c < 3; c++) in.bgcol[c] = s->bg[c];
      in.exposure = s->exposure; in.rad_log2 = s->rad_log2;
      if (pal_make(&in, o->q.palette, o->q.dither, &im)) pal_free(&im);
      plat_free(mc);
    }
  }
  rnd_free(&r);
  return ok;
}

#endif
