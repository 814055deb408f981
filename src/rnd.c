/*
** rnd.c -- the passes of a render (see rnd.h).
*/
#include "rnd.h"
#include "shd.h"
#include "lp.h"
#include "pm.h"
#include "cube.h"
#include "pal.h"
#include "img.h"
#include "plat.h"
#include "fmt.h"
#include "knob.h"
#include "vis.h"
#include "mem.h"
#include "shade.h"
#include "mir.h"
#include "rcv.h"

#define INV_PI ((fx)20861L)            /* 1/pi in 16.16 */

static void progress(rnd_ctx *r, int stage, long y, long h);

static void *alloc_n(unsigned long n, unsigned long size)
{
  return plat_alloc(n * size);
}

/* Microseconds since *t0, less the previews shown meanwhile. */
static unsigned long lap(rnd_ctx *r, unsigned long *t0)
{
  unsigned long t = plat_us(), d = (t - *t0) & 0xFFFFFFFFUL;
  *t0 = t;
  d = d > r->pv_lap ? d - r->pv_lap : 0;
  r->pv_lap = 0;
  return d;
}

static int aa_reduce(const rnd_ctx *r, fx *rgb, short *mat);

/* The picture so far to o.preview, timed apart; with aa the picture of
** the output's size (box-filtered into buffers of its own, not shown
** when there is no memory for them). */
static void preview(rnd_ctx *r)
{
  unsigned long t;
  if (!r->o.preview) return;
  t = plat_us();
  if (r->o.q.aa > 1) {
    rnd_ctx v = *r;
    unsigned long np = (unsigned long)(r->o.w / r->o.q.aa) * (r->o.h / r->o.q.aa);
    v.rgb = (fx *)alloc_n(np * 3, sizeof(fx));
    v.mat = (short *)alloc_n(np, sizeof(short));
    v.o.w = r->o.w / r->o.q.aa; v.o.h = r->o.h / r->o.q.aa;
    if (v.rgb && v.mat && aa_reduce(r, v.rgb, v.mat) &&
        r->o.preview(r->o.preview_ctx, &v)) r->st.previews++;
    plat_free(v.rgb); plat_free(v.mat);
  } else if (r->o.preview(r->o.preview_ctx, r)) r->st.previews++;
  t = (plat_us() - t) & 0xFFFFFFFFUL;
  r->pv_lap += t;
  r->st.us_preview += t;
}

void rnd_preview(rnd_ctx *r) { preview(r); }
void rnd_progress(rnd_ctx *r, int stage, long y, long h) { progress(r, stage, y, h); }


/* Direct light on what the mirror pixels show. */
static void light_mirrors(rnd_ctx *r, const scn_light *L, shd_cube *sc)
{
  long k;
  int c;
  for (k = 0; k < r->nmir; k++) {
    rnd_mirror *mp = &r->mir[k];
    fx E[3];
    if (mp->tri < 0) continue;
    pm_irr(r, &mp->H, mp->tri, &mp->nh, mp->E);    /* flat mirrors' light */
    if (!shade_direct(r, L, sc, &mp->H, mp->tri, &mp->nh, E, 0, 0, 0)) continue;
    for (c = 0; c < 3; c++) mp->E[c] = fx_add(mp->E[c], E[c]);
  }
}

static void start_shade(rnd_ctx *r)
{
  long k, np = (long)r->o.w * r->o.h;
  const scn_scene *s = r->s;
  for (k = 0; k < np; k++) {
    int c;
    if (r->ztri[k] < 0) {
      r->mat[k] = -1;
      for (c = 0; c < 3; c++) r->rgb[k * 3 + c] = s->bg[c];
    } else {
      int mi = r->mesh.tris[r->ztri[k]].mat;
      r->st.pixels++;
      r->mat[k] = (short)mi;
      /* to nearest, as shade.c's add_light (kdpi, ambient >= 0) */
      for (c = 0; c < 3; c++)
        r->rgb[k * 3 + c] = (fx)(((zb_u32)fx_mul(2 * r->kdpi[mi * 3 + c], s->ambient[c]) + 1) >> 1);
    }
  }
}

/* The progress line: once a render has taken o.progress_us, where it is (the
** pass, the light), how far in per cent and the time left at the pace so
** far, in place on the screen (o.progress; plat_progress: never into a
** file), again when the per cent or the pass changes.  stage: 0
** visibility, 1 mirror pixels, 2 light pass and 3 shading of light
** st.lights_used; y of h: how far in the stage.  The shares (5%, 10%,
** then 85% shared by the lights, half each to their two stages) are a
** plan, not a measure; the light pass itself reports nothing. */
static void progress(rnd_ctx *r, int stage, long y, long h)
{
  static const char *const names[4] = {
    "visibility", "mirror pixels", "light pass", "shading" };
  unsigned long t, d, left;
  long n = r->s->nlights > 0 ? r->s->nlights : 1, l = r->st.lights_used - 1;
  char line[96];
  if (!r->o.progress) return;
  t = (plat_us() - r->t_start) & 0xFFFFFFFFUL;
  if (t < r->o.progress_us) return;
  if (l < 0) l = 0;
  if (y > h) y = h;
  if (stage < 2) d = stage == 0 ? (unsigned long)(50 * y / h)
                                : 50UL + (unsigned long)(100 * y / h);
  else d = 150UL + (unsigned long)((850 * l + 425 * (stage - 2)) / n +
                                   425 * y / (h * n));
  if (d < 1) d = 1;
  if (d > 999) d = 999;
  if (r->shown == stage * 1000 + (int)(d / 10) + 1) return;
  r->shown = stage * 1000 + (int)(d / 10) + 1;
  left = (t / 1000UL) * (1000UL - d) / d / 1000UL;
  if (stage < 2) fmt_str(line, (int)sizeof line, "\rzbem: %s", names[stage]);
  else fmt_str(line, (int)sizeof line, "\rzbem: light %ld/%ld, %s", l + 1, n,
               names[stage]);
  plat_progress(line);
  fmt_str(line, (int)sizeof line, ": %2lu%%, about %lu:%02lu left    ",
          d / 10, left / 60, left % 60);
  plat_progress(line);
}

/* aa > 1: the eye's view, rendered at aa x aa samples a pixel (r->o.w x
** r->o.h samples), into rgb and mat of the output's size: the mean of
** each pixel's samples in linear radiance (a box filter: what zref -aa
** takes), floor(sum / aa^2) exact (each sample, never negative, as
** quotient and remainder of aa^2, so no sum can overflow), and the
** material most of its samples show that is not the background (the
** first of a tie, in rows), -1 only when all are background: the
** palettes draw a -1 pixel as the background colour, which would undo
** the blend along a silhouette.  Always 1. */
/* The box filter of a w*h*3 buffer of the samples into the picture's. */
static void aa_box(const rnd_ctx *r, const fx *s, fx *d)
{
  int a = r->o.q.aa, n = a * a, w = r->o.w / a, h = r->o.h / a;
  int x, y, i, j, c;
  for (y = 0; y < h; y++)
    for (x = 0; x < w; x++)
      for (c = 0; c < 3; c++) {
        fx q = 0, rem = 0;
        for (j = 0; j < a; j++)
          for (i = 0; i < a; i++) {
            fx v = s[(((long)y * a + j) * r->o.w + (long)x * a + i) * 3 + c];
            if (v < 0) v = 0;
            q += v / n; rem += v % n;
          }
        d[((long)y * w + x) * 3 + c] = q + rem / n;
      }
}

static int aa_reduce(const rnd_ctx *r, fx *rgb, short *mat)
{
  int a = r->o.q.aa, n = a * a, w = r->o.w / a, h = r->o.h / a;
  int x, y, i, j, k, best, nb;
  short m[KNOB_AA_MAX * KNOB_AA_MAX];
  aa_box(r, r->rgb, rgb);
  for (y = 0; y < h; y++)
    for (x = 0; x < w; x++) {
      long o = (long)y * w + x;
      for (j = 0; j < a; j++)
        for (i = 0; i < a; i++)
          m[j * a + i] = r->mat[((long)y * a + j) * r->o.w + (long)x * a + i];
      best = -1; nb = 0;
      for (k = 0; k < n; k++) {
        int cnt = 0;
        if (m[k] < 0) continue;
        for (i = k; i < n; i++) cnt += m[i] == m[k];
        if (cnt > nb) { nb = cnt; best = m[k]; }
      }
      mat[o] = (short)best;
    }
  return 1;
}

/* The end of an aa > 1 render: rgb and mat become the output's size,
** o.w and o.h the output's (zq, ztri and the mirror pixels stay the
** samples'); 0 on out of memory. */
static int aa_finish(rnd_ctx *r)
{
  int a = r->o.q.aa;
  unsigned long np = (unsigned long)(r->o.w / a) * (r->o.h / a);
  fx *rgb = (fx *)alloc_n(np * 3, sizeof(fx));
  short *mat = (short *)alloc_n(np, sizeof(short));
  fx *refl = r->refl ? (fx *)alloc_n(np * 3, sizeof(fx)) : 0;
  if (!rgb || !mat || (r->refl && !refl)) {
    plat_free(rgb); plat_free(mat); plat_free(refl);
    return 0;
  }
  aa_reduce(r, rgb, mat);
  if (refl) aa_box(r, r->refl, refl);
  plat_free(r->rgb); plat_free(r->mat); plat_free(r->refl);
  r->rgb = rgb; r->mat = mat; r->refl = refl;
  r->o.w /= a; r->o.h /= a;
  return 1;
}

/* Pixel-centre rays, once per column and row: col[x] = right (x + 0.5 -
** cx) / f, row[y] = fwd + down (y + 0.5 - cy) / f; the ray through pixel
** (x, y) is row[y] + col[x]. */
static int centres(rnd_ctx *r, v3 **col, v3 **row)
{
  const rast_view *c = &r->cam;
  int i;
  *col = (v3 *)alloc_n((unsigned long)r->o.w + r->o.h, sizeof(v3));
  if (!*col) return 0;
  *row = *col + r->o.w;
  for (i = 0; i < r->o.w; i++)
    (*col)[i] = v3_scale(c->right, fx_div(FX_INT(i) + FX_HALF - c->cx, c->f));
  for (i = 0; i < r->o.h; i++)
    (*row)[i] = v3_add(c->fwd, v3_scale(c->down, fx_div(FX_INT(i) + FX_HALF - c->cy, c->f)));
  return 1;
}

/* --dump could not write a file (or had no memory for one): said once;
** the run fails (main) and writes nothing. */
static void dump_fail(rnd_ctx *r, const char *why)
{
  if (!r->dump_failed) fmt_err("zbem: --dump: %s\n", why);
  r->dump_failed = 1;
}

/* Makes the invisible visible (--dump PREFIX): one grey PCX per buffer.
** v[] holds n*n values; they are scaled so the largest is white.  The
** name is never cut short: a long PREFIX gets a buffer of its size. */
static void dump_grey(rnd_ctx *r, const char *what, int a, int f,
                      const zb_u32 *v, int n)
{
  pal_image im;
  char name[300], err[256], *path = name;
  zb_u32 mx = 1;
  long k, nn = (long)n * n;
  int len;
  if (r->dump_failed) return;
  len = fmt_str(name, (int)sizeof name, "%s-%s%d-%c%c.pcx", r->o.dump, what,
                a, "+-+-+-"[f], "xxyyzz"[f]);
  if (len >= (int)sizeof name) {
    path = (char *)plat_alloc((unsigned long)len + 1);
    if (path) fmt_str(path, len + 1, "%s-%s%d-%c%c.pcx", r->o.dump, what, a,
                      "+-+-+-"[f], "xxyyzz"[f]);
  }
  im.w = im.h = n;
  im.idx = path ? (unsigned char *)plat_alloc((unsigned long)nn) : 0;
  if (!im.idx) {
    dump_fail(r, "out of memory");
    if (path != name) plat_free(path);
    return;
  }
  for (k = 0; k < nn; k++) if (v[k] > mx) mx = v[k];
  /* (every v[] here is below 2^31: codes, lengths, roots; the masks only
  ** keep the conversions defined) */
  for (k = 0; k < nn; k++)
    im.idx[k] = (unsigned char)fx_muldiv((zb_i32)(v[k] & 0x7FFFFFFFUL), 255,
                                         (zb_i32)(mx & 0x7FFFFFFFUL));
  pal_grey(&im);
  if (!img_write_pal(path, IMG_PCX, &im, err, (int)sizeof err))
    dump_fail(r, err);
  plat_free(im.idx);
  if (path != name) plat_free(path);
}

/* Shadow faces: depth (nearer is brighter, nothing is black). */
static void dump_shadow(rnd_ctx *r, const shd_cube *sc, int light)
{
  int f;
  long k, nn = (long)sc->n * sc->n;
  zb_u32 *v = (zb_u32 *)plat_alloc((unsigned long)nn * sizeof(zb_u32));
  if (!v) { dump_fail(r, "out of memory"); return; }
  for (f = 0; f < 6; f++) {
    if (!sc->depth[f]) continue;
    for (k = 0; k < nn; k++) v[k] = sc->depth[f][k];
    dump_grey(r, "shadow", light, f, v, sc->n);
  }
  plat_free(v);
}

/* Environment-map faces: list length, and the reflected light stored
** (the brightest entry of each texel, square-root tone scale). */
static void dump_maps(rnd_ctx *r)
{
  int i, f;
  for (i = 0; i < r->mesh.nrefl; i++) {
    const zem_map *z = &r->maps[i];
    long k, nn = (long)z->n * z->n;
    zb_u32 *v = (zb_u32 *)plat_alloc((unsigned long)nn * sizeof(zb_u32));
    if (!v) { dump_fail(r, "out of memory"); return; }
    for (f = 0; f < 6; f++) {
      if (!z->head[f]) continue;
      for (k = 0; k < nn; k++) {
        zb_u32 e, len = 0;
        for (e = z->head[f][k]; e; e = zem_entry_at(z, e)->next) len++;
        v[k] = len;
      }
      dump_grey(r, "zemlist", i, f, v, z->n);
      for (k = 0; k < nn; k++) {
        zb_u32 e;
        fx best = 0;
        for (e = z->head[f][k]; e; e = zem_entry_at(z, e)->next) {
          const fx *fl = zem_flux(z, zem_entry_at(z, e));
          fx y = fl ? fl[0] / 4 + fl[1] / 2 + fl[2] / 4 : 0;   /* ~luma:
          ** a debug view, for which shifts do; pal.c's weights are the picture's */
          if (y > best) best = y;
        }
        v[k] = (zb_u32)fx_sqrt(best);
      }
      dump_grey(r, "zemlight", i, f, v, z->n);
    }
    plat_free(v);
  }
}

/* Shadow-buffer near plane: small against the scene, never zero. */
static fx shadow_near(const rnd_ctx *r)
{
  (void)r;
  return RND_SHADOW_NEAR;
}

/* Shadow-buffer face size for light L when -q shadow is not given: a
** texel of it should cover about what a pixel covers on the receivers.
** At a visible point P, depth z from the eye and D from the light, a
** pixel spans z / f and a texel of an n-texel face 2 D / n (at the face's
** centre), so n = 2 f D / z makes them equal; the exact edge test (shd.c)
** makes shadow edges right at any n, so half that does: f D / z, the
** median over every 16th pixel each way, rounded to a multiple of 256 /
** lpstep, at least ZB_SHADOW_AUTO_MIN and at most ZB_SHADOW_AUTO_MAX
** texels (memory: 4 bytes a texel, six faces at most), and at most what
** puts every light's six faces in half the memory budget. */
#define SH_BUCKET 32                   /* histogram step, texels          */
#define SH_NB (ZB_SHADOW_AUTO_MAX / SH_BUCKET + 1)
static int shadow_size(const rnd_ctx *r, const scn_light *L, const v3 *col,
                       const v3 *row)
{
  unsigned long hist[SH_NB], tot = 0, acc = 0;
  int x, y, k, n, m;
  if (r->o.q.shadow > 0) return r->o.q.shadow;
  for (k = 0; k < SH_NB; k++) hist[k] = 0;
  for (y = 8; y < r->o.h; y += 16)
    for (x = 8; x < r->o.w; x += 16) {
      long o = (long)y * r->o.w + x;
      fx z, D;
      if (r->ztri[o] < 0) continue;
      z = fx_qinv(r->cam.near, r->zq[o]);
      if (z <= 0) continue;
      D = v3_len(v3_sub(L->pos, v3_add(r->cam.eye, v3_scale(v3_add(row[y], col[x]), z))));
      /* f D / z texels, capped (fx_muldiv saturates; counted as such) */
      k = D / SH_BUCKET >= z ? SH_NB - 1 :
          (int)(fx_floor(fx_muldiv(r->cam.f, D, z)) / SH_BUCKET);
      hist[k < SH_NB - 1 ? k : SH_NB - 1]++;
      tot++;
    }
  for (k = 0; k < SH_NB - 1 && (acc += hist[k]) * 2 < tot; k++) {}
  /* to a multiple of 256 / lpstep, so that the light pass's stride
  ** (rnd_render) is whole */
  m = ZB_SHADOW_AUTO_MIN % r->o.q.lpstep ? 64 : ZB_SHADOW_AUTO_MIN / r->o.q.lpstep;
  n = ((k + 1) * SH_BUCKET + m / 2) / m * m;
  if (n < ZB_SHADOW_AUTO_MIN) n = ZB_SHADOW_AUTO_MIN;
  if (n > ZB_SHADOW_AUTO_MAX) n = ZB_SHADOW_AUTO_MAX;
  /* the lights' cubes (six faces of 4-byte texels each) within half
  ** the memory budget, if there is one: balls_s1's three lights 512 ->
  ** 256 in 16 MB (12.4 -> 8.6 MB peak), where a finer face is no gain
  ** that the maps should pay for */
  if (r->o.mem > 0) {
    unsigned long per = r->o.mem / 2 / 24 /
                        (unsigned long)(r->s->nlights > 0 ? r->s->nlights : 1);
    while (n - m >= ZB_SHADOW_AUTO_MIN && (unsigned long)n * n > per) n -= m;
  }
  return n;
}

/* Every light's shadow face size (r->shn), chosen once: 0 on out of
** memory. */
static int shadow_sizes(rnd_ctx *r, const v3 *col, const v3 *row)
{
  int i;
  r->shn = (int *)alloc_n((unsigned long)r->s->nlights + 1, sizeof(int));
  if (!r->shn) return 0;
  for (i = 0; i < r->s->nlights; i++)
    r->shn[i] = shadow_size(r, &r->s->lights[i], col, row);
  return 1;
}

/* Light i's shadow cube (faces built when first used). */
static void light_cube(rnd_ctx *r, shd_cube *sc, int i)
{
  shd_init(sc, &r->mesh, r->s->lights[i].pos, r->shn[i], shadow_near(r));
  sc->adj = &r->tadj;
  sc->rcv = r->rcv;
}

/* The light pass's stride: a chosen face size keeps the sampling of a
** face of ZB_SHADOW_AUTO_MIN texels (lpstep counts texels of that size). */
static int lp_step(const rnd_ctx *r, const shd_cube *sc)
{
  if (r->o.q.shadow > 0) return r->o.q.lpstep;
  return (r->o.q.lpstep * sc->n + ZB_SHADOW_AUTO_MIN / 2) / ZB_SHADOW_AUTO_MIN;
}

/* A render's state before its first pass: nothing allocated, every
** counter 0. */
static void start_render(rnd_ctx *r, const scn_scene *s, const rnd_opts *o,
                         unsigned long t0)
{
  int i;
  r->t_start = t0;
  r->shown = 0;
  r->s = s;
  r->o = *o;
  /* aa: every eye-view pass at aa x aa samples a pixel (aa_finish) */
  if (r->o.q.aa < 1) r->o.q.aa = 1;
  r->o.w = o->w * r->o.q.aa;
  r->o.h = o->h * r->o.q.aa;
  r->zq = 0; r->ztri = 0; r->rgb = 0; r->mat = 0; r->kdpi = 0; r->refl = 0;
  r->maps = 0; r->mir = 0; r->nmir = 0; r->pm = 0; r->tadj = 0; r->shn = 0;
  r->bt_map = r->bt_more = r->bt_mir = 0;
  r->rcv = 0; r->st.rcv = 0;
  r->st.rcv_splats = r->st.rcv_pixels = r->st.rcv_missed = 0;
  r->gat.nb = 0; r->gat.start = 0; r->gat.map = 0;
  r->st.gather_points = r->st.gather_asked = r->st.gather_lit = 0;
  r->st.maps_built = 0; r->st.mirror_pixels = r->st.mirror_misses = 0;
  r->st.mirror_fast = r->st.mirror_cast = r->st.mirror_cast_refl = 0;
  r->mesh.verts = 0; r->mesh.tris = 0; r->mesh.refl_prim = 0;
  r->mesh.refl_nprims = 0; r->mesh.grp = 0; r->mesh.rgrp = 0; r->mesh.ngrp = 0;
  for (i = 0; i < RND_P_NUM; i++) r->st.us[i] = 0;
  r->st.tris = r->st.dropped = r->st.spans = r->st.edgeon = r->st.pixels = 0;
  r->st.shadow_faces = r->st.shadow_faces_skipped = r->st.shadow_writes = 0;
  r->st.shadow_tests = r->st.shadow_exact = r->st.shadow_blocked = 0;
  r->st.shadow_n0 = r->st.shadow_n1 = 0;
  r->st.shadow_auto = o->q.shadow <= 0;
  r->st.planned = 0; r->st.zem_est_asked = r->st.zem_planned = o->q.zem;
  r->st.lean_planned = o->lean; r->st.shadow_planned = 0;
  r->st.est_bytes = r->st.est_asked = 0;
  r->st.batch_maps = r->st.batches = 0;
  r->st.lights_used = 0;
  lp_stats_zero(&r->st.lp);
  r->st.previews = r->st.us_preview = 0;
  r->pv_lap = 0;
  r->dump_failed = 0;
}

/* The per-pixel buffers, kd/pi per material and the pixel-centre rays.
** 0 on out of memory. */
static int alloc_pixels(rnd_ctx *r, v3 **col, v3 **row)
{
  const scn_scene *s = r->s;
  unsigned long np = (unsigned long)r->o.w * r->o.h;
  int i;
  r->zq = (zb_i32 *)alloc_n(np, sizeof(zb_i32));
  r->ztri = (int *)alloc_n(np, sizeof(int));
  r->rgb = (fx *)alloc_n(np * 3, sizeof(fx));
  r->mat = (short *)alloc_n(np, sizeof(short));
  r->kdpi = (fx *)alloc_n((unsigned long)s->nmats * 3 + 1, sizeof(fx));
  if (r->o.keep_refl) {
    unsigned long k;
    r->refl = (fx *)alloc_n(np * 3, sizeof(fx));
    if (!r->refl) return 0;
    for (k = 0; k < np * 3; k++) r->refl[k] = 0;
  }
  if (!r->zq || !r->ztri || !r->rgb || !r->mat || !r->kdpi || !centres(r, col, row))
    return 0;
  for (i = 0; i < s->nmats * 3; i++) r->kdpi[i] = fx_mul(s->mats[i / 3].kd[i % 3], INV_PI);
  return 1;
}

/* After light i: its shadow buffer's counters (and --dump), then it
** is freed.  0 when a face of it ran out of memory. */
static int end_light(rnd_ctx *r, shd_cube *sc, int i, int dump)
{
  int f, ok = !sc->oom;
  for (f = 0; f < 6; f++)
    if (sc->depth[f]) r->st.shadow_faces++; else r->st.shadow_faces_skipped++;
  r->st.shadow_writes += sc->written;
  r->st.shadow_exact += sc->exact;
  r->st.shadow_blocked += sc->blocked;
  if (!r->st.shadow_n0 || sc->n < r->st.shadow_n0) r->st.shadow_n0 = sc->n;
  if (sc->n > r->st.shadow_n1) r->st.shadow_n1 = sc->n;
  if (dump && r->o.dump) dump_shadow(r, sc, i);
  shd_free(sc);
  return ok;
}

/* The plan: a map per reflector, built only when a pass needs it; the
** flat ones planned by pm.c; the size the budget holds and the batches
** (mem_plan).  0 on out of memory. */
static int plan_maps(rnd_ctx *r)
{
  int i;
  if (!r->mesh.nrefl) return 1;
  r->maps = (zem_map *)alloc_n((unsigned long)r->mesh.nrefl, sizeof(zem_map));
  if (!r->maps) return 0;
  for (i = 0; i < r->mesh.nrefl; i++) r->maps[i].planar = 0;
  if (!pm_plan(r)) {                  /* marks the planar ones */
    plat_free(r->maps); r->maps = 0;   /* none set up yet: nothing to free */
    return 0;
  }
  mem_plan(r);                        /* the face size and lean maps */
  for (i = 0; i < r->mesh.nrefl; i++) {
    int planar = r->maps[i].planar;
    zem_init(&r->maps[i], &r->mesh, i, r->o.q.zem);
    r->maps[i].planar = planar;
    r->maps[i].lean = r->o.lean;
  }
  return 1;                 /* the mirror pixels: by batch (lights) */
}

/* The index of the maps each primitive's lookups ask (gat.h), once
** every map is finalized; out of memory, none (every map is asked). */
static void gather_index(rnd_ctx *r)
{
  int i;
  for (i = 0; i < r->mesh.nrefl; i++) r->st.gather_lit += r->maps[i].deposits != 0;
  if (r->mesh.nrefl) gat_build(&r->gat, r->maps, r->mesh.nrefl, r->s->nprims);
}

/* No later pass needs the maps, the mirror pixels or the depths: freed
** before the palette (the maps keep their counters). */
static void release_maps(rnd_ctx *r)
{
  int i;
  for (i = 0; i < r->mesh.nrefl; i++) {
    if (r->maps[i].facemask && !r->maps[i].compact) r->st.maps_built++;
    zem_release(&r->maps[i]);
  }
  plat_free(r->mir); r->mir = 0;
  plat_free(r->zq); r->zq = 0;
  gat_free(&r->gat);
  if (r->rcv) {
    r->st.rcv = rcv_on(r->rcv) ? 1 : -1;
    r->st.rcv_splats = r->rcv->splats; r->st.rcv_pixels = r->rcv->pixels;
    r->st.rcv_missed = r->rcv->missed;
  }
  rcv_free(r->rcv); r->rcv = 0;
}

/* With quality recv=screen and caustics, the buffer of reflected light at
** the eye's pixels (rcv.h) the light pass also deposits into.  0 on out
** of memory. */
static int recv_start(rnd_ctx *r, const v3 *col, const v3 *row)
{
  int i, grey = 1;
  const scn_light *L = r->s->lights;
  if (!r->o.q.recv || !(r->o.effects & SCN_FX_CAUSTICS) || !r->maps) return 1;
  for (i = 0; i < r->s->nlights; i++)
    grey &= L[i].I[1] == L[i].I[0] && L[i].I[2] == L[i].I[0];
  r->rcv = rcv_new(&r->mesh, &r->cam, r->zq, r->ztri, col, row, r->o.w, r->o.h,
                   grey, r->o.q.zem);
  return r->rcv != 0;
}

/* The mesh, sized (tess.h) for the eye and every light: a light's
** samples are its shadow texels every lpstep-th.  0 on out of memory. */
static int tessellate(rnd_ctx *r)
{
  const scn_scene *s = r->s;
  seg_opts t;
  seg_view *v = (seg_view *)alloc_n((unsigned long)s->nlights + 1, sizeof(seg_view));
  int i, ok;
  if (!v) return 0;
  v[0].eye = r->cam.eye; v[0].f = r->cam.f;
  for (i = 0; i < s->nlights; i++) {
    v[i + 1].eye = s->lights[i].pos;
    v[i + 1].f = FX_INT(r->o.q.shadow) / (2 * r->o.q.lpstep);
  }
  t.n = r->o.q.tess; t.err = r->o.q.tesserr;
  t.views = v; t.nviews = s->nlights + 1;
  t.maxtris = ZB_TESS_MAXTRIS;
  ok = tess_build_opts(s, &t, &r->mesh);
  plat_free(v);
  return ok;
}

/* The light passes of maps k0..k1 - 1, a batch (mem.h): their mirror
** pixels traced, every light's light pass in the lights' order (each
** with its shadow buffer, freed after it -- but for the last batch's last
** light's, kept in *sc: *kept), then the maps compacted.  0 on out of
** memory. */
static int light_batch(rnd_ctx *r, const v3 *col, const v3 *row, int k0,
                       int k1, shd_cube *sc, int *kept, unsigned long *t0)
{
  const scn_scene *s = r->s;
  int j, ok = 1;
  if ((r->o.effects & SCN_FX_REFLECTIONS) && !mir_trace(r, col, row, k0, k1))
    return 0;
  r->st.us[RND_P_ZEM] += lap(r, t0);
  r->st.batches++;
  for (j = 0; j < s->nlights && ok; j++) {
    r->st.lights_used = j + 1;
    progress(r, 2, 0, 1);
    light_cube(r, sc, j);
    r->st.us[RND_P_SHADOW] += lap(r, t0);
    ok = lp_run_set(s, &r->mesh, &s->lights[j], sc, r->maps, r->o.q.curv,
                    lp_step(r, sc), r->o.q.lpadapt, &r->st.lp, k0, k1);
    if (k1 == r->mesh.nrefl && j == s->nlights - 1 && !sc->oom) *kept = 1;
    else if (!end_light(r, sc, j, 0)) ok = 0;
    r->st.us[RND_P_LIGHT] += lap(r, t0);
  }
  return ok && mem_finish(r, k0, k1);
}

/* Every light's light pass, a batch of maps at a time, then the shading
** of every light (the comment within); *t0 the pass clock.  0 on out of
** memory. */
static int lights(rnd_ctx *r, const v3 *col, const v3 *row, unsigned long *t0)
{
  const scn_scene *s = r->s;
  shd_cube sc;
  int i, j, k0, k1, lpf, kept = 0, good = 1;
  /* the light passes (light_batch; each batch's maps are whole only
  ** while it runs), then the shading, from the last light on (the
  ** buffer the last light pass kept), then the others in order, each
  ** shadow buffer made again.  The peak is the larger of a batch's light
  ** passes (its maps whole, the others' lit part, the faces of a shadow
  ** buffer the light pass needs) and a shading's (the lit part of the
  ** maps, the faces the pixels need).  The light passes go in the
  ** lights' order: another order changes the deposits (measured:
  ** balls_s1's image differs); the shading's order does not change a
  ** pixel (each light's light is added exactly, fx_add), and the buffer
  ** kept is the same a rebuild gives (faces are made on demand, alike). */
  lpf = (r->o.effects & SCN_FX_CAUSTICS) && r->mesh.nrefl;
  r->st.batches = 0;
  if (!lpf && r->mesh.nrefl && (r->o.effects & SCN_FX_REFLECTIONS)) {
    if (!mir_trace(r, col, row, 0, r->mesh.nrefl)) return 0;
    r->st.us[RND_P_ZEM] += lap(r, t0);
  }
  for (k0 = 0; lpf && good && k0 < r->mesh.nrefl; k0 = k1) {
    k1 = mem_batch_end(r, k0);
    good = light_batch(r, col, row, k0, k1, &sc, &kept, t0);
  }
  if (good) gather_index(r);          /* once the maps are final */
  for (j = 0; good && j < s->nlights; j++) {
    int shadows = (r->o.effects & SCN_FX_SHADOWS) != 0, ok = 1;
    const scn_light *L;
    int reuse = j == 0 && kept;
    i = (j + s->nlights - 1) % s->nlights;
    L = &s->lights[i];
    r->st.lights_used = j + 1;
    progress(r, 3, 0, 1);
    if ((shadows || lpf) && !reuse) light_cube(r, &sc, i);
    r->st.us[RND_P_SHADOW] += lap(r, t0);
    /* the last light shaded also takes the reflected light */
    if (lpf) pm_light(r, L, shadows ? &sc : 0);
    if (!shade_pixels(r, L, shadows ? &sc : 0, j == s->nlights - 1, col, row)) ok = 0;
    light_mirrors(r, L, shadows ? &sc : 0);
    if (!pm_light_end(r)) ok = 0;
    if ((shadows || lpf) && !end_light(r, &sc, i, 1)) ok = 0;
    kept = 0;
    preview(r);
    r->st.us[RND_P_SHADE] += lap(r, t0);
    progress(r, 3, 1, 1);
    if (!ok) good = 0;
  }
  if (kept) shd_free(&sc);
  return good;
}

static int render_once(rnd_ctx *r, const scn_scene *s, const rnd_opts *o,
                       char *err, int n)
{
  unsigned long t0 = plat_us();
  v3 *col = 0, *row = 0;
  start_render(r, s, o, t0);
  if (!rast_setup(&r->cam, s->from, v3_sub(s->at, s->from), s->up, s->angle,
                  r->o.w, r->o.h, s->hither)) {
    fmt_str(err, n, "cannot set up the view (field of view %F, %dx%d)",
            s->angle, r->o.w, r->o.h);
    return 0;
  }
  if (!tessellate(r)) goto oom;
  r->st.tris = (unsigned long)r->mesh.ntris;
  r->st.dropped = (unsigned long)r->mesh.ndropped;
  r->st.us[RND_P_TESS] = lap(r, &t0);
  if (!alloc_pixels(r, &col, &row)) goto oom;
  if (!vis_pass(r)) goto oom;
  r->st.us[RND_P_VIS] = lap(r, &t0);
  progress(r, 0, 1, 1);
  start_shade(r);
  r->st.us[RND_P_SHADE] += lap(r, &t0);
  preview(r);
  if (!shadow_sizes(r, col, row) || !plan_maps(r) || !recv_start(r, col, row))
    goto oom;
  r->st.us[RND_P_ZEM] += lap(r, &t0);
  progress(r, 1, 1, 1);
  if (!lights(r, col, row, &t0)) goto oom;
  mir_shade(r);
  preview(r);
  if (o->dump && r->maps) dump_maps(r);
  release_maps(r);
  if (r->o.q.aa > 1 && !aa_finish(r)) goto oom;   /* last: no pass after it */
  r->st.us[RND_P_SHADE] += lap(r, &t0);
  plat_free(col);
  r->st.overflows = fx_overflows;
  return 1;
oom:
  plat_free(col);
  fmt_str(err, n, "out of memory");
  return 0;
}

void rnd_free(rnd_ctx *r)
{
  int i;
  pm_free(r);
  if (r->maps) for (i = 0; i < r->mesh.nrefl; i++) zem_free(&r->maps[i]);
  gat_free(&r->gat);
  rcv_free(r->rcv); r->rcv = 0;
  plat_free(r->maps); plat_free(r->mir); plat_free(r->tadj); plat_free(r->shn);
  r->maps = 0; r->mir = 0; r->tadj = 0; r->shn = 0;
  tess_free(&r->mesh);
  plat_free(r->zq); plat_free(r->ztri); plat_free(r->rgb); plat_free(r->mat);
  plat_free(r->kdpi); plat_free(r->refl);
  r->zq = 0; r->ztri = 0; r->rgb = 0; r->mat = 0; r->kdpi = 0; r->refl = 0;
}

int rnd_render(rnd_ctx *r, const scn_scene *s, const rnd_opts *o,
               char *err, int n)
{
  rnd_opts t = *o, used;
  rnd_stats plan;
  unsigned long ov = fx_overflows, held = 0;
  int k = 0, ok;
  plan.planned = plan.zem_est_asked = plan.zem_planned = plan.lean_planned = 0;
  plan.shadow_planned = 0;
  plan.est_bytes = plan.est_asked = 0;
  t.lean = 0;
  for (;;) {
    plat_budget(o->mem);
    ok = render_once(r, s, &t, err, n);
    if (k == 0) plan = r->st;        /* the plan made before the first attempt */
    if (ok || !plat_budget_hit()) break;
    /* it did not fit: free it all, coarser (the --dump files it wrote
    ** are written again) */
    if (plat_peak() > held) held = plat_peak();
    used = r->o;
    rnd_free(r);
    plat_discard();
    fx_overflows = ov;
    /* on from what the attempt used (the estimate may have chosen it) */
    do ok = mem_coarser(&t, o, &used, ++k);
    while (ok && t.q.shadow == used.q.shadow && t.q.tess == used.q.tess &&
           t.q.zem == used.q.zem && used.lean);
    if (!ok) {
      fmt_str(err, n, "out of memory: %lu bytes (--mem or 'memory') do not "
              "hold this render, not even with maps of %d and shadow buffers "
              "of %d texels a face and %d segments around curved "
              "primitives", o->mem ? o->mem : held, t.q.zem, t.q.shadow,
              t.q.tess);
      return 0;
    }
  }
  r->st.reduced = k;
  r->st.planned = plan.planned; r->st.est_bytes = plan.est_bytes;
  r->st.est_asked = plan.est_asked; r->st.zem_est_asked = plan.zem_est_asked;
  r->st.zem_planned = plan.zem_planned; r->st.lean_planned = plan.lean_planned;
  r->st.shadow_planned = plan.shadow_planned;
  r->st.zem_asked = o->q.zem;
  r->st.shadow_asked = o->q.shadow;
  r->st.tess_asked = o->q.tess;
  r->st.peak_tries = held;
  return ok;
}
