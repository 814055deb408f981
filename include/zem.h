/*
** zem.h -- Z-buffered environment maps (zem_*), doc/DESIGN.txt section 2.
**
** One cube map per reflector, centred at the centre C of the reflector's
** bounding box, n x n texels a face.  Each texel holds a list of every
** surface fragment seen through it from C (not only the nearest), sorted
** nearest first; the reflector itself is left out, and so are fragments
** that no reflected ray can reach (issue 16 item 3): the triangles of
** one-sided surfaces (TT_CULL) whose plane has the reflector's whole
** bounding sphere behind it.  No reflected light reaches those either.  Entries come from a
** pool of fixed-size chunks (no allocation per entry).
**
** Formats:
**   q      2.30  near / zeta, zeta = depth along the face axis (1 at near).
**   flux   16.16 reflected flux in "nominal texel" units: the flux that
**                lands in the texel times n^2 / 4, i.e. flux divided by the
**                solid angle (2/n)^2 of a texel at the face centre.  The
**                irradiance of an entry whose surface (unit normal m) lies
**                at face-axis depth zeta along the texel's centre direction
**                d (face-axis component 1) is E = flux |m.d| / zeta^2
**                (= flux |d|^3 cos / rho^2, rho = zeta |d|).
*/
#ifndef ZEM_H
#define ZEM_H

#include "tess.h"
#include "rast.h"

#define ZEM_CHUNK_LOG2 8                  /* entries per pool chunk: 256 */
#define ZEM_MAX_CHUNKS 16384
/* A reflected ray ignores hits nearer than this to its start point: the
** start lies on the mirror to within rounding (about 2^-16), and its own
** mirror is not in the map; 2^-10 is that with a wide margin. */
#define ZEM_TMIN (FX_ONE / 1024)
/* Primitives whose "holds light" bit a map keeps (lookups of the others
** find nothing to add and return at once). */
#define ZEM_PRIM_LIT 2048
/* The map keeps depth bounds and "holds light" per block of ZEM_BLK x
** ZEM_BLK texels (bmax); a face of n texels is ZEM_NBLK(n) blocks wide. */
#define ZEM_BLK_LOG2 3
#define ZEM_BLK (1 << ZEM_BLK_LOG2)
#define ZEM_NBLK(n) (((n) + ZEM_BLK - 1) >> ZEM_BLK_LOG2)
/* Surface p's (TESS_SURF, >= 0) bit in a block's light bits: one of 16,
** shared by the surfaces p mod 16 (a bit clear: none of them is lit
** there). */
#define ZEM_PRIM_BIT(p) ((zb_i32)((zb_u32)1 << ((unsigned)(p) & 15U)))

typedef struct zem_entry {
  zb_i32 q;                /* 2.30 reciprocal depth                    */
  int tri;                 /* triangle of the fragment                 */
  zb_u32 next;             /* next farther entry, 0: end of the list    */
  zb_u32 lit;              /* its deposited flux (nominal texel units)  */
                           /* in the map's flux pool (zem_flux), 0: none: */
                           /* most entries never get light, so only those */
                           /* that do pay for it                          */
} zem_entry;

typedef struct zem_acc { zb_u32 hi, lo; } zem_acc;  /* 64-bit fx sum */

typedef struct zem_map {
  int refl, prim;          /* reflector and its primitive              */
  v3 c;                    /* centre                                    */
  fx radius;               /* bounding radius of the reflector          */
  int n;                   /* face size                                 */
  fx near;                 /* near plane of the faces                   */
  int facemask;            /* faces built (bit f)                        */
  int finalized;           /* entries hold irradiance, not flux         */
  int oom;                 /* a face could not be built (out of memory) */
  int lean;                /* 1 (memory budget): no cull bits (asked    */
                           /* again each time)                           */
  int planar;              /* 1: flat, handled exactly by pm.c: no map,  */
                           /* no light pass (quality planar=exact)      */
  int compact;             /* 1: mem_compact ran: only the entries a   */
                           /* lookup reads are left (no trace, no build) */
  zb_u32 nkept;            /* entries it kept (entry 0 not counted)     */
  zb_u32 *head[6];         /* n*n list heads per face, NULL: not built  */
  zb_i32 *bmax[6];         /* per 8x8 block: largest q of its entries;  */
                           /* then per block: bit ZEM_PRIM_BIT(p) set   */
                           /* when an entry of surface p holds light    */
                           /* (zem_finalize sets them; lookups of p     */
                           /* skip the blocks without p's bit)          */
  unsigned char *cull;     /* bit t: triangle t faces away from the whole */
                           /* reflector (zem_build; NULL: not yet, or lean) */
  long ncull;              /* triangles culled, -1: not yet known; lean: */
                           /* 1 (not counted: zem_away() asked each time)   */
  unsigned char prim_lit[ZEM_PRIM_LIT / 8]; /* bit p: an entry of surface */
                           /* p (TESS_SURF) holds light (zem_finalize); p beyond: assumed */
  zem_entry **chunk;       /* nchunk chunks (grown as needed)            */
  zb_u32 nchunk, capchunk;
  zb_u32 nent;             /* entries in use (entry 0 is the null one)  */
  fx **fchunk;             /* flux pool: chunks of 3 x 2^ZEM_CHUNK_LOG2 fx */
  zb_u32 nflux, nfchunk, capfchunk;  /* flux triples in use (0: none) */
  rast_view face[6];
  /* statistics */
  unsigned long texels, used;  /* texels built, and holding a list        */
  unsigned long maxlist, traces, steps, hits;
  unsigned long lit, deposits, lost;       /* light pass               */
  unsigned long hidden;    /* light-pass faces skipped: the light cannot see it */
  zem_acc flux_in[3];      /* flux reaching the lit mirror texels      */
  zem_acc flux_dep[3];     /* flux deposited into entries              */
} zem_map;

/* Centre and radius of reflector refl of the mesh; no allocation. */
void zem_init(zem_map *z, const tess_mesh *m, int refl, int n);
/* Scan-converts every triangle except the reflector's own into the
** faces of facemask not yet built.  0 on out of memory. */
int zem_build(zem_map *z, const tess_mesh *m, int facemask);
void zem_free(zem_map *z);
/* After the last lookup: frees the faces and entries; the counters stay. */
void zem_release(zem_map *z);
zem_entry *zem_entry_at(const zem_map *z, zb_u32 i);

/* Face and continuous texel coordinates (16.16, texel i spans [i, i+1))
** of world point P. */
int zem_texel(const zem_map *z, v3 P, fx *u, fx *v);
/* Entry of surface prim (TESS_SURF) in texel (i, j) of face f whose q is
** closest to q; 0 if none. */
zb_u32 zem_find(const zem_map *z, const tess_mesh *m, int f, int i, int j,
                int prim, zb_i32 q);
/* Entry of triangle tri's surface in texel (i, j) of face f (texels past
** the edge are found on the neighbouring face); 0 if none. */
zb_u32 zem_find_plane(const zem_map *z, const tess_mesh *m, int f, int i,
                      int j, int tri);
/* The same, given prim = TESS_SURF of tri (a caller asking many texels
** for one triangle finds it once). */
zb_u32 zem_find_surf(const zem_map *z, const tess_mesh *m, int f, int i,
                     int j, int tri, int prim);
/* After the light passes: flux -> irradiance of each entry's patch. */
void zem_finalize(zem_map *z, const tess_mesh *m);
/* Follows the ray W + t r (r unit) through the map: the first surface it
** meets beyond tmin.  Returns its triangle (and *t), -1 when it leaves the
** scene.  A face is built the first time a ray enters it (z->oom is set
** if that fails).  The hit is found by the 2D DDA along the ray's line on each
** face (an add a step for position and reciprocal depth) and refined on
** the plane of the triangle found. */
int zem_trace(zem_map *z, const tess_mesh *m, v3 W, v3 r, fx tmin, fx *t);
/* A caller's test of a hit the walk would accept, triangle *tri at ray
** distance *t: 0 rejects it (the walk goes on), 1 accepts it, with *tri
** and *t possibly moved to the triangle the ray truly meets. */
typedef int (*zem_accept_fn)(void *ctx, int *tri, fx *t);
/* zem_trace with every hit put to acc(actx, ..) first (acc 0: none). */
int zem_trace_acc(zem_map *z, const tess_mesh *m, v3 W, v3 r, fx tmin,
                  fx *t, zem_accept_fn acc, void *actx);
/* Reflected-light irradiance (internal units) of the surface of triangle
** tri at *P, filtered over the (2k)^2 texels around P (tent weights).
** Adds into E[3]. */
/* Where the ray W + t r meets the plane of triangle t: t, at most 16384
** in size (cdiv's clamp: beyond it no hit is in the map); -1 when the ray
** runs parallel to it.  The walk's own refinement of a hit (mir.c meets
** the plane directly with it, so both paths give one distance). */
fx zem_plane_t(const tess_tri *t, v3 W, v3 r);
/* Does triangle t face away from the whole reflector of map z (a
** one-sided surface's whose plane has the reflector's bounding sphere,
** with a margin for rounding, wholly behind it)?  No reflected ray
** reaches it: the map holds none such. */
int zem_away(const zem_map *z, const tess_tri *t);
void zem_irradiance(const zem_map *z, const tess_mesh *m, int tri,
                    const v3 *P, int k, fx *E);
void zem_acc_add(zem_acc *a, fx v);
/* a / b as 16.16 (both sums of non-negative values). */
fx zem_acc_ratio(const zem_acc *a, const zem_acc *b);

/* Entry en's new flux triple (zeroed); NULL on out of memory (z->oom is
** set).  en holds none yet. */
fx *zem_flux_new(zem_map *z, zem_entry *en);
/* Triple i (> 0) of the flux pool. */
FX_INL fx *zem_flux_at(const zem_map *z, zb_u32 i)
{
  return z->fchunk[i >> ZEM_CHUNK_LOG2] + 3 * (i & (((zb_u32)1 << ZEM_CHUNK_LOG2) - 1));
}
/* The flux triple of entry en, NULL when it holds none. */
FX_INL const fx *zem_flux(const zem_map *z, const zem_entry *en)
{
  return en->lit ? zem_flux_at(z, en->lit) : 0;
}
/* The same, made (zeroed) when en holds none; NULL on out of memory. */
FX_INL fx *zem_flux_add(zem_map *z, zem_entry *en)
{
  return en->lit ? zem_flux_at(z, en->lit) : zem_flux_new(z, en);
}

#endif
