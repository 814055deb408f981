/*
** lpr.h -- the light pass's record of a mirror's spans (lpr_*).  When
** the adaptive light pass builds a shadow face for reflector refl (where
** it did before: hidden() looking, or lp_mark at the first span of the
** mirror's scan that needs it), the face's scan keeps the spans of refl's
** mirror triangles (ks > 0), and the light pass takes them (lpr_replay),
** starting its scan again if it had begun, instead of rasterising the
** mirror into the same face again: the same view and the same triangles
** in mesh order give the same spans in the same order, and the spans
** before changed nothing, so images are bit-identical.  The record
** lives only until that scan ends (lpr_drop), and nothing else is
** allocated while it does (lp_box drops it first; hidden() records only
** when the box has room already), so that it cannot change what fits a
** budget; it grows as the spans
** come, to at most LPR_SPANS spans of LPR_POLYS triangles; when it
** cannot (no room, or the budget refuses it), the light pass rasterises
** as before.
*/
#ifndef LPR_H
#define LPR_H

#include "shd.h"
#include "scn.h"

#define LPR_SPANS 32768
#define LPR_POLYS 4096

typedef struct lpr_tri {
  rast_poly p;               /* as rast_tri gave it (ctx: replaced)     */
  long s0, s1;               /* its spans                               */
} lpr_tri;

typedef struct lpr {
  shd_depth dc;              /* first: the depth span reads ctx as this */
  const scn_scene *s;
  const tess_mesh *m;
  int on;                    /* record at all (the adaptive pass)       */
  int face, refl;            /* what is recorded, face -1: nothing      */
  int whole;                 /* every span of it is                     */
  int last;                  /* triangle of the last span kept, -1      */
  lpr_tri *tri;
  long ntri, captri;
  unsigned short *span;      /* y, x0, x1 a span                        */
  long nspan, capspan;
} lpr;

void lpr_init(lpr *r, const scn_scene *s, const tess_mesh *m, int on);
/* Face f of sc built as shd_face builds it (nothing when it is built
** already), the spans of reflector refl's mirror triangles recorded
** (when on and refl >= 0).  0 on out of memory for the face (sc->oom). */
int lpr_face(lpr *r, shd_cube *sc, int f, int refl);
/* Is every span of reflector refl on face f recorded? */
int lpr_whole(const lpr *r, int f, int refl);
/* The record given to fn (ctx in each poly), triangle by triangle in
** mesh order, until *stop.  0 when it is not whole (lpr_whole). */
int lpr_replay(const lpr *r, int f, int refl, rast_span_fn fn, void *ctx,
               const int *stop);
/* The record freed (nothing recorded). */
void lpr_drop(lpr *r);

#endif
