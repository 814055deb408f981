/*
** mem.c -- the memory budget's plan (see mem.h).
*/
#include "mem.h"
#include "cube.h"
#include "rcv.h"
#include "plat.h"

#define MEM_CH_MASK (((zb_u32)1 << ZEM_CHUNK_LOG2) - 1)

/* Entries a texel (16.16) of the sampled maps (mem.h); 0 when there is
** none to sample, or out of memory (then the retry ladder decides). */
static fx mem_density(const tess_mesh *m, const zem_map *maps)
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
    z.lean = 0;                   /* its cull bits: zem_away() once a triangle */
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

/* Bytes the maps that are not planar hold at face size n, lean or not,
** at entry density d. */
static unsigned long mem_maps(const tess_mesh *m, const zem_map *maps, fx d,
                              int n, int lean)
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
    per += (unsigned long)m->ntris / 8 + 1;                 /* cull bits */
  for (i = 0; i < m->nrefl; i++)
    if (!maps[i].planar) tot += per;
  return tot;
}

/* Level k's face sizes and segments (mem_coarser), unclamped. */
static void mem_level(const rnd_opts *o, int k, int v[3])
{
  /* shadow 0 (sized from the image) counts as its smallest choice when
  ** halved; tess 0 (adaptive, tess.h) as 32 segments */
  int sb = o->q.shadow > 0 ? o->q.shadow : ZB_SHADOW_AUTO_MIN;
  int sg = o->q.tess > 0 ? o->q.tess : 32;
  int z0 = o->q.zem < 4 ? o->q.zem : 4, s0 = sb < 32 ? sb : 32;
  int t0 = sg < 8 ? sg : 8;
  v[0] = o->q.zem >> (k - 1);
  v[1] = k > 3 ? sb >> (k - 3) : o->q.shadow;
  v[2] = k > 6 ? sg >> (k - 6) : o->q.tess;
  if (v[0] < z0) v[0] = z0;
  if (k > 3 && v[1] < s0) v[1] = s0;
  if (k > 6 && v[2] < t0) v[2] = t0;
}

/* a, but no finer than b (given sizes: 0, sized automatically, is the
** finer one's place only when b is 0 too) */
static int no_finer(int a, int b)
{
  return b > 0 && (a <= 0 || a > b) ? b : a;
}

/* Level k of the budget's ladder: 1, lean maps (made again or asked
** again where they would be kept: time, not quality); from 2 on also
** environment maps of half the face size a step (at least 4 texels),
** from 4 on shadow buffers of half the size a step (at least 32), and
** from 7 on curved primitives of half the segments a step (at least 8):
** the maps hold most of a render's memory, the mesh the rest.  Each
** size no finer than the attempt that did not fit used (u: the plan
** may have chosen smaller ones).  0 when level k is no coarser than
** level k - 1: the ladder's end. */
int mem_coarser(rnd_opts *t, const rnd_opts *o, const rnd_opts *u, int k)
{
  int v[3], w[3];
  mem_level(o, k, v);
  if (k > 1) {
    mem_level(o, k - 1, w);
    if (v[0] == w[0] && v[1] == w[1] && v[2] == w[2]) return 0;
  }
  t->lean = 1;
  t->q.zem = v[0] < u->q.zem ? v[0] : u->q.zem;
  t->q.shadow = no_finer(v[1], u->q.shadow);
  t->q.tess = no_finer(v[2], u->q.tess);
  return 1;
}

/* Does any lookup read the entries of surface p (TESS_SURF, as
** zem_irradiance asks)? */
static int prim_read(const zem_map *z, int p)
{
  return p >= ZEM_PRIM_LIT || (z->prim_lit[p >> 3] >> (p & 7) & 1);
}

/* Does texel t of face f hold light (an entry of non-zero flux)? */
static int lit_texel(const zem_map *z, int f, long t)
{
  zb_u32 e;
  for (e = z->head[f][t]; e; e = zem_entry_at(z, e)->next) {
    const fx *fl = zem_flux(z, zem_entry_at(z, e));
    if (fl && (fl[0] | fl[1] | fl[2])) return 1;
  }
  return 0;
}

/* keep[t] != 0 for the texels of face f a lookup may read: within d
** texels (each way) of a lit one (2: lit), or within band texels of the
** face's edge. */
static void keep_texels(const zem_map *z, int f, int d, int band,
                        unsigned char *keep)
{
  int i, j, n = z->n, a;
  long t;
  /* rows: texel x is kept when the last lit one at or before x + d lies
  ** at or after x - d; then the columns the same way, on bit 1 */
  for (j = 0, t = 0; j < n; j++, t += n)
    for (i = 0, a = -4 * n; i < n + d; i++) {
      if (i < n && lit_texel(z, f, t + i)) a = i;
      if (i >= d) keep[t + i - d] = (unsigned char)(a >= i - 2 * d);
    }
  for (i = 0; i < n; i++)
    for (j = 0, a = -4 * n; j < n + d; j++) {
      if (j < n && (keep[(long)j * n + i] & 1)) a = j;
      if (j >= d) keep[(long)(j - d) * n + i] |= (unsigned char)((a >= j - 2 * d) << 1);
    }
  for (j = 0, t = 0; j < n; j++)
    for (i = 0; i < n; i++, t++)
      keep[t] = (unsigned char)((keep[t] >> 1) | (j < band) | (j >= n - band) |
                                (i < band) | (i >= n - band));
}

/* The kept entries' new pool: nchunk chunks, n entries (0: the null one). */
typedef struct mem_pool { zem_entry **chunk; zb_u32 n, nchunk; } mem_pool;

/* Face f's lists, cut to the texels in keep and to the primitives a
** lookup reads, copied into p in list order and relinked there.  0 on out
** of memory. */
static int keep_lists(zem_map *z, const tess_mesh *m, int f,
                      const unsigned char *keep, mem_pool *p)
{
  long t, nn = (long)z->n * z->n;
  for (t = 0; t < nn; t++) {
    zb_u32 *link = &z->head[f][t], e;
    if (!keep[t]) { *link = 0; continue; }
    for (e = *link; e; e = zem_entry_at(z, e)->next) {
      zb_u32 c = p->n >> ZEM_CHUNK_LOG2;
      zem_entry *ne;
      if (!prim_read(z, TESS_SURF(m, &m->tris[zem_entry_at(z, e)->tri]))) continue;
      if (c >= p->nchunk) {
        p->chunk[c] = (zem_entry *)plat_alloc((MEM_CH_MASK + 1) * sizeof(zem_entry));
        if (!p->chunk[c]) return 0;
        p->nchunk = c + 1;
      }
      ne = &p->chunk[c][p->n & MEM_CH_MASK];
      *ne = *zem_entry_at(z, e);
      *link = p->n++;
      link = &ne->next;
    }
    *link = 0;
  }
  return 1;
}

/* Map z's entries that no lookup of filter radius k reads, dropped and
** freed (mem_finish).  0 on out of memory (the map as it was). */
static int mem_compact(zem_map *z, const tess_mesh *m, int k)
{
  int f, ok = 1;
  zb_u32 c;
  mem_pool p;
  unsigned char *keep;
  if (z->compact) return 1;
  if (k < 1) k = 1;                            /* as zem_irradiance reads */
  if (k > 8) k = 8;
  /* the new pool holds at most the chunks of the old: one map's at a
  ** time, while no shadow buffer is held */
  p.chunk = (zem_entry **)plat_alloc(((unsigned long)z->nchunk + 1) * sizeof(zem_entry *));
  keep = (unsigned char *)plat_alloc((unsigned long)z->n * z->n);
  p.n = 1; p.nchunk = 0;
  if (p.chunk) p.chunk[0] = (zem_entry *)plat_alloc((MEM_CH_MASK + 1) * sizeof(zem_entry));
  if (p.chunk && p.chunk[0]) p.nchunk = 1;     /* freed with the map, whatever */
  if (!p.chunk || !keep || !p.chunk[0]) ok = 0;
  else {
    p.chunk[0][0].q = 0; p.chunk[0][0].tri = 0;
    p.chunk[0][0].next = p.chunk[0][0].lit = 0;
    /* a filter of 2k texels: its texels lie within 2k - 1 of each other;
    ** one that crosses an edge reads texels within 2k of it (either side;
    ** the band is kept whenever the map holds light: light near some edge
    ** is the rule) */
    for (f = 0; f < 6 && ok; f++)
      if (z->head[f]) {
        keep_texels(z, f, 2 * k - 1, z->deposits ? 2 * k + 1 : 0, keep);
        ok = keep_lists(z, m, f, keep, &p);
      }
  }
  plat_free(keep);
  /* the old pool goes, the new one (or, out of memory, nothing) stays */
  for (c = 0; c < z->nchunk; c++) plat_free(z->chunk[c]);
  plat_free(z->chunk);
  z->capchunk = p.chunk ? z->nchunk + 1 : 0;
  z->chunk = p.chunk; z->nchunk = p.nchunk;
  z->nkept = p.n - 1;
  if (!ok || !z->nkept)     /* no lookup finds anything: no faces either */
    for (f = 0; f < 6; f++) {
      plat_free(z->head[f]); z->head[f] = 0;
      plat_free(z->bmax[f]); z->bmax[f] = 0;
    }
  z->compact = 1;
  return ok;
}

/* At most how many entries a texel of any map that is not planar holds:
** a triangle enters a texel's list once at most, and a map leaves its own
** reflector out, so the mesh's triangles but the fewest of a reflector's
** own (its runs, cube_groups); no runs: all of them. */
static unsigned long mem_depth_max(const tess_mesh *m, const zem_map *maps)
{
  unsigned long own, least = 0;
  int i, k, first = 1;
  if (!m->rgrp) return (unsigned long)m->ntris;
  for (i = 0; i < m->nrefl; i++) {
    if (maps[i].planar) continue;
    for (own = 0, k = m->rgrp[i]; k < m->rgrp[i + 1]; k++)
      own += (unsigned long)(m->grp[m->rgrp[k]].t1 - m->grp[m->rgrp[k]].t0);
    if (first || own < least) least = own;
    first = 0;
  }
  return (unsigned long)m->ntris - least;
}

/* Do nm maps at face size n (lean or not), at depth D entries a texel
** (mem_depth_max), surely fit the budget -- est(D') <= mem as mem_plan
** computes it, and so at the sampled density too (mem_maps grows with
** it)?  D' = D + D/8 + 1 bounds what mem_density can return for depth D
** (its halving of ent and tex gains at most a factor 1/(1 - D/2^14));
** *est: that estimate.  0: maybe not (sample), also where the sums
** could exceed 2^31. */
static int mem_fits_surely(const rnd_ctx *r, unsigned long fixed, int nm,
                           int n, int lean, unsigned long *est)
{
  unsigned long D = mem_depth_max(&r->mesh, r->maps), db = D + D / 8 + 1;
  unsigned long tex = 6UL * (unsigned long)n * (unsigned long)n, lim, nb, c;
  const unsigned long cap = 0x7FFFFFFFUL;
  if (D > 1024 || fixed > cap) return 0;
  nb = (unsigned long)ZEM_NBLK(n);
  c = 6 * nb * nb * 2 * sizeof(zb_i32) + (1UL << ZEM_CHUNK_LOG2) * (sizeof(zem_entry) +
      3 * sizeof(fx)) + 64 * sizeof(void *) + (unsigned long)r->mesh.ntris / 8 + 1;
  lim = cap / (unsigned long)nm;        /* each map's bytes (mem_maps) < lim */
  if (c >= lim || tex > (lim - c) / (db * sizeof(zem_entry) + sizeof(zb_u32) + 1))
    return 0;
  *est = fixed + mem_maps(&r->mesh, r->maps, (fx)(db << 16), n, lean);
  *est -= *est / 4;
  return *est <= r->o.mem;
}

/* The end of the batch that starts at reflector k0 (mem.h): forced, the
** r->o.batch maps that are not planar; else as many as the estimate of a
** whole map (r->bt_map) puts beside what is held now and what the light
** passes add (r->bt_more, r->bt_mir, with the plan's quarter off; the
** maps whole), within 1 / MEM_BATCH_FIT of the budget, at least
** 1 / MEM_BATCH_MAX of them; every one when there is no estimate, or
** when the first batch finds no room for that many and the plan's
** estimate fitted the budget.  The planar maps after the last go with
** it. */
int mem_batch_end(rnd_ctx *r, int k0)
{
  int k = k0, c = 0, want = r->mesh.nrefl, nm = 0, i;
  unsigned long held, map = r->bt_map, room;
  if (r->o.batch > 0) want = r->o.batch;
  else if (r->bt_map) {
    room = r->o.mem / MEM_BATCH_FIT;
    held = plat_inuse() + (r->mir ? 0 : r->bt_mir) + r->bt_more - r->bt_more / 4;
    room = room > held ? (room - held) / map : 0;
    /* at least 1 / MEM_BATCH_MAX of the maps: each batch makes every
    ** shadow buffer again, and a tail of batches of one map each cost
    ** balls_s3's i386 build 28 times the instructions (809 batches) */
    for (i = 0; i < r->mesh.nrefl; i++) nm += !r->maps[i].planar;
    nm = (nm + MEM_BATCH_MAX - 1) / MEM_BATCH_MAX;
    /* not that room before the first batch: the peak lies above the
    ** batches' share whatever they are, and batches would only make the
    ** shadow buffers again; one, when the plan fitted it in the budget
    ** (balls_s3: 8 batches on the i386 build, its peak 13.6 MB either
    ** way, +2.0 G instructions; 1 on x86-64, whose larger mesh left not
    ** a map's room) */
    if (!r->st.batches && room < (unsigned long)nm && r->st.est_bytes <= r->o.mem)
      r->bt_map = 0;
    if (room < (unsigned long)nm) room = (unsigned long)nm;
    if (r->bt_map) want = room < 1 ? 1 : room < (unsigned long)want ? (int)room : want;
  }
  for (; k < r->mesh.nrefl && c < want; k++) c += !r->maps[k].planar;
  while (k < r->mesh.nrefl && r->maps[k].planar) k++;   /* no batch of none */
  if (c > r->st.batch_maps) r->st.batch_maps = c;
  return k;
}

/* Bytes of a shadow cube at pos of face size n: 4 bytes a texel of every
** face some run of the mesh may reach (cube_sphere_out; a mesh without
** runs, all six).  An upper bound: a face is built when a pass first
** asks it, and only points of the mesh ask. */
static unsigned long mem_cube(const tess_mesh *m, v3 pos, int n)
{
  unsigned long tex = (unsigned long)n * (unsigned long)n, faces = 0;
  int f, g;
  for (f = 0; f < 6; f++) {
    rast_view v;
    fx sl[4];
    rast_cube_face(&v, pos, f, n, RND_SHADOW_NEAR);
    cube_slopes(&v, sl);
    for (g = 0; m->grp && g < m->ngrp; g++)
      if (!cube_sphere_out(&v, sl, m->grp[g].c, m->grp[g].r)) break;
    if (!m->grp || g < m->ngrp) faces++;
  }
  return faces * tex * 2 * sizeof(unsigned short);
}

/* The largest light's cube (mem_cube) with shadow faces halved h times
** (at least 32 texels). */
static unsigned long mem_cubes(const rnd_ctx *r, int h)
{
  unsigned long c, big = 0;
  int i, n;
  for (i = 0; i < r->s->nlights; i++) {
    n = r->shn[i] >> h;
    if (n < 32) n = 32;
    if ((c = mem_cube(&r->mesh, r->s->lights[i].pos, n)) > big) big = c;
  }
  return big;
}

/* Bytes rcv.h's pixels can take: every tile of RCV_T x RCV_T pixels,
** one channel when every light is grey, else three. */
static unsigned long mem_rcv(const rnd_ctx *r)
{
  unsigned long tw = ((unsigned long)r->o.w + RCV_T - 1) / RCV_T;
  unsigned long th = ((unsigned long)r->o.h + RCV_T - 1) / RCV_T;
  int i, nch = 1;
  for (i = 0; i < r->s->nlights; i++) {
    const fx *I = r->s->lights[i].I;
    if (I[1] != I[0] || I[2] != I[0]) nch = 3;
  }
  return tw * th * (RCV_T * RCV_T * (unsigned long)nch * sizeof(fx) + sizeof(fx *)) +
         RCV_COV_BYTES(r->o.w, r->o.h);
}

/* Under a budget, before any map is built: the face size, lean maps
** and (when -q shadow gave it) the shadow face size whose estimated peak
** (mem.h: the maps at once, the largest shadow cube's faces the mesh
** reaches, the mirror pixels, what is held now) fits -- lean first, then
** the larger of the maps and the cube halved, a step at a time -- so that
** the first attempt fits.  The shadow size chosen from the image has
** yielded to the budget already (rnd.c shadow_size). */
void mem_plan(rnd_ctx *r)
{
  unsigned long fixed, cube, maps, est = 0, np = (unsigned long)r->o.w * r->o.h, k, nmir = 0;
  int i, n = r->o.q.zem, lean = r->o.lean, n0 = n < 4 ? n : 4, h = 0, nm = 0;
  int sh = r->o.q.shadow, s0 = sh < 32 ? sh : 32;
  fx d;
  r->st.zem_est_asked = n;
  r->bt_map = 0;                      /* one batch, unless planned */
  if (!r->o.mem) return;
  for (i = 0; i < r->mesh.nrefl; i++) nm += !r->maps[i].planar;
  if (!(r->o.effects & (SCN_FX_CAUSTICS | SCN_FX_REFLECTIONS))) nm = 0;
  if (!(r->o.effects & (SCN_FX_CAUSTICS | SCN_FX_SHADOWS))) sh = 0;
  if (!nm && sh <= 0) return;  /* nothing to plan */
  for (k = 0; k < np; k++)
    if (r->ztri[k] >= 0 && r->mesh.tris[r->ztri[k]].refl >= 0) nmir++;
  fixed = plat_inuse() + nmir * sizeof(rnd_mirror) +
          (unsigned long)r->mesh.nverts * sizeof(zb_u32) +     /* cube's oc */
          (unsigned long)r->mesh.ntris * 12 +                  /* light pass */
          (r->o.q.recv && nm && (r->o.effects & SCN_FX_CAUSTICS) ?
           mem_rcv(r) : 0);                        /* rcv.h's pixels */
  cube = (r->o.effects & (SCN_FX_CAUSTICS | SCN_FX_SHADOWS)) ? mem_cubes(r, 0) : 0;
  /* one map that fits as asked even if every texel held the most
  ** entries any can: then the sampled estimate fits too, the plan keeps
  ** what was asked, and the batch is the one map, as mem_batch_end would
  ** make it -- no sample map is built (dish.nff: 2.6 M i386 instructions) */
  if (nm == 1 && mem_fits_surely(r, fixed + cube, nm, n, lean, &est)) {
    r->st.est_asked = r->st.est_bytes = est;
    r->st.zem_planned = n; r->st.lean_planned = lean; r->st.shadow_planned = 0;
    return;
  }
  d = nm ? mem_density(&r->mesh, r->maps) : 0;
  if (nm && !d) return;        /* out of memory: the retry ladder decides */
  for (;;) {
    /* every face of a map counted as built: an upper bound; a face no
    ** ray enters is never built, and the peaks measured on
    ** bench/scenes/spd are 0.68 (rings_s1) to 0.89 (balls_s1) of it:
    ** three quarters of it is the plan (short: the retry ladder) */
    maps = nm ? mem_maps(&r->mesh, r->maps, d, n, lean) : 0;
    est = fixed + cube + maps;
    est -= est / 4;
    if (n == r->o.q.zem && lean == r->o.lean && !h) r->st.est_asked = est;
    if (est <= r->o.mem) break;
    if (!lean && nm) lean = 1;
    else if (sh > 0 && (sh >> h) / 2 >= s0 && (cube > maps || n / 2 < n0))
      cube = mem_cubes(r, ++h);
    else if (nm && n / 2 >= n0) n /= 2;
    else break;                      /* the retry ladder goes on from here */
  }
  r->st.est_bytes = est;
  r->st.zem_planned = n; r->st.lean_planned = lean;
  /* the batches' estimates (mem_batch_end: the same, beside plat_inuse
  ** then; --dump keeps every map whole: one batch) */
  r->bt_mir = nmir * sizeof(rnd_mirror);
  r->bt_more = cube + (unsigned long)r->mesh.nverts * sizeof(zb_u32) +
               (unsigned long)r->mesh.ntris * 12;
  if (nm && !r->o.dump) r->bt_map = maps / (unsigned long)nm;
  r->st.shadow_planned = h ? sh >> h : 0;
  if (n == r->o.q.zem && lean == r->o.lean && !h) return;
  r->st.planned = 1;
  r->o.q.zem = n;
  r->o.lean = lean;
  if (h) {                           /* given, so every light's is sh */
    r->o.q.shadow = sh >> h;
    for (i = 0; i < r->s->nlights; i++) r->shn[i] = r->o.q.shadow;
  }
}

/* After every light's light pass of maps k0..k1 - 1 (a batch): each holds
** all its light, its flux becomes irradiance, and what no lookup reads is
** dropped (mem_compact) before the next batch is built.  0 on out of
** memory. */
int mem_finish(rnd_ctx *r, int k0, int k1)
{
  int m;
  for (m = k0; m < k1; m++) {
    zem_map *z = &r->maps[m];
    if (z->planar) continue;
    if (z->deposits) zem_finalize(z, &r->mesh);
    if (r->o.dump) continue;                   /* --dump shows whole lists */
    if (z->facemask) r->st.maps_built++;
    if (!mem_compact(z, &r->mesh, r->o.q.filter)) return 0;
  }
  return 1;
}
