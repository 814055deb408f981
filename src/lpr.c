/*
** lpr.c -- the light pass's record of a mirror's spans (see lpr.h).
*/
#include <string.h>
#include "lpr.h"
#include "cube.h"
#include "plat.h"

void lpr_init(lpr *r, const scn_scene *s, const tess_mesh *m, int on)
{
  r->s = s; r->m = m; r->on = on;
  r->face = r->refl = r->last = -1;
  r->whole = 0;
  r->tri = 0; r->ntri = r->captri = 0;
  r->span = 0; r->nspan = r->capspan = 0;
}

void lpr_drop(lpr *r)
{
  plat_free(r->tri); plat_free(r->span);
  r->tri = 0; r->span = 0;
  r->ntri = r->captri = r->nspan = r->capspan = 0;
  r->face = -1; r->whole = 0;
}

/* *t (n items of size bytes, room for *cap) with room for one more:
** made (first items) or doubled, up to max; 0 when it cannot be. */
static int lpr_room(void **t, long n, long *cap, long first, long max,
                    unsigned long size)
{
  void *u;
  long nc = *cap ? 2 * *cap : first;
  if (n < *cap) return 1;
  if (nc > max) return 0;
  u = plat_alloc((unsigned long)nc * size);
  if (!u) return 0;
  if (n) memcpy(u, *t, (size_t)n * size);
  plat_free(*t);
  *t = u;
  *cap = nc;
  return 1;
}

/* The depth span of the shadow face (shd_span, ctx the record's dc), and
** the span kept when its triangle is one of the recorded mirror's. */
static void lpr_span(const rast_poly *p, int y, int x0, int x1)
{
  lpr *r = (lpr *)p->ctx;
  const tess_tri *tr;
  void *t;
  shd_span(p, y, x0, x1);
  if (!r->whole) return;
  tr = &r->m->tris[p->tri];
  if (tr->refl != r->refl || r->s->mats[tr->mat].ks <= 0) return;
  if (p->tri != r->last) {                   /* its first span: a new triangle */
    t = r->tri;
    if (!lpr_room(&t, r->ntri, &r->captri, LPR_POLYS / 16, LPR_POLYS, sizeof(lpr_tri))) {
      r->whole = 0;
      return;
    }
    r->tri = (lpr_tri *)t;
    r->tri[r->ntri].p = *p;
    r->tri[r->ntri].s0 = r->tri[r->ntri].s1 = r->nspan;
    r->ntri++;
    r->last = p->tri;
  }
  t = r->span;
  if (!lpr_room(&t, r->nspan, &r->capspan, LPR_SPANS / 16, LPR_SPANS,
                3 * sizeof(unsigned short))) {
    r->whole = 0;
    return;
  }
  r->span = (unsigned short *)t;
  r->span[3 * r->nspan] = (unsigned short)y;
  r->span[3 * r->nspan + 1] = (unsigned short)x0;
  r->span[3 * r->nspan + 2] = (unsigned short)x1;
  r->tri[r->ntri - 1].s1 = ++r->nspan;
}

int lpr_face(lpr *r, shd_cube *sc, int f, int refl)
{
  if (sc->depth[f]) return 1;
  lpr_drop(r);            /* an older record (a hidden reflector's) goes first */
  if (sc->oom) return 0;
  if (!sc->oc && !(sc->oc = cube_oc(sc->face, sc->m))) { sc->oom = 1; return 0; }
  if (!shd_face_alloc(sc, f, &r->dc)) return 0;
  /* the light pass's mesh, or nothing */
  r->whole = r->on && sc->m == r->m && refl >= 0;
  r->face = f; r->refl = refl; r->last = -1;
  cube_scan(&sc->face[f], sc->oc, f, sc->m, 0, 0, lpr_span, r, 0);
  sc->written += r->dc.w;
  if (!r->whole) lpr_drop(r);
  return 1;
}

int lpr_whole(const lpr *r, int f, int refl)
{
  return r->whole && r->face == f && r->refl == refl;
}

int lpr_replay(const lpr *r, int f, int refl, rast_span_fn fn, void *ctx,
               const int *stop)
{
  long k, s;
  if (!lpr_whole(r, f, refl)) return 0;
  for (k = 0; k < r->ntri && !*stop; k++) {
    rast_poly p = r->tri[k].p;
    p.ctx = ctx;
    for (s = r->tri[k].s0; s < r->tri[k].s1; s++)
      fn(&p, r->span[3 * s], r->span[3 * s + 1], r->span[3 * s + 2]);
  }
  return 1;
}
