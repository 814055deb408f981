/*
** lpr.c -- the light pass's record of the mirror spans (see lpr.h).
*/
#include "lpr.h"
#include "cube.h"
#include "plat.h"

void lpr_init(lpr *r, const scn_scene *s, const tess_mesh *m, const zem_map *maps,
              int on)
{
  unsigned long nr = (unsigned long)m->nrefl + 1;
  r->s = s; r->m = m; r->maps = maps;
  r->face = r->last = -1;
  r->ntri = 0; r->nspan = 0;
  r->head = r->tail = 0; r->full = 0; r->tri = 0; r->span = 0;
  if (!on) return;
  r->head = (int *)plat_alloc(nr * sizeof(int));
  r->tail = (int *)plat_alloc(nr * sizeof(int));
  r->full = (unsigned char *)plat_alloc(nr);
  r->captri = LPR_POLYS / 16; r->capspan = LPR_SPANS / 16;
  r->tri = (lpr_tri *)plat_alloc((unsigned long)r->captri * sizeof(lpr_tri));
  r->span = (unsigned short *)plat_alloc((unsigned long)r->capspan * 3 * sizeof(unsigned short));
  if (!r->head || !r->tail || !r->full || !r->tri || !r->span) {
    lpr_free(r);
    r->tri = 0;
  }
}

void lpr_free(lpr *r)
{
  plat_free(r->head); plat_free(r->tail); plat_free(r->full);
  plat_free(r->tri); plat_free(r->span);
  r->head = r->tail = 0; r->full = 0; r->tri = 0; r->span = 0;
  r->face = -1;
}

/* *t (n items of size bytes, room for *cap) with room for one more:
** doubled up to max; 0 when it cannot grow (it stays as it was). */
static int lpr_room(void **t, long n, long *cap, long max, unsigned long size)
{
  unsigned char *u;
  const unsigned char *o = (const unsigned char *)*t;
  unsigned long k;
  if (n < *cap) return 1;
  if (2 * *cap > max) return 0;
  u = (unsigned char *)plat_alloc(2 * (unsigned long)*cap * size);
  if (!u) return 0;
  for (k = 0; k < (unsigned long)n * size; k++) u[k] = o[k];
  plat_free(*t);
  *t = u;
  *cap *= 2;
  return 1;
}

/* The depth span of the shadow face (shd_span, ctx the record's dc), and
** the span kept when its triangle is a mirror's the light pass scans. */
static void lpr_span(const rast_poly *p, int y, int x0, int x1)
{
  lpr *r = (lpr *)p->ctx;
  const tess_tri *tr;
  int g;
  shd_span(p, y, x0, x1);
  if (r->face < 0) return;
  tr = &r->m->tris[p->tri];
  g = tr->refl;
  if (g < 0 || r->maps[g].planar || r->s->mats[tr->mat].ks <= 0 || r->full[g]) return;
  if (p->tri != r->last) {                   /* its first span: a new triangle */
    lpr_tri *n;
    long cap = r->captri;
    void *t = r->tri;
    if (!lpr_room(&t, r->ntri, &cap, LPR_POLYS, sizeof(lpr_tri))) { r->full[g] = 1; return; }
    r->tri = (lpr_tri *)t; r->captri = (int)cap;
    n = &r->tri[r->ntri];
    n->p = *p;
    n->s0 = n->s1 = r->nspan;
    n->next = -1;
    if (r->tail[g] >= 0) r->tri[r->tail[g]].next = r->ntri;
    else r->head[g] = r->ntri;
    r->tail[g] = r->ntri++;
    r->last = p->tri;
  }
  {
    void *t = r->span;
    if (!lpr_room(&t, r->nspan, &r->capspan, LPR_SPANS, 3 * sizeof(unsigned short))) {
      r->full[g] = 1;
      return;
    }
    r->span = (unsigned short *)t;
  }
  r->span[3 * r->nspan] = (unsigned short)y;
  r->span[3 * r->nspan + 1] = (unsigned short)x0;
  r->span[3 * r->nspan + 2] = (unsigned short)x1;
  r->tri[r->ntri - 1].s1 = ++r->nspan;
}

int lpr_face(lpr *r, shd_cube *sc, int f)
{
  int g;
  if (sc->depth[f]) return 1;
  if (sc->oom) return 0;
  if (!sc->oc && !(sc->oc = cube_oc(sc->face, sc->m))) { sc->oom = 1; return 0; }
  if (!shd_face_alloc(sc, f, &r->dc)) return 0;
  r->face = r->tri && sc->m == r->m ? f : -1;   /* the light pass's mesh */
  r->last = -1;
  r->ntri = 0; r->nspan = 0;
  if (r->face >= 0)
    for (g = 0; g < r->m->nrefl; g++) { r->head[g] = r->tail[g] = -1; r->full[g] = 0; }
  cube_scan(&sc->face[f], sc->oc, f, sc->m, 0, 0, lpr_span, r, 0);
  sc->written += r->dc.w;
  return 1;
}

int lpr_whole(const lpr *r, int f, int refl)
{
  return r->tri && r->face == f && !r->full[refl];
}

int lpr_replay(const lpr *r, int f, int refl, rast_span_fn fn, void *ctx,
               const int *stop)
{
  int k;
  long s;
  if (!lpr_whole(r, f, refl)) return 0;
  for (k = r->head[refl]; k >= 0 && !*stop; k = r->tri[k].next) {
    rast_poly p = r->tri[k].p;
    p.ctx = ctx;
    for (s = r->tri[k].s0; s < r->tri[k].s1; s++)
      fn(&p, r->span[3 * s], r->span[3 * s + 1], r->span[3 * s + 2]);
  }
  return 1;
}
