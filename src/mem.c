/*
** mem.c -- the memory budget's plan (see mem.h).
*/
#include "mem.h"
#include "plat.h"

fx mem_density(const tess_mesh *m, const zem_map *maps)
{
  int i, j = 0, nm = 0, step;
  unsigned long ent = 0, tex = 0;
  for (i = 0; i < m->nrefl; i++) if (!maps[i].planar) nm++;
  if (!nm) return 0;
  step = nm > MEM_SAMPLES ? nm / MEM_SAMPLES : 1;
  for (i = 0; i < m->nrefl; i++) {
    zem_map z;
    if (maps[i].planar || j++ % step || (j - 1) / step >= MEM_SAMPLES) continue;
    zem_init(&z, m, i, MEM_SAMPLE_N);
    z.lean = 1;
    if (!zem_build(&z, m, 63)) { zem_free(&z); return 0; }
    ent += z.nent - 1;
    tex += z.texels;
    zem_free(&z);
  }
  if (!tex) return 0;
  /* ent / tex as 16.16 (ent < 2^32 / 2^16 per texel for any scene here) */
  while (ent >= 0x8000UL) { ent >>= 1; tex >>= 1; }
  return tex ? (fx)((ent << 16) / tex) : 0;
}

unsigned long mem_maps(const tess_mesh *m, const zem_map *maps, fx d, int n,
                       int lean)
{
  unsigned long tex = 6UL * (unsigned long)n * (unsigned long)n, per, tot = 0;
  unsigned long nb = (unsigned long)ZEM_NBLK(n);
  int i;
  per = tex * sizeof(zb_u32)                               /* heads      */
      + (unsigned long)fx_floor(d) * tex * sizeof(zem_entry) /* entries  */
      + ((tex >> 4) * ((unsigned long)(d & 0xFFFF) >> 8) >> 4) * sizeof(zem_entry)
      + 6 * nb * nb * 2 * sizeof(zb_i32)                   /* bmax       */
      + ((1UL << ZEM_CHUNK_LOG2) / 2) * sizeof(zem_entry)  /* last chunk */
      + (1UL << ZEM_CHUNK_LOG2) * 3 * sizeof(fx)            /* flux chunk */
      + 64 * sizeof(void *);                               /* tables     */
  if (!lean)
    per += (unsigned long)m->nverts * sizeof(zb_u32) + (unsigned long)m->ntris / 8 + 1;
  for (i = 0; i < m->nrefl; i++)
    if (!maps[i].planar) tot += per;
  return tot;
}

/* Level k of the budget's ladder: 1, lean maps (made again or asked
** again where they would be kept: time, not quality); from 2 on also
** environment maps of half the face size a step (at least 4 texels),
** from 4 on shadow buffers of half the size a step (at least 32), and
** from 7 on curved primitives of half the segments a step (at least 8):
** the maps hold most of a render's memory, the mesh the rest.  0 when
** level k is no coarser than level k - 1. */
int mem_coarser(rnd_opts *t, const rnd_opts *o, int k)
{
  /* shadow 0 (sized from the image) counts as its smallest choice when
  ** halved */
  int sb = o->q.shadow > 0 ? o->q.shadow : ZB_SHADOW_AUTO_MIN;
  int z = o->q.zem >> (k - 1), sh = k > 3 ? sb >> (k - 3) : o->q.shadow;
  /* tess 0 (adaptive, tess.h) counts as 32 segments when halved */
  int sg = o->q.tess > 0 ? o->q.tess : 32, ts = k > 6 ? sg >> (k - 6) : o->q.tess;
  int z0 = o->q.zem < 4 ? o->q.zem : 4, s0 = sb < 32 ? sb : 32;
  int t0 = sg < 8 ? sg : 8;
  if (z < z0) z = z0;
  if (k > 3 && sh < s0) sh = s0;
  if (k > 6 && ts < t0) ts = t0;
  if (z == t->q.zem && sh == t->q.shadow && ts == t->q.tess && t->lean) return 0;
  t->lean = 1;
  t->q.zem = z;
  t->q.shadow = sh;
  t->q.tess = ts;
  return 1;
}
