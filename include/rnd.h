/*
** rnd.h -- the renderer: plan, passes and final image (rnd_*).
**
** Passes (doc/DESIGN.txt section 3): 0 plan, 1 environment maps, 2 per light
** shadow buffer (+ light pass), 3 camera visibility and shading,
** 4 display.  All state travels in one rnd_ctx.
*/
#ifndef RND_H
#define RND_H

#include "scn.h"
#include "tess.h"
#include "rast.h"
#include "zem.h"
#include "gat.h"
#include "lp.h"

enum { RND_P_TESS, RND_P_ZEM, RND_P_SHADOW, RND_P_LIGHT, RND_P_VIS,
       RND_P_SHADE, RND_P_NUM };

struct rnd_ctx;
struct pm_set;
struct rcv_buf;

typedef struct rnd_opts {
  int w, h;               /* image size                                  */
  scn_quality q;          /* quality knobs in force                      */
  int effects;            /* SCN_FX_* in force                           */
  int progress;           /* 1: progress line on the screen (pass, per
                             cent, time left; plat_progress)             */
  unsigned long progress_us;  /* ... once a render has taken this long
                             (main: 1 s, ZBEM_PROGRESS_AFTER ms)          */
  const char *dump;       /* non-NULL: write every buffer as PREFIX-*.pcx  */
  unsigned long mem;      /* memory budget, bytes (plat_budget); 0: none but
                             the platform's.  The maps are sized to fit
                             by an estimate; when a render does not fit
                             even so, it is done again coarser (rnd_render) */
  int keep_refl;          /* 1: keep the reflected light apart too (r->refl;
                             tgt.c's error estimate)                    */
  int lean;               /* set by rnd_render (callers need not): free
                             what a map can make again (zem.h lean)    */
  int batch;              /* > 0: maps in a batch of the light passes,
                             forced (main: ZBEM_BATCH, for tests); 0: as
                             the memory plan chooses (mem.h)          */
  /* non-NULL: shown the picture so far (r->rgb, r->mat) as it renders:
  ** after the visibility pass, every eighth of the rows while a light is
  ** shaded, after each light and after the reflected light (DOS /v).
  ** Returns 1 if it showed it.  Its time is left out of the pass times
  ** (st.us_preview). */
  int (*preview)(void *ctx, const struct rnd_ctx *r);
  void *preview_ctx;
} rnd_opts;

typedef struct rnd_stats {
  unsigned long us[RND_P_NUM];   /* microseconds per pass                */
  unsigned long tris, dropped, spans, edgeon;
  unsigned long pixels;          /* pixels covered by a surface          */
  unsigned long shadow_faces, shadow_faces_skipped, shadow_writes;
  unsigned long shadow_tests;
  unsigned long shadow_exact, shadow_blocked;  /* exact edge tests, in shadow */
  int shadow_n0, shadow_n1;      /* least and largest face size used     */
  int shadow_auto;               /* 1: chosen from the image (no -q shadow) */
  int lights_used;
  int maps_built;                /* environment maps built               */
  unsigned long mirror_pixels, mirror_misses;
  unsigned long mirror_fast;     /* ... of them by their block's triangle (mir.h) */
  unsigned long mirror_cast;     /* ... of them traced on the mesh (mir.h) */
  unsigned long mirror_cast_refl; /* reflectors whose pixels were (mir.h) */
  unsigned long gather_points;   /* points that gather reflected light    */
  unsigned long gather_asked;    /* map lookups they made                 */
  unsigned long gather_lit;      /* maps with deposits (gat.h)           */
  int rcv;                       /* the eye's buffer (rcv.h): 1 used, 0 not,
                                    -1 dropped for memory (the maps lit) */
  unsigned long rcv_splats, rcv_pixels, rcv_missed;  /* its deposits, the
                                    pixels they took, those none took    */
  unsigned long overflows;       /* fx_overflows at the end              */
  unsigned long previews, us_preview;  /* pictures o.preview showed, time */
  int reduced;                   /* budget: times the render was made coarser */
  int zem_asked, shadow_asked;   /* face sizes asked for (o.q) ...          */
  int tess_asked;                /* ... and segments                       */
  unsigned long peak_tries;      /* bytes the attempts that did not fit held */
  int planned;                   /* budget: 1 when the estimate before the
                                    first map chose smaller maps or lean ones */
  int zem_est_asked;             /* the face size the estimate started from */
  int zem_planned, lean_planned; /* what it chose (the first attempt's)     */
  int shadow_planned;            /* ... and the shadow face size, 0: as asked */
  unsigned long est_bytes;       /* its estimate of the peak (chosen ones)   */
  unsigned long est_asked;       /* ... and of the size it started from      */
  int batch_maps;                /* the most maps a batch of the light passes
                                    took (mem.h) ...                       */
  int batches;                   /* ... and the batches they made          */
  lp_stats lp;                   /* the light pass's adaptive sampling   */
} rnd_stats;

/* Near plane of the shadow cubes' faces: 1/2048 of the canonical box (q
** keeps >= 2^-13). */
#define RND_SHADOW_NEAR (FX_ONE / 64)

typedef struct rnd_mirror {  /* a camera pixel that shows a reflection      */
  long o;                /* pixel index                                  */
  v3 H;                  /* what the reflected eye ray hits              */
  v3 nh;                 /* unit normal there, towards the mirror        */
  int tri;               /* its triangle, -1: the ray left the scene     */
  fx ks;                 /* the mirror's reflectance                     */
  fx E[3];               /* irradiance gathered at H                     */
} rnd_mirror;

typedef struct rnd_ctx {
  const scn_scene *s;
  rnd_opts o;             /* as given, but while it renders with o.q.aa >
                             1 o.w, o.h are the samples' (aa times the
                             picture's): zq, ztri, the mirror pixels stay
                             at that size, rgb and mat end at the
                             picture's, box-filtered (rnd.c aa_finish)  */
  tess_mesh mesh;
  rast_view cam;
  zb_i32 *zq;             /* w*h camera depth q (2.30), 0: nothing     */
  int *ztri;              /* w*h triangle seen, -1: background         */
  fx *rgb;                /* w*h*3 linear radiance, internal units     */
  short *mat;             /* w*h material, -1: background              */
  fx *refl;               /* w*h*3 the part of rgb that is reflected light
                             (maps' and flat mirrors'), on non-mirror
                             pixels; NULL unless o.keep_refl          */
  fx *kdpi;               /* per material: kd / pi (3 channels)        */
  zem_map *maps;          /* one per reflector (mesh.nrefl)            */
  gat_index gat;          /* the maps a lookup asks (after the light)  */
  rnd_mirror *mir;        /* mirror pixels                             */
  int *shn;               /* each light's shadow face size (rnd.c
                             shadow_size), chosen once from the image  */
  struct pm_set *pm;      /* planar reflectors (pm.h), NULL: none       */
  struct rcv_buf *rcv;    /* reflected light at the eye's pixels (rcv.h,
                             quality recv=screen), NULL: the maps'       */
  int *tadj;              /* triangles' edge neighbours (shd_adjacency) */
  long nmir;
  unsigned long bt_map;   /* the memory plan's estimate of a whole map, 0:
                             no estimate, one batch (mem.h batches) ...   */
  unsigned long bt_more;  /* ... of what a batch's light passes add ...  */
  unsigned long bt_mir;   /* ... and of the mirror pixels (r->mir)       */
  rnd_stats st;
  unsigned long t_start;  /* plat_us() at the start (progress line)     */
  int shown;              /* the progress line was printed: its pass and
                             per cent (rnd.c progress), 0: never       */
  unsigned long pv_lap;   /* preview time since the last pass lap, us  */
  int dump_failed;        /* a --dump file could not be written: the run
                             fails (said once, on the console)         */
} rnd_ctx;

/* Renders s with options o into r (buffers allocated; rnd_free frees).
** 0 on failure with a message in err.  Under a memory budget (o.mem, or
** the platform's memory) the maps' face size and lean maps are chosen
** before the first map is built from an estimate of the peak (mem.h;
** r->st.planned, est_bytes); a render that does not fit even so is
** started again with lean maps, then coarser environment maps and
** shadow buffers (r->o.q holds what was used, r->st.reduced how many
** steps); it fails for memory only when the coarsest does not fit
** either. */
int rnd_render(rnd_ctx *r, const scn_scene *s, const rnd_opts *o,
               char *err, int n);
void rnd_free(rnd_ctx *r);
/* For the passes in modules of their own (shade.c): the picture so far
** to o.preview, timed apart; the progress line (stage 3: shading light
** st.lights_used, y of h rows done). */
void rnd_preview(rnd_ctx *r);
void rnd_progress(rnd_ctx *r, int stage, long y, long h);

#endif
