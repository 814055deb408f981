/*
** gat.c -- which maps a lookup of reflected light asks (gat.h).
*/
#include "gat.h"
#include "plat.h"

/* Does map z give light to surface b's list (b = nb - 1: the surfaces
** beyond ZEM_PRIM_LIT, for which every map with deposits is
** asked)? */
static int gives(const zem_map *z, int b, int nb)
{
  if (!z->deposits) return 0;
  if (b == nb - 1) return 1;
  return (z->prim_lit[b >> 3] >> (b & 7)) & 1;
}

int gat_build(gat_index *g, const zem_map *maps, int nrefl, int nprims)
{
  int nb = (nprims < ZEM_PRIM_LIT ? nprims : ZEM_PRIM_LIT) + 1, b, i;
  long n = 0;
  g->nb = 0; g->start = 0; g->map = 0;
  for (i = 0; i < nrefl; i++)
    if (maps[i].deposits)
      for (b = 0; b < nb; b++) n += gives(&maps[i], b, nb);
  g->start = (int *)plat_alloc((unsigned long)(nb + 1) * sizeof(int));
  g->map = (int *)plat_alloc((unsigned long)(n + 1) * sizeof(int));
  if (!g->start || !g->map) { gat_free(g); return 0; }
  n = 0;
  for (b = 0; b < nb; b++) {
    g->start[b] = (int)n;
    for (i = 0; i < nrefl; i++)
      if (gives(&maps[i], b, nb)) g->map[n++] = i;
  }
  g->start[nb] = (int)n;
  g->nb = nb;
  return 1;
}

void gat_free(gat_index *g)
{
  plat_free(g->start); plat_free(g->map);
  g->start = 0; g->map = 0; g->nb = 0;
}

const int *gat_maps(const gat_index *g, int p, int *n)
{
  int b;
  if (!g->nb) { *n = 0; return 0; }
  b = p >= 0 && p < g->nb - 1 ? p : g->nb - 1;
  *n = g->start[b + 1] - g->start[b];
  return g->map + g->start[b];
}
