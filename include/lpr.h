/*
** lpr.h -- the light pass's record of the mirror spans (lpr_*).  A
** shadow face built for the light pass (lpr_face) rasterises every
** triangle into the face once; the spans of the mirror triangles (of
** reflectors that are not planar, ks > 0) are kept there, so that the
** adaptive light pass replays them (lpr_replay) instead of rasterising
** each mirror into the same face again (the face is built when it was
** before: at the mirror scan's first span that needs it, which then
** starts again from the record, or when hidden() looks): the same view and the same
** triangles in mesh order give the same spans in the same order, so
** images are bit-identical.  Room grows as the spans come, to at most
** LPR_SPANS spans of LPR_POLYS triangles (about 420 KB); a reflector whose
** spans do not all fit is not replayed (the light pass rasterises it,
** as it does on faces built before, or when there is no room at all).
*/
#ifndef LPR_H
#define LPR_H

#include "shd.h"
#include "zem.h"
#include "scn.h"

#define LPR_SPANS 32768               /* at most (grown as needed, doubling) */
#define LPR_POLYS 4096

typedef struct lpr_tri {
  rast_poly p;               /* as rast_tri gave it (ctx: replaced)     */
  long s0, s1;               /* its spans                               */
  int next;                  /* the reflector's next triangle, -1: none */
} lpr_tri;

typedef struct lpr {
  shd_depth dc;              /* first: the depth span reads ctx as this */
  const scn_scene *s;
  const tess_mesh *m;
  const zem_map *maps;
  int face;                  /* the face recorded, -1: none             */
  int last;                  /* triangle of the last span kept, -1      */
  int *head, *tail;          /* per reflector: its triangles, -1: none  */
  unsigned char *full;       /* per reflector: a span did not fit       */
  lpr_tri *tri;              /* NULL: no room, nothing is recorded      */
  int ntri, captri;
  unsigned short *span;      /* y, x0, x1 a span                        */
  long nspan, capspan;
} lpr;

/* Room for the record when on (none when out of memory, or off: then
** nothing is recorded, and lpr_face is shd_face). */
void lpr_init(lpr *r, const scn_scene *s, const tess_mesh *m, const zem_map *maps,
              int on);
void lpr_free(lpr *r);
/* Face f of sc built as shd_face builds it (nothing when it is built
** already), its mirror spans recorded.  0 on out of memory (sc->oom). */
int lpr_face(lpr *r, shd_cube *sc, int f);
/* Is every span of reflector refl on face f recorded? */
int lpr_whole(const lpr *r, int f, int refl);
/* The recorded spans of reflector refl on face f given to fn (ctx in
** each poly), triangle by triangle in mesh order, until *stop: 1; 0
** when there is no whole record of it (rasterise it). */
int lpr_replay(const lpr *r, int f, int refl, rast_span_fn fn, void *ctx,
               const int *stop);

#endif
