/*
** mem.c -- the memory budget's plan (see mem.h).
*/
#include "mem.h"
#include "plat.h"

#define MEM_CH_MASK (((zb_u32)1 << ZEM_CHUNK_LOG2) - 1)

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

/* Does any lookup read the entries of primitive p (zem_irradiance)? */
static int prim_read(const zem_map *z, int p)
{
  return p >= ZEM_PRIM_LIT || (z->prim_lit[p >> 3] >> (p & 7) & 1);
}

/* mark[t] = 1 for the texels t of face f that hold light (an entry of
** non-zero flux); returns whether one lies within ring texels of the
** face's edge. */
static int lit_texels(const zem_map *z, int f, int ring, unsigned char *mark)
{
  int i, j, n = z->n, edge = 0;
  for (j = 0; j < n; j++)
    for (i = 0; i < n; i++) {
      zb_u32 e;
      int lit = 0;
      for (e = z->head[f][(long)j * n + i]; e && !lit; e = zem_entry_at(z, e)->next) {
        const fx *fl = zem_flux(z, zem_entry_at(z, e));
        lit = fl && (fl[0] | fl[1] | fl[2]);
      }
      mark[(long)j * n + i] = (unsigned char)lit;
      if (lit && (i < ring || j < ring || i >= n - ring || j >= n - ring)) edge = 1;
    }
  return edge;
}

/* keep[t] = 1 for the texels of face f a lookup may read: within d
** texels (each way) of a lit one (mark, which it uses as scratch), or
** within band texels of the face's edge. */
static void keep_texels(const zem_map *z, int d, int band, unsigned char *mark,
                        unsigned char *keep)
{
  int i, j, n = z->n, a;
  for (j = 0; j < n; j++) {                    /* rows: run of d either side */
    unsigned char *row = keep + (long)j * n;
    const unsigned char *mr = mark + (long)j * n;
    /* a: the last lit texel at or before i; texel i - d is kept when
    ** it lies within d of it, i.e. a >= i - 2d */
    for (i = 0, a = -2 * d - 1; i < n + d; i++) {
      if (i < n && mr[i]) a = i;
      if (i - d >= 0) row[i - d] = (unsigned char)(a >= i - 2 * d);
    }
  }
  for (i = 0; i < n; i++)                      /* columns, into mark */
    for (j = 0, a = -2 * d - 1; j < n + d; j++) {
      if (j < n && keep[(long)j * n + i]) a = j;
      if (j - d >= 0 && j - d < n)
        mark[(long)(j - d) * n + i] = (unsigned char)(a >= j - 2 * d);
    }
  for (j = 0; j < n; j++)
    for (i = 0; i < n; i++)
      keep[(long)j * n + i] = (unsigned char)(mark[(long)j * n + i] ||
          i < band || j < band || i >= n - band || j >= n - band);
}

/* Entry e's index once the kept entries (bit set in bits; pre: kept
** entries before each 32-bit word) are packed in order. */
static const unsigned char pop8[256] = {
#define P2(n) n, n + 1, n + 1, n + 2
#define P4(n) P2(n), P2(n + 1), P2(n + 1), P2(n + 2)
#define P6(n) P4(n), P4(n + 1), P4(n + 1), P4(n + 2)
  P6(0), P6(1), P6(1), P6(2)
#undef P2
#undef P4
#undef P6
};
static zb_u32 pop32(zb_u32 w)
{
  return (zb_u32)pop8[w & 255] + pop8[w >> 8 & 255] + pop8[w >> 16 & 255] +
         pop8[w >> 24 & 255];
}
static zb_u32 kept_rank(const zb_u32 *bits, const zb_u32 *pre, zb_u32 e)
{
  return pre[e >> 5] + pop32(bits[e >> 5] & ((((zb_u32)1 << (e & 31)) - 1) & 0xFFFFFFFFUL));
}

/* Face f's lists, cut to the blocks in keep and the primitives a lookup
** reads; the entries left get their bit in bits. */
static void keep_lists(zem_map *z, const tess_mesh *m, int f,
                       const unsigned char *keep, zb_u32 *bits)
{
  long t, nn = (long)z->n * z->n;
  for (t = 0; t < nn; t++) {
    zb_u32 *link = &z->head[f][t], e;
    if (!keep[t]) { *link = 0; continue; }
    for (e = *link; e; e = zem_entry_at(z, e)->next)
      if (prim_read(z, m->tris[zem_entry_at(z, e)->tri].prim)) {
        *link = e;
        link = &zem_entry_at(z, e)->next;
        bits[e >> 5] |= (zb_u32)1 << (e & 31);
      }
    *link = 0;
  }
}

/* The faces' lists and the entry pool: heads and links renumbered to
** the kept entries packed in order, the chunks no longer used freed. */
static void pack_entries(zem_map *z, const zb_u32 *bits, zb_u32 *pre)
{
  zb_u32 w, e, c, nw = (z->nent + 31) >> 5, nk = 0;
  long t, nn = (long)z->n * z->n;
  int f;
  for (w = 0; w < nw; w++) {
    pre[w] = nk;
    nk += pop32(bits[w]);
  }
  for (f = 0; f < 6; f++)
    if (z->head[f])
      for (t = 0; t < nn; t++)
        if (z->head[f][t]) z->head[f][t] = kept_rank(bits, pre, z->head[f][t]);
  for (e = 1; e < z->nent; e++)
    if (bits[e >> 5] >> (e & 31) & 1) {
      zem_entry *en = zem_entry_at(z, e), *to = zem_entry_at(z, kept_rank(bits, pre, e));
      if (en->next) en->next = kept_rank(bits, pre, en->next);
      *to = *en;
    }
  z->nkept = nk - 1;                          /* entry 0 is always kept */
  for (c = (nk + MEM_CH_MASK) >> ZEM_CHUNK_LOG2; c < z->nchunk; c++) {
    plat_free(z->chunk[c]);
    z->chunk[c] = 0;
  }
  if (z->nchunk > (nk + MEM_CH_MASK) >> ZEM_CHUNK_LOG2) z->nchunk = (nk + MEM_CH_MASK) >> ZEM_CHUNK_LOG2;
}

int mem_compact(zem_map *z, const tess_mesh *m, int k)
{
  int f, edge = 0;
  zb_u32 nw = (z->nent + 31) >> 5, w, ne = z->nent;
  long nn = (long)z->n * z->n;
  zb_u32 *bits;
  unsigned char *mark, *keep;
  if (z->compact) return 1;
  plat_free(z->oc); z->oc = 0;
  if (!z->deposits || !z->nent) {
    /* no lookup reads this map (rnd.c gathers from maps with deposits) */
    int mask = z->facemask;
    zem_free(z);
    z->facemask = mask; z->nent = ne; z->nkept = 0; z->compact = 1;
    return 1;
  }
  if (k < 1) k = 1;                            /* as zem_irradiance reads */
  if (k > 8) k = 8;
  bits = (zb_u32 *)plat_alloc((unsigned long)nw * 2 * sizeof(zb_u32));
  mark = (unsigned char *)plat_alloc((unsigned long)nn * 2);
  if (!bits || !mark) { plat_free(bits); plat_free(mark); return 0; }
  keep = mark + nn;
  for (w = 0; w < nw; w++) bits[w] = 0;
  bits[0] = 1;                                 /* the null entry */
  /* a filter of 2k texels: its texels lie within 2k - 1 of each other;
  ** one that crosses an edge reads texels within 2k of it (either side) */
  for (f = 0; f < 6; f++)
    if (z->head[f] && lit_texels(z, f, 2 * k + 1, mark)) edge = 1;
  for (f = 0; f < 6; f++)
    if (z->head[f]) {
      lit_texels(z, f, 0, mark);
      keep_texels(z, 2 * k - 1, edge ? 2 * k + 1 : 0, mark, keep);
      keep_lists(z, m, f, keep, bits);
    }
  plat_free(mark);
  pack_entries(z, bits, bits + nw);
  plat_free(bits);
  z->compact = 1;
  return 1;
}
