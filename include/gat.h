/*
** gat.h -- which maps a lookup of reflected light asks (gat_*): issue 16
** item 4, the cost of gathering grows with the maps that can give light.
**
** After the light passes a map holds light on few surfaces (zem.h
** prim_lit, by TESS_SURF, a primitive's index: a lookup on any other
** surface adds nothing and returns at once).  The index lists, for every
** surface p below ZEM_PRIM_LIT, the maps (ascending) that hold light on
** p; the surfaces beyond share one list, every map with deposits.  A
** point of surface p asks only the maps of p's list: the same maps in the same order as a loop over every
** map that skips those without deposits, less those whose lookup would
** return nothing, so the light gathered is the same to the bit.
*/
#ifndef GAT_H
#define GAT_H

#include "zem.h"

typedef struct gat_index {
  int nb;          /* lists: min(nprims, ZEM_PRIM_LIT) + 1, 0: no index */
  int *start;      /* nb + 1 starts into map                           */
  int *map;        /* map indices                                      */
} gat_index;

/* Builds the index of the nrefl finalized maps of a scene of nprims
** primitives.  0 when out of memory (g is then empty: gat_maps gives
** NULL, and the caller asks every map). */
int gat_build(gat_index *g, const zem_map *maps, int nrefl, int nprims);
void gat_free(gat_index *g);
/* The maps to ask for surface p (TESS_SURF): *n of them; NULL when g
** is empty. */
const int *gat_maps(const gat_index *g, int p, int *n);

#endif
