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
** bound for maps that see nothing on some faces.
*/
#ifndef MEM_H
#define MEM_H

#include "rnd.h"

#define MEM_SAMPLES 4
#define MEM_SAMPLE_N 16

/* Entries a texel (16.16) of the sampled maps; 0 when there is none
** to sample (or out of memory: then the retry ladder decides). */
fx mem_density(const tess_mesh *m, const zem_map *maps);
/* Bytes the maps (maps[], m->nrefl, the planar ones not counted) hold
** at face size n, lean or not, at entry density d (mem_density). */
unsigned long mem_maps(const tess_mesh *m, const zem_map *maps, fx d, int n,
                       int lean);
/* After zem_finalize, for the lookups of filter radius k (zem_irradiance)
** only: drops every entry that no lookup reads (issue 16 item 3), and
** frees the memory that held them.  A lookup whose filter holds no lit
** entry of its primitive adds nothing, so what it reads does not matter;
** kept are the entries of primitives that hold light, in texels within
** 2k of a lit 8x8 block (texel units, rounded up to blocks), and, when
** light lies near a face's edge, in the band of 2k texels along every
** edge (filters cross the seams).  Every list keeps all the entries of a
** primitive or none, so the lookups find what they found before: images
** are bit-identical.  A map without deposits keeps nothing.  No trace or
** build after it (the lists no longer hold the scene).  0 on out of
** memory (the map is left as it was). */
int mem_compact(zem_map *z, const tess_mesh *m, int k);
/* Level k of the retry ladder (rnd_render): t from o; 0 when level k is
** no coarser than level k - 1. */
int mem_coarser(rnd_opts *t, const rnd_opts *o, int k);

#endif
