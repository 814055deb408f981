/*
** main.c -- the zbem command line.  The only file that decides the exit
** status: 0 done, 1 failed (I/O, memory), 2 bad input or usage.
*/
#include "rnd.h"
#include "pm.h"
#include "pal.h"
#include "img.h"
#include "knob.h"
#include "tgt.h"
#include "plat.h"
#include "fmt.h"
#include "dec.h"

static const char *const usage[] = {
"usage: zbem [options] SCENE.nff\n",
"  -o FILE         output image, format by extension: .png .pcx .bmp .ppm\n",
"                  (default: SCENE's name with .png, in the current folder)\n",
"  -s WxH          image size (default: the scene's resolution); at most\n",
"                  1024 a side, and within what the view's angle allows\n",
"  -q KEY=VALUE    quality knob, repeatable: shadow=N (1..4096; under 16 the\n",
"                  shadows are lost: warned) zem=N (1..1024; under 16 the\n",
"                  mirror's image and caustic: warned) filter=N (0..8)\n",
"                  tess=N (3..1024 segments around every curved surface;\n",
"                  0, the default: adaptive) tesserr=DEG (0.1..45, default\n",
"                  2: adaptive facets' normals differ by at most DEG on a\n",
"                  concave mirror, 6 DEG elsewhere; fewer where facets\n",
"                  would be under a pixel or a light sample) curv=on|off\n",
"                  palette=ramps|median dither=on|off\n",
"                  lpstep=N (1..8: the light pass's finest block, texels)\n",
"                  lpadapt=on|off (off: a sample every lpstep-th texel)\n",
"                  planar=exact|zem (flat mirrors: mirror images or maps)\n",
"                  shade=fast|exact (fast: direct light interpolated in\n",
"                  4x4 pixel blocks where proven safe; exact: per pixel)\n",
"                  mirgrid=on|off (off: every curved-mirror pixel walks its map)\n"
"                  mirtrace=auto|map (auto: a mirror whose few pixels cost less\n"
"                  traced on the mesh than its map are; map: every one by its map)\n",
"                  recv=screen|map (reflected light at the pixels, or from\n",
"                  the maps' texels)\n",
"                  aa=N (1..4: N x N samples a pixel, antialiased; the\n",
"                  picture then at most 1024/N a side)\n",
"                  preset=low|default|high|best (sets shadow zem tess\n",
"                  tesserr filter lpstep together; later knobs override)\n",
"                  err=P (0.001..0.5: presets from low on until two in a\n",
"                  row differ by at most P; the finer is kept)\n",
"  --effects LIST  comma-separated: shadows,caustics,reflections,highlights\n",
"                  (or all, none); replaces the scene's effects\n",
"  --raw FILE.pfm  also write the linear radiance as PFM\n",
"  --mem SIZE      memory budget (16M, 512K, bytes; default 16M hosted, the\n",
"                  XMS found on DOS); a render that does not fit is made\n",
"                  coarser, with a warning (scene: memory SIZE)\n",
"  --stats         per-pass times, counts, peak memory, overflows on stderr\n",
"  --dump PREFIX   write every buffer as a grey PCX: PREFIX-shadowL-F.pcx\n",
"                  (depth), PREFIX-zemlistR-F.pcx (list length) and\n",
"                  PREFIX-zemlightR-F.pcx (reflected light) per face F\n",
"  --show, /v      show the picture on the screen as it renders, then the\n",
"                  finished one (DOS: VGA mode 13h; a key returns to text)\n",
"  --quiet         no warnings, no progress, no 'wrote' line\n",
"  --help          this text\n",
"exit status: 0 written; 1 out of memory or a file not written (every\n",
"  existing file left as it was); 2 bad input (scene, option or size)\n",
  0
};

static void print_usage(int to_err)
{
  int i;
  for (i = 0; usage[i]; i++) (to_err ? plat_err : plat_out)(usage[i]);
}

typedef struct cli {
  const char *scene, *out, *raw, *dump;
  int w, h, stats, quiet, effects, show;
  int kind;                      /* IMG_* of out                      */
  unsigned long fail_alloc;      /* test hook: fail the Nth allocation */
  unsigned long mem;             /* --mem SIZE, 0: not given          */
  const char *qkv[32];
  int nq;
} cli;

static int parse_size(const char *s, int *w, int *h)
{
  long a = 0, b = 0;
  int i = 0;
  if (s[i] < '0' || s[i] > '9') return 0;
  while (s[i] >= '0' && s[i] <= '9' && a < 100000) a = a * 10 + (s[i++] - '0');
  if (s[i] != 'x' && s[i] != 'X') return 0;
  i++;
  if (s[i] < '0' || s[i] > '9') return 0;
  while (s[i] >= '0' && s[i] <= '9' && b < 100000) b = b * 10 + (s[i++] - '0');
  if (s[i] || a < 1 || b < 1 || a > ZB_MAX_RES || b > ZB_MAX_RES) return 0;
  *w = (int)a; *h = (int)b;
  return 1;
}

static int streq(const char *a, const char *b)
{
  while (*a && *a == *b) { a++; b++; }
  return *a == *b;
}

static int bad(const char *msg, const char *arg)
{
  fmt_err("zbem: %s '%s'\n", msg, arg);
  print_usage(1);
  return 2;
}

static int parse_args(cli *c, int argc, char **argv)
{
  int i;
  c->scene = c->out = c->raw = c->dump = 0;
  c->w = c->h = 0; c->stats = c->quiet = 0; c->effects = -1; c->nq = 0;
  c->fail_alloc = 0; c->mem = 0;
  c->show = 0;
  for (i = 1; i < argc; i++) {
    const char *a = argv[i];
    int more = i + 1 < argc;
    if (streq(a, "--help") || streq(a, "-h")) { print_usage(0); return 1; }
    else if (streq(a, "-o") && more) c->out = argv[++i];
    else if (streq(a, "--raw") && more) c->raw = argv[++i];
    else if (streq(a, "--dump") && more) c->dump = argv[++i];
    else if (streq(a, "-s") && more) {
      if (!parse_size(argv[++i], &c->w, &c->h)) {
        fmt_err("zbem: -s %s: bad size; accepted: WxH, each from 1 to %d "
                "(e.g. -s 320x200)\n", argv[i], ZB_MAX_RES);
        return 2;
      }
    } else if (streq(a, "-q") && more) {
      if (c->nq >= 32) return bad("too many -q", argv[i + 1]);
      c->qkv[c->nq++] = argv[++i];
    } else if (streq(a, "--effects") && more) {
      char w[40];
      c->effects = knob_parse_effects(argv[++i], w, (int)sizeof w);
      if (c->effects < 0) {
        fmt_err("zbem: --effects %s: %s%s%s; accepted, comma-separated: %s\n",
                argv[i], w[0] ? "unknown effect '" : "an empty word", w,
                w[0] ? "'" : "", KNOB_WORDS);
        return 2;
      }
    } else if (streq(a, "--mem") && more) {
      const char *p = argv[++i];
      long len = 0;
      while (p[len]) len++;
      if (!dec_size(p, len, &c->mem)) {
        fmt_err("zbem: --mem %s: not a size; accepted: bytes, or with K, M or "
                "G, from 1 to below 4G (e.g. --mem 16M)\n", p);
        return 2;
      }
    } else if (streq(a, "--stats")) c->stats = 1;
    else if (streq(a, "--quiet")) c->quiet = 1;
    else if (streq(a, "--show") || streq(a, "/v") || streq(a, "/V")) c->show = 1;
    else if (streq(a, "--fail-alloc") && more) {   /* test hook, undocumented */
      const char *p = argv[++i];
      while (*p >= '0' && *p <= '9') c->fail_alloc = c->fail_alloc * 10 + (unsigned long)(*p++ - '0');
    }
    else if (a[0] == '-' && a[1]) return bad("unknown option or missing value", a);
    else if (c->scene) return bad("more than one scene", a);
    else c->scene = a;
  }
  if (!c->scene) { fmt_err("zbem: no scene given\n"); print_usage(1); return 2; }
  return 0;
}

/* SCENE path -> its file name with .png, in the current folder
** (plat_alloc'ed, never cut short); NULL: out of memory. */
static char *default_out(const char *scene)
{
  const char *b = scene, *p;
  unsigned long n = 0;
  long k = 0, dot = -1;
  char *buf;
  for (p = scene; *p; p++) if (*p == '/' || *p == '\\' || *p == ':') b = p + 1;
  for (p = b; *p; p++) n++;
  buf = (char *)plat_alloc(n + 5);
  if (!buf) return 0;
  for (p = b; *p; p++, k++) { buf[k] = *p; if (*p == '.') dot = k; }
  if (dot > 0) k = dot;
  buf[k++] = '.'; buf[k++] = 'p'; buf[k++] = 'n'; buf[k++] = 'g'; buf[k] = 0;
  return buf;
}

/* An output that cannot be written is refused before any work: a
** folder in its place, or a folder that takes no new file (missing,
** read-only, full of names).  what: "" or the option's name. */
static int out_refused(const char *path, const char *what)
{
  if (plat_kind(path) == PLAT_DIR)
    fmt_err("zbem: %s%s: is a folder, not a file\n", what, path);
  else if (!plat_can_create(path))
    fmt_err("zbem: %s%s: cannot create a file in its folder%s%s\n", what,
            path, plat_why()[0] ? ": " : "", plat_why());
  else return 0;
  return 1;
}

/* Output names: formats by extension (2: bad usage), then each one
** writable (1: not).  c->out gets the default name if none was given. */
static int check_outputs(cli *c, char **outbuf)
{
  *outbuf = 0;
  if (!c->out) {
    c->out = *outbuf = default_out(c->scene);
    if (!c->out) { fmt_err("zbem: out of memory\n"); return 1; }
  }
  c->kind = img_kind(c->out);
  if (c->kind == IMG_UNKNOWN || c->kind == IMG_PFM) {
    fmt_err("zbem: -o %s: unknown image format; the name must end in .png, "
            ".pcx, .bmp or .ppm\n", c->out);
    return 2;
  }
  if (c->raw && img_kind(c->raw) != IMG_PFM) {
    fmt_err("zbem: --raw %s: the radiance is written as PFM only; the name "
            "must end in .pfm\n", c->raw);
    return 2;
  }
  if (out_refused(c->out, *outbuf ? "" : "-o ") ||
      (c->raw && out_refused(c->raw, "--raw ")))
    return 1;
  if (c->dump && !plat_can_create(c->dump)) {
    fmt_err("zbem: --dump %s: cannot create a file in its folder%s%s\n",
            c->dump, plat_why()[0] ? ": " : "", plat_why());
    return 1;
  }
  return 0;
}

/* The view fits the renderer (rast_setup: field of view below 179
** degrees, the guard band's slopes below 10) for a w x h picture? */
static int view_fits(fx angle, int w, int h)
{
  rast_view v;
  return rast_setup(&v, v3_make(0, 0, 0), v3_make(0, 0, FX_ONE),
                    v3_make(0, FX_ONE, 0), angle, w, h, FX_ONE);
}

/* A view the renderer cannot take is bad input (2), said before any
** work: the widest picture of that height if there is one (then the
** width is to blame: -s or 'resolution'), else the angle. */
static int check_view(const cli *c, const scn_scene *s, int w, int h)
{
  int lo = 0, hi = ZB_MAX_RES;            /* widest fitting width: lo */
  char at[300];
  if (view_fits(s->angle, w, h)) return 0;
  while (lo < hi) {
    int mid = (lo + hi + 1) / 2;
    if (view_fits(s->angle, mid, h)) lo = mid; else hi = mid - 1;
  }
  if (s->angle_line)
    fmt_str(at, (int)sizeof at, "%s:%d", c->scene, s->angle_line);
  else
    fmt_str(at, (int)sizeof at, "the default");
  if (c->w && lo > 0)
    fmt_err("zbem: -s %dx%d: too wide for the view's angle %F (%s): at most "
            "%dx%d\n", w, h, s->angle, at, lo, h);
  else if (c->w)
    fmt_err("zbem: -s %dx%d: the view's angle %F (%s) is too wide for a "
            "picture %d pixels tall\n", w, h, s->angle, at, h);
  else if (lo > 0)
    fmt_err("%s:%d: resolution %dx%d too wide for angle %F: at most %dx%d "
            "near 'resolution'\n", c->scene, s->res_line, w, h, s->angle, lo,
            h);
  else
    fmt_err("%s:%d: angle %F too wide for a picture %d pixels tall (the "
            "widest is about 165) near 'angle'\n", c->scene, s->angle_line,
            s->angle, h);
  return 2;
}

/* --stats: the entries the maps kept after the light pass (mem_compact). */
static void print_kept(const rnd_ctx *r)
{
  int i;
  unsigned long built = 0, kept = 0;
  for (i = 0; i < r->mesh.nrefl; i++)
    if (r->maps[i].compact && r->maps[i].nent) {
      built += (unsigned long)r->maps[i].nent - 1;
      kept += (unsigned long)r->maps[i].nkept;
    }
  if (built)
    fmt_err("  after the light pass: %lu of the maps' %lu entries kept for "
            "the lookups (%lu%%), the rest freed\n", kept, built, kept * 100 / built);
  if (r->st.batches > 1)
    fmt_err("  light passes: the maps in %d batches of up to %d (%s), only one "
            "batch's whole at a time; each light's shadow buffer made again "
            "for each\n", r->st.batches, r->st.batch_maps,
            r->o.batch > 0 ? "forced: ZBEM_BATCH" : "the memory plan's");
  else if (r->st.batches)
    fmt_err("  light passes: the maps in 1 batch, all whole at once\n");
}

/* --stats: the memory plan made before the first attempt (rnd.c), and
** the retries when it was short. */
static void print_plan(const rnd_ctx *r)
{
  const rnd_stats *st = &r->st;
  if (st->est_bytes) {
    fmt_err("  memory: estimated before the first attempt: %lu bytes with "
            "environment maps of %d texels a face%s", st->est_bytes,
            st->planned ? st->zem_planned : st->zem_est_asked,
            st->planned && st->lean_planned ? ", lean" : "");
    if (st->shadow_planned)
      fmt_err(", shadow buffers of %d (not %d)", st->shadow_planned, st->shadow_asked);
    fmt_err(" (%lu with %d%s)%s\n", st->est_asked, st->zem_est_asked,
            st->planned ? "" : " as asked", st->planned ? ": chosen to fit" : "");
  }
  if (st->reduced)    /* (shadow or segments 0: sized automatically) */
    fmt_err("  memory: reduced %d times to fit (the attempts held up to %lu bytes): lean maps, "
            "environment maps %d -> %d texels a face (%lu%% of the texels), shadow buffers "
            "%d -> %d, segments %d -> %d\n", st->reduced, st->peak_tries, st->zem_asked,
            r->o.q.zem, 100UL * (unsigned long)r->o.q.zem * (unsigned long)r->o.q.zem /
            ((unsigned long)st->zem_asked * (unsigned long)st->zem_asked),
            st->shadow_asked, r->o.q.shadow, st->tess_asked, r->o.q.tess);
}

/* The light pass's adaptive sampling: samples by block side, splits by
** reason. */
static void print_lp(const rnd_ctx *r)
{
  static const char *why[LP_NWHY] = {
    "edge", "receiver", "fold", "jump", "mirror", "footprint" };
  const lp_stats *st = &r->st.lp;
  int k;
  if (!r->o.q.lpadapt || !st->evals) return;
  fmt_err("  light pass blocks: %lu rays traced, %lu of them split further; "
          "%lu lit cells\n    samples by side:", st->evals, st->wasted, st->cells);
  for (k = LP_NLEV - 1; k >= 0; k--)
    if (st->lev[k]) fmt_err(" %d: %lu", r->o.q.lpstep << k, st->lev[k]);
  fmt_err("\n    splits:");
  for (k = 0; k < LP_NWHY; k++) fmt_err(" %s %lu", why[k], st->why[k]);
  fmt_err("\n");
}

/* The environment maps and the mirror pixels; reflected-light
** gathering: the map lookups made and those spared (gat.h: the map
** holds no light on the point's surface). */
static void print_maps(const rnd_stats *st)
{
  fmt_err("  environment maps: %d built; mirror pixels %lu (%lu left the "
          "scene; %lu on their 4x4 block's corner hits)\n", st->maps_built,
          st->mirror_pixels, st->mirror_misses, st->mirror_fast);
  if (st->mirror_cast_refl)
    fmt_err("  mirror pixels traced on the mesh, not a map (mirtrace=auto): "
            "%lu, of %lu reflectors (the others' by their maps)\n",
            st->mirror_cast, st->mirror_cast_refl);
  if (!st->gather_points) return;
  fmt_err("  gathering: %lu points, %lu maps with light, %lu lookups (%lu "
          "spared: no light on the point's surface)\n", st->gather_points,
          st->gather_lit, st->gather_asked,
          st->gather_points * st->gather_lit - st->gather_asked);
  if (st->rcv)
    fmt_err("  reflected light at the pixels (recv=screen): %lu deposits "
            "into %lu pixels, %lu on none seen%s\n", st->rcv_splats,
            st->rcv_pixels, st->rcv_missed,
            st->rcv < 0 ? "; dropped for memory: the maps' light instead" : "");
}

static void print_stats(const cli *c, const rnd_ctx *r, const pal_image *im,
                        unsigned long us_pal, unsigned long us_write)
{
  static const char *names[RND_P_NUM] = {
    "tessellate", "environment maps", "shadow buffers", "light pass",
    "visibility", "shading" };
  const rnd_stats *st = &r->st;
  unsigned long tot = us_pal;
  int i;
  fmt_err("zbem: %s %dx%d: %lu triangles (%lu degenerate dropped), "
          "%d lights, %d reflectors\n", c->scene, r->o.w, r->o.h, st->tris,
          st->dropped, r->s->nlights, r->mesh.nrefl);
  fmt_err("  triangles: %ld sphere, %ld cone, %ld polygon, %ld patch, %ld "
          "dish, %ld cap (tess %s)\n", r->mesh.nclass[SCN_SPHERE],
          r->mesh.nclass[SCN_CONE], r->mesh.nclass[SCN_POLY],
          r->mesh.nclass[SCN_PATCH], r->mesh.nclass[SCN_DISH],
          r->mesh.nclass[SCN_CAP], r->o.q.tess ? "uniform" : "adaptive");
  for (i = 0; i < RND_P_NUM; i++) {
    fmt_err("  pass %-17s %8lu us\n", names[i], st->us[i]);
    tot += st->us[i];
  }
  fmt_err("  pass %-17s %8lu us\n", "palette", us_pal);
  fmt_err("  total (no file I/O)    %8lu us; writing %lu us\n", tot, us_write);
  if (r->o.q.aa > 1)
    fmt_err("  camera: aa %d: %dx%d samples, %lu spans, %lu edge-on skipped, "
            "%lu samples covered\n", r->o.q.aa, r->o.w * r->o.q.aa,
            r->o.h * r->o.q.aa, st->spans, st->edgeon, st->pixels);
  else
    fmt_err("  camera: %lu spans, %lu edge-on skipped, %lu pixels covered\n",
            st->spans, st->edgeon, st->pixels);
  fmt_err("  shadows: %lu faces built, %lu skipped, %lu texel writes, "
          "%lu tests\n", st->shadow_faces, st->shadow_faces_skipped,
          st->shadow_writes, st->shadow_tests);
  if (st->shadow_n1)
    fmt_err("  shadow faces %d..%d texels (%s); %lu exact edge tests, %lu "
            "in shadow\n", st->shadow_n0, st->shadow_n1,
            st->shadow_auto ? "chosen from the image" : "-q shadow",
            st->shadow_exact, st->shadow_blocked);
  print_lp(r);
  print_maps(st);
  print_kept(r);
  for (i = 0; i < r->mesh.nrefl; i++) {
    const zem_map *z = &r->maps[i];
    unsigned long texels = z->texels, used = z->used;
    int k;
    if (z->planar) {
      fmt_err("  reflector %d (line %d): planar, exact (planar reflector %d "
              "below)\n", i, r->s->prims[z->prim].line, r->pm->refl_group[i]);
      continue;
    }
    fmt_err("  reflector %d (line %d): ", i, r->s->prims[z->prim].line);
    if (r->mesh.refl_nprims[i] > 1)
      fmt_err("a surface of %d primitives, ", r->mesh.refl_nprims[i]);
    fmt_err("map %dx%dx6, %lu texels built, %lu "
            "entries, list mean %lu.%02lu max %lu\n", z->n, z->n, texels,
            z->nent ? (unsigned long)z->nent - 1 : 0UL,
            used ? (z->nent - 1) / used : 0UL,
            used ? ((z->nent - 1) % used) * 100 / used : 0UL, z->maxlist);
    fmt_err("    light pass: %lu lit mirror texels, %lu deposits, %lu lost; "
            "traces %lu, steps %lu; %lu light faces skipped as hidden\n",
            z->lit, z->deposits, z->lost, z->traces, z->steps, z->hidden);
    for (k = 0; k < 3; k++)
      fmt_err("    flux %c: deposited / reaching the mirror = %F\n",
              "rgb"[k], zem_acc_ratio(&z->flux_dep[k], &z->flux_in[k]));
  }
  pm_report(r);
  if (st->previews)
    fmt_err("  preview: %lu pictures shown as it rendered, %lu us (not in "
            "the pass times)\n", st->previews, st->us_preview);
  fmt_err("  palette: %d colours\n", im->ncolors);
  fmt_err("  memory: peak %lu bytes", plat_peak());
  if (r->o.mem) fmt_err(" of a budget of %lu", r->o.mem);
  fmt_err("\n");
  print_plan(r);
  fmt_err("  overflows: %lu\n", st->overflows);
}

/* --show, /v: the picture as it renders (rnd_opts.preview), through the
** fixed ramps palette (no fitting, no dither: fast); off for good when
** there is no screen or no memory for it. */
typedef struct show_ctx { pal_input *pin; int off; } show_ctx;

static int show_preview(void *ctx, const rnd_ctx *r)
{
  show_ctx *v = (show_ctx *)ctx;
  pal_image im;
  if (v->off) return 0;
  v->pin->rgb = r->rgb;
  v->pin->mat = r->mat;
  if (!pal_make(v->pin, PAL_RAMPS, 0, &im)) { v->off = 1; return 0; }
  if (!plat_show(im.idx, im.w, im.h, &im.dac[0][0])) v->off = 1;
  pal_free(&im);
  return !v->off;
}

/* Where knob key got its value: the last -q that set it, else the
** scene's last 'quality' statement (buf: n bytes). */
static const char *knob_from(const cli *c, const scn_scene *s,
                             const char *key, char *buf, int n)
{
  int i, k;
  for (i = c->nq - 1; i >= 0; i--) {
    for (k = 0; key[k] && c->qkv[i][k] == key[k]; k++) {}
    if (!key[k] && c->qkv[i][k] == '=') {
      fmt_str(buf, n, "zbem: -q %s", c->qkv[i]);
      return buf;
    }
  }
  fmt_str(buf, n, "%s:%d", c->scene, s->q_line);
  return buf;
}

/* Face sizes that lose the light they are for: a warning (the knob is
** still obeyed: tests and experiments use tiny maps). */
static void warn_small(const cli *c, const scn_scene *s, const rnd_opts *o)
{
  char at[300];
  if (o->q.shadow > 0 && o->q.shadow < KNOB_SHADOW_MIN &&   /* 0: chosen */
      (o->effects & (SCN_FX_SHADOWS | SCN_FX_CAUSTICS)))
    fmt_err("%s: warning: shadow %d: a shadow buffer under %d texels a face "
            "cannot resolve the shadows or the caustics (default: chosen "
            "from the image, at least %d)\n",
            knob_from(c, s, "shadow", at, (int)sizeof at), o->q.shadow,
            KNOB_SHADOW_MIN, ZB_SHADOW_AUTO_MIN);
  if (o->q.zem < KNOB_ZEM_MIN &&
      (o->effects & (SCN_FX_REFLECTIONS | SCN_FX_CAUSTICS)))
    fmt_err("%s: warning: zem %d: an environment map under %d texels a face "
            "loses the mirror's image and its caustic (default %d)\n",
            knob_from(c, s, "zem", at, (int)sizeof at), o->q.zem,
            KNOB_ZEM_MIN, ZB_DEF_ZEM);
}

/* aa N renders N x N samples a pixel: the samples' picture must be a
** view the renderer takes, at most ZB_MAX_RES a side: 2, said, if not. */
static int check_aa(const cli *c, const scn_scene *s, const rnd_opts *o)
{
  int a = o->q.aa;
  char at[300];
  if (a <= 1) return 0;
  knob_from(c, s, "aa", at, (int)sizeof at);
  if (o->w <= ZB_MAX_RES / a && o->h <= ZB_MAX_RES / a) {
    if (view_fits(s->angle, o->w * a, o->h * a)) return 0;
    fmt_err("%s: aa %d: the view's angle %F does not fit its %dx%d samples "
            "(try aa 1)\n", at, a, s->angle, o->w * a, o->h * a);
    return 2;
  }
  fmt_err("%s: aa %d renders %dx%d samples for the %dx%d picture, more than "
          "the %d a side the renderer takes: with aa %d at most %dx%d "
          "pixels (or a smaller aa)\n", at, a, o->w * a, o->h * a, o->w, o->h, ZB_MAX_RES, a, ZB_MAX_RES / a,
          ZB_MAX_RES / a);
  return 2;
}

/* Maps a batch of the light passes, forced: the environment's
** ZBEM_BATCH (digits only, 1 to 10^6; anything else: 0, as the memory plan
** chooses, mem.h).  Undocumented for users: test/batch.sh compares the
** images of one batch and of many with it. */
static int batch_forced(void)
{
  const char *e = plat_env("ZBEM_BATCH");
  long n = 0;
  if (!e || !*e) return 0;
  for (; *e; e++) {
    if (*e < '0' || *e > '9' || n > 1000000L) return 0;
    n = n * 10 + (*e - '0');
  }
  return n <= 1000000L ? (int)n : 0;
}

/* Scene, -q knobs and view: 0, or the exit status (the message said). */
/* When the progress line starts, in microseconds: 1 s, or the
** environment's ZBEM_PROGRESS_AFTER in milliseconds (hosted) (digits only, at most
** 10^6; tests set 0, so that they do not depend on the machine's speed). */
static unsigned long progress_after(void)
{
  const char *e = plat_env("ZBEM_PROGRESS_AFTER");
  unsigned long ms = 0;
  if (!e || !*e) return 1000000UL;
  for (; *e; e++) {
    if (*e < '0' || *e > '9' || ms > 1000000UL) return 1000000UL;
    ms = ms * 10 + (unsigned long)(*e - '0');
  }
  return ms > 1000000UL ? 1000000UL : ms * 1000UL;
}

static int load(const cli *c, scn_scene *s, rnd_opts *o)
{
  char err[512];
  int i;
  if (!scn_load(s, c->scene, err, (int)sizeof err)) {
    fmt_err("%s\n", err);
    return s->oom ? 1 : 2;             /* memory is not the input's fault */
  }
  o->q = s->q;
  for (i = 0; i < c->nq; i++)
    if (!knob_set_quality(&o->q, c->qkv[i], err, (int)sizeof err)) {
      fmt_err("zbem: -q %s: %s\n", c->qkv[i], err);
      return 2;
    }
  o->effects = c->effects >= 0 ? c->effects : s->effects;
  o->w = c->w ? c->w : s->resx;
  o->h = c->h ? c->h : s->resy;
  o->progress = !c->quiet && plat_err_tty();
  o->progress_us = progress_after();
  o->keep_refl = 0;                     /* tgt_render asks for it */
  o->batch = batch_forced();
  o->dump = c->dump;
  /* ZB_DEF_MEM 0 (ZBEM.COM): the arena the platform found, so that the
  ** budget, --stats and the warnings say what it is */
  o->mem = c->mem ? c->mem : o->q.mem ? o->q.mem
         : ZB_DEF_MEM ? ZB_DEF_MEM : plat_memory();
  if (s->ntransparent && !c->quiet)
    fmt_err("%s:%d: warning: %d surface%s with T > 0 (the first here): "
            "transmission is not simulated, treated as opaque\n", c->scene,
            s->t_line, s->ntransparent, s->ntransparent > 1 ? "s" : "");
  if (!c->quiet) warn_small(c, s, o);
  i = check_view(c, s, o->w, o->h);
  return i ? i : check_aa(c, s, o);
}

/* The palette's input: materials' display colours (kd, or ks for a
** pure mirror), background, exposure.  0: out of memory. */
static int palette_input(const scn_scene *s, const rnd_opts *o,
                         pal_input *pin, fx (**matcol)[3])
{
  int i, k;
  *matcol = (fx (*)[3])plat_alloc((unsigned long)(s->nmats + 1) * sizeof **matcol);
  if (!*matcol) return 0;
  for (i = 0; i < s->nmats; i++) {
    int grey = s->mats[i].kd[0] == 0 && s->mats[i].kd[1] == 0 && s->mats[i].kd[2] == 0;
    for (k = 0; k < 3; k++) (*matcol)[i][k] = grey ? s->mats[i].ks : s->mats[i].kd[k];
  }
  pin->w = o->w; pin->h = o->h; pin->rgb = 0; pin->mat = 0;
  pin->matcol = (const fx (*)[3])*matcol; pin->nmats = s->nmats;
  for (i = 0; i < 3; i++) pin->bgcol[i] = s->bg[i];
  pin->exposure = s->exposure; pin->rad_log2 = s->rad_log2;
  return 1;
}

/* Every output of the run (the --dump files are pending already) as
** new files, then all put in place together (plat_commit); any failure
** removes them all and leaves every existing file as it was. */
static int write_outputs(const cli *c, const rnd_ctx *r, const pal_image *im)
{
  char err[512];
  if (r->dump_failed) { plat_discard(); return 1; }
  if (!img_write_pal(c->out, c->kind, im, err, (int)sizeof err) ||
      (c->raw && !img_write_pfm(c->raw, r->o.w, r->o.h, r->rgb,
                                r->s->rad_log2, err, (int)sizeof err))) {
    fmt_err("zbem: %s\n", err);
    plat_discard();
    return 1;
  }
  if (!plat_commit(err, (int)sizeof err)) {
    if (err[0])
      fmt_err("zbem: %s: cannot put the new file in its place; it is as it "
              "was\n", err);
    else
      fmt_err("zbem: an output file failed; no file was written\n");
    return 1;
  }
  return 0;
}

/* The one line of a successful run: where the picture went. */
static void said_where(const cli *c, const pal_image *im)
{
  static const char *const what[5] = {
    "8-bit palettized PCX", "8-bit palettized BMP",
    "24-bit PPM of the palette's colours", "", "8-bit palettized PNG" };
  fmt_err("zbem: wrote %s (%dx%d, %s)%s%s\n", c->out, im->w, im->h,
          what[c->kind >= 0 && c->kind < 5 ? c->kind : 3],
          c->raw ? "; radiance: " : "", c->raw ? c->raw : "");
}

/* Render, palette, files: the exit status. */
/* -q err=P: what was kept and why (tgt.h); per cent, 16.16. */
static fx pct(fx f) { return fx_mul(f, FX_INT(100)); }

static void said_target(const cli *c, const rnd_opts *o, const tgt_info *t)
{
  int k = t->level;
  if (t->reached)
    fmt_err("zbem: err %F: preset %s kept (%s differs from it by %F%%, "
            "the most in a region); %d renders\n", o->q.err,
            knob_preset_names[k], knob_preset_names[k - 1], pct(t->est[k - 1]),
            t->renders);
  else
    fmt_err("zbem: warning: %s: err %F not reached: preset %s kept (%s "
            "differs from it by %F%%); %d renders\n", c->scene, o->q.err,
            knob_preset_names[k], knob_preset_names[k - 1], pct(t->est[k - 1]),
            t->renders);
}

static void stats_target(const tgt_info *t)
{
  static const char *const reg[3] = { "caustic", "direct", "mirror" };
  int k, g;
  fmt_err("  err target: %d renders in %lu us, preset %s kept, %s\n",
          t->renders, t->us, knob_preset_names[t->level],
          t->reached ? "reached" : "not reached");
  for (k = 0; k + 1 < t->renders; k++) {
    fmt_err("    %s against %s:", knob_preset_names[k], knob_preset_names[k + 1]);
    for (g = 0; g < 3; g++)
      if (t->reg[k][g] >= 0) fmt_err(" %s %F%%", reg[g], pct(t->reg[k][g]));
      else fmt_err(" %s -", reg[g]);
    fmt_err("\n");
  }
}

static int run(const cli *c, const scn_scene *s, rnd_opts *o)
{
  tgt_info ti;
  rnd_ctx r;
  pal_image im;
  pal_input pin;
  show_ctx sv;
  char err[512];
  unsigned long t0, us_pal, us_write;
  fx (*matcol)[3] = 0;
  int rc;
  if (!palette_input(s, o, &pin, &matcol)) {
    fmt_err("zbem: out of memory\n");
    return 1;
  }
  sv.pin = &pin; sv.off = 0;
  o->preview = c->show ? show_preview : 0;
  o->preview_ctx = &sv;
  fx_clear();
  if (o->q.err > 0) rc = tgt_render(&r, s, o, &ti, err, (int)sizeof err);
  else rc = rnd_render(&r, s, o, err, (int)sizeof err);
  if (r.shown)                          /* the progress line goes away */
    plat_progress("\r                                                      "
                  "           \r");
  if (!rc) {
    fmt_err("zbem: %s: %s\n", c->scene, err);
    plat_free(matcol); rnd_free(&r);
    return 1;
  }
  if ((r.st.reduced || r.st.planned) && (r.o.q.zem != r.st.zem_asked || r.o.q.shadow != r.st.shadow_asked ||
                       r.o.q.tess != r.st.tess_asked) && !c->quiet) {
    const char *sep = " ";
    fmt_err("zbem: warning: %s does not fit in %lu bytes of memory as asked: "
            "rendered with", c->scene, o->mem ? o->mem : r.st.peak_tries);
    if (r.o.q.zem != r.st.zem_asked) {
      fmt_err("%senvironment maps of %d texels a face (not %d)", sep, r.o.q.zem,
              r.st.zem_asked);
      sep = ", ";
    }
    if (r.o.q.shadow != r.st.shadow_asked) {
      fmt_err("%sshadow buffers of %d (not %s)", sep, r.o.q.shadow,
              r.st.shadow_asked > 0 ? "as asked" : "sized from the image");
      sep = ", ";
    }
    if (r.o.q.tess != r.st.tess_asked && r.st.tess_asked > 0)
      fmt_err("%s%d segments around curved primitives (not %d)", sep, r.o.q.tess,
              r.st.tess_asked);
    else if (r.o.q.tess != r.st.tess_asked)
      fmt_err("%s%d segments around curved primitives (not adaptive)", sep,
              r.o.q.tess);
    fmt_err("; --mem SIZE for more\n");
  }
  if (o->q.err > 0 && !c->quiet) said_target(c, o, &ti);
  t0 = plat_us();
  pin.rgb = r.rgb; pin.mat = r.mat;
  if (!pal_make(&pin, o->q.palette, o->q.dither, &im)) {
    fmt_err("zbem: out of memory\n");
    plat_free(matcol); rnd_free(&r);
    return 1;
  }
  us_pal = (plat_us() - t0) & 0xFFFFFFFFUL;
  if (c->show && !plat_show(im.idx, im.w, im.h, &im.dac[0][0]) && !c->quiet)
    fmt_err("zbem: --show: no screen here; the picture is in %s\n", c->out);
  t0 = plat_us();
  rc = write_outputs(c, &r, &im);
  us_write = (plat_us() - t0) & 0xFFFFFFFFUL;
  if (rc == 0 && !c->quiet) said_where(c, &im);
  if (c->stats) print_stats(c, &r, &im, us_pal, us_write);
  if (c->stats && o->q.err > 0) stats_target(&ti);
  pal_free(&im);
  plat_free(matcol);
  rnd_free(&r);
  return rc;
}

int main(int argc, char **argv)
{
  cli c;
  scn_scene s;
  rnd_opts o;
  char *outbuf = 0;
  int rc = parse_args(&c, argc, argv);
  if (rc) return rc == 1 ? 0 : rc;
  rc = check_outputs(&c, &outbuf);
  if (!rc) {
    if (c.fail_alloc) plat_fail_after(c.fail_alloc);
    rc = load(&c, &s, &o);
    if (!rc) rc = run(&c, &s, &o);
    scn_free(&s);
  }
  plat_discard();                /* (nothing is pending unless it failed) */
  plat_free(outbuf);
  return rc;
}
