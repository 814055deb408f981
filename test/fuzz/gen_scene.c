/*
** gen_scene.c -- the structured scene generator (issue 11): a second fuzzer
** that writes valid scenes from the grammar of README "Scenes" -- every
** statement (v from at up angle hither resolution, b, ambient, exposure, l,
** light, f, s, c, p, pp, dish, cap, effects, quality) with extreme but
** legal numbers (1e-7 .. 65535, +-32768, tiny and huge ratios, degenerate
** and repeated points) -- and renders each in-process with the engine,
** linked under ASan + UBSan with ZB_CHECK invariants on (test/hard.mk:
** make build/fuzz/gen_scene).  Each scene gets its own quality knobs
** (shadow, zem, tess, filter, lpstep, curv, palette, dither, planar: tiny most of
** the time, any legal value now and then), size and effects.  Test code
** (C99, libc).
**
**   gen_scene [-n COUNT] [-s FIRST] [-t SECONDS] [-o FILE] [-v]
**     scenes FIRST .. FIRST+COUNT-1 (default 0 .. 999), each from its own
**     seed (so scene k is the same on every run); -t stops early after
**     SECONDS; -o FILE: write scene FIRST to FILE and exit (reproduce).
**
** A sanitizer report or a failed ZB_CHECK aborts the run; before it dies,
** the current scene and its options are written to gen-fail.nff in the
** current folder (a death callback and a SIGABRT handler), and its number
** is printed.  A scene that takes over 20 s (SIGALRM) counts as a hang.
** Last line: "gen: N scenes (N rendered, N rejected by the reader; N
** mirror pixels traced on the mesh), N s, N scenes/s".
*/
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <signal.h>
#include <time.h>
#include <unistd.h>
#include <fcntl.h>
#include "scn.h"
#include "rnd.h"
#include "pal.h"
#include "plat.h"
#include "render1.h"

#define MAXTEXT (64 * 1024)

static char text[MAXTEXT];
static int tlen;
static char opts[256];
static long cur = -1;

/* ---- the scene being rendered, written out when the run dies ---- */

static void dump(void)
{
  int fd = open("gen-fail.nff", O_WRONLY | O_CREAT | O_TRUNC, 0644);
  char head[400];
  int n = snprintf(head, sizeof head, "# gen_scene scene %ld; options: %s\n", cur, opts);
  if (fd >= 0) {
    if (write(fd, head, (size_t)n) < 0 || write(fd, text, (size_t)tlen) < 0) {}
    close(fd);
  }
  n = snprintf(head, sizeof head, "gen: died at scene %ld (%s): written to gen-fail.nff\n",
               cur, opts);
  if (write(2, head, (size_t)n) < 0) {}
}

static void on_signal(int sig)
{
  dump();
  if (sig == SIGALRM) {
    const char *m = "gen: scene took over 20 s (a hang)\n";
    if (write(2, m, strlen(m)) < 0) {}
    _exit(3);
  }
  signal(sig, SIG_DFL);
  raise(sig);
}

void __sanitizer_set_death_callback(void (*cb)(void));

/* ---- random numbers (xorshift64*, one seed a scene) ---- */

static uint64_t rs;
static uint32_t rnd32(void)
{
  rs ^= rs >> 12; rs ^= rs << 25; rs ^= rs >> 27;
  return (uint32_t)((rs * 2685821657736338717ULL) >> 32);
}
static int rn(int n) { return (int)(rnd32() % (uint32_t)n); }
static double ru(void) { return rnd32() / 4294967296.0; }

/* ---- text output ---- */

static void out(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
#include <stdarg.h>
static void out(const char *fmt, ...)
{
  va_list ap;
  int n;
  if (tlen >= MAXTEXT - 1) return;
  va_start(ap, fmt);
  n = vsnprintf(text + tlen, (size_t)(MAXTEXT - tlen), fmt, ap);
  va_end(ap);
  if (n > 0) tlen += n;
  if (tlen > MAXTEXT - 1) tlen = MAXTEXT - 1;
}

/* A number of one of many kinds: ordinary, tiny, huge, the edges of
** 16.16, zeros, integers, many digits, exponents. */
static double num(double scale)
{
  static const double edge[] = {
    0, 1, -1, 32767, -32768, 32768, 65535, -65535, 1e-7, -1e-7, 1e-5,
    0.5, 2, 1e6, -1e6, 1e-3, 100000, 181, 182, 1e9, -1e9, 1e-9
  };
  switch (rn(16)) {
  case 0: return edge[rn((int)(sizeof edge / sizeof edge[0]))];
  case 1: return (ru() * 2 - 1) * 1e-6;
  case 2: return (ru() * 2 - 1) * 65535;
  case 3: return (double)(rn(7) - 3);
  case 4: return (ru() * 2 - 1) * scale * 1e3;
  default: return (ru() * 2 - 1) * scale;
  }
}

static double pos(double scale)       /* > 0 */
{
  double v = num(scale);
  if (v < 0) v = -v;
  if (v == 0) v = 1e-6;
  return v;
}

static void pnum(double v)
{
  switch (rn(6)) {
  case 0: out(" %.9g", v); break;
  case 1: out(" %e", v); break;
  case 2: out(" %.3f", v); break;
  default: out(" %g", v); break;
  }
}

static double P[64][3];               /* points already used: repeats */
static int np;

static void point(double scale)
{
  double p[3];
  int i;
  if (np && rn(8) == 0) {
    memcpy(p, P[rn(np)], sizeof p);
    if (rn(2)) p[rn(3)] += rn(2) ? 1e-6 : -1e-6;
  } else {
    for (i = 0; i < 3; i++) p[i] = num(scale);
  }
  if (np < 64) memcpy(P[np++], p, sizeof p);
  for (i = 0; i < 3; i++) pnum(p[i]);
}

static void dir(void)
{
  double d[3];
  int i;
  do {
    for (i = 0; i < 3; i++) d[i] = rn(4) == 0 ? 0 : num(2);
  } while (d[0] == 0 && d[1] == 0 && d[2] == 0);
  for (i = 0; i < 3; i++) pnum(d[i]);
}

static void colour(int neg_ok)
{
  int i;
  for (i = 0; i < 3; i++) {
    double v = rn(6) == 0 ? 0 : pos(rn(3) ? 1 : 1000);
    (void)neg_ok;
    pnum(v);
  }
}

/* ---- one scene ---- */

static void gen(long k, rnd_opts *o, int *quality)
{
  int i, nst, nprim = 0;
  double scale;
  static const double scales[] = { 3, 1e-4, 1e3, 1e-2, 30, 1e5, 1 };
  rs = 0x9E3779B97F4A7C15ULL ^ ((uint64_t)k * 0xD1B54A32D192ED03ULL);
  rs = rs ? rs : 1;
  rnd32(); rnd32();
  tlen = 0; np = 0;
  scale = scales[rn(7)];
  /* the view: sometimes missing parts, always legal values */
  out("v\nfrom"); point(scale);
  out("\nat"); point(scale);
  if (rn(4)) { out("\nup"); dir(); }
  if (rn(4)) { double a = rn(5) ? 1 + ru() * 160 : (rn(2) ? 1e-3 : 178.9); out("\nangle %g", a); }
  if (rn(3)) { out("\nhither"); pnum(rn(4) ? pos(scale) * 1e-3 : pos(scale)); }
  if (rn(2)) out("\nresolution %d %d", 1 + rn(rn(4) ? 24 : 1024), 1 + rn(rn(4) ? 24 : 1024));
  out("\n");
  if (rn(3) == 0) { out("b"); colour(0); out("\n"); }
  if (rn(3) == 0) { out("ambient"); colour(0); out("\n"); }
  if (rn(4) == 0) { out("exposure"); pnum(pos(rn(2) ? 1 : 100)); out("\n"); }
  nst = 1 + rn(rn(5) ? 6 : 30);
  for (i = 0; i < nst && tlen < MAXTEXT - 4096; i++) {
    int s = rn(14), n, j;
    switch (s) {
    case 0: out("l"); point(scale); if (rn(2)) colour(0); out("\n"); break;
    case 1: out("light"); point(scale); colour(0); out("\n"); break;
    case 2: case 3:
      out("f"); colour(0);
      pnum(rn(3) ? ru() : pos(2));                 /* Kd */
      pnum(rn(2) ? (rn(2) ? 1 : ru()) : pos(2));   /* Ks: mirrors often */
      pnum(rn(4) ? 100000 : pos(1e6));             /* shine */
      pnum(rn(8) ? 0 : ru());                      /* T */
      pnum(rn(2) ? 0 : 1.5);                       /* ior */
      out("\n");
      break;
    case 4: out("s"); point(scale); pnum(rn(5) ? pos(scale) : -pos(scale)); out("\n"); nprim++; break;
    case 5:
      out("c"); point(scale); pnum(num(scale)); point(scale); pnum(num(scale)); out("\n");
      nprim++;
      break;
    case 6: case 7: {
      int pp = s == 7;
      n = 3 + (rn(4) ? rn(6) : rn(40));
      out(pp ? "pp %d\n" : "p %d\n", n);
      for (j = 0; j < n; j++) {
        point(scale);
        if (pp) dir();
        out("\n");
      }
      nprim++;
      break;
    }
    case 8: case 9: {
      int cap = s == 9;
      double f = cap ? (rn(2) ? pos(scale) : -pos(scale)) : pos(scale), r = pos(scale);
      if (cap && r > (f < 0 ? -f : f)) r = f < 0 ? -f : f;
      out(cap ? "cap" : "dish"); point(scale); dir(); pnum(f); pnum(r); out("\n");
      nprim++;
      break;
    }
    case 10: {
      static const char *const w[] = { "shadows", "caustics", "reflections", "highlights", "all", "none" };
      int m = 1 + rn(3);
      out("effects");
      for (j = 0; j < m; j++) out(" %s", w[rn(6)]);
      out("\n");
      break;
    }
    case 11: {
      *quality = 1;
      out("quality");
      if (rn(2)) out(" shadow %d", 1 + rn(rn(8) ? 32 : 4096));
      if (rn(2)) out(" zem %d", 1 + rn(rn(8) ? 16 : 1024));
      if (rn(2)) out(" tess %d", 3 + rn(rn(8) ? 10 : 1022));
      if (rn(2)) out(" filter %d", rn(9));
      if (rn(2)) out(" lpstep %d", 1 + rn(8));
      if (rn(2)) out(" curv %s", rn(2) ? "on" : "off");
      if (rn(2)) out(" palette %s", rn(2) ? "ramps" : "median");
      out(" dither %s\n", rn(2) ? "on" : "off");
      break;
    }
    default:                          /* a mirror sphere or dish often */
      out("f 1 1 1 0 %g 100000 0 0\n", rn(2) ? 1.0 : ru());
      if (rn(2)) { out("s"); point(scale); pnum(pos(scale)); }
      else { out("dish"); point(scale); dir(); pnum(pos(scale)); pnum(pos(scale)); }
      out("\n");
      nprim++;
      break;
    }
  }
  (void)nprim;
  /* render options: tiny most of the time, every knob now and then */
  o->w = 1 + rn(rn(8) ? 12 : 96);
  o->h = 1 + rn(rn(8) ? 12 : 96);
}

static void knobs(scn_quality *q, int from_scene)
{
  int big = rn(16) == 0;              /* any legal value, now and then */
  if (!from_scene || rn(2)) {
    q->shadow = big ? 1 + rn(320) : 1 + rn(24);
    q->zem = big ? 1 + rn(96) : 1 + rn(12);
    q->tess = big ? 3 + rn(62) : 3 + rn(8);
    q->filter = rn(9);
    q->lpstep = 1 + rn(8);
    q->curv = rn(2);
    q->palette = rn(2);
    q->dither = rn(2);
  } else {
    /* keep the scene's, bounded so that one scene cannot take minutes */
    if (q->shadow > 320) q->shadow = 320;
    if (q->zem > 96) q->zem = 96;
    if (q->tess > 64) q->tess = 64;
  }
}

int main(int argc, char **argv)
{
  long first = 0, count = 1000, k, rendered = 0, rejected = 0;
  unsigned long cast = 0;
  double secs = 0;
  const char *outfile = 0;
  int verbose = 0, i;
  time_t t0 = time(0);
  for (i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "-n") && i + 1 < argc) count = atol(argv[++i]);
    else if (!strcmp(argv[i], "-s") && i + 1 < argc) first = atol(argv[++i]);
    else if (!strcmp(argv[i], "-t") && i + 1 < argc) secs = atof(argv[++i]);
    else if (!strcmp(argv[i], "-o") && i + 1 < argc) outfile = argv[++i];
    else if (!strcmp(argv[i], "-v")) verbose = 1;
    else { fprintf(stderr, "usage: gen_scene [-n COUNT] [-s FIRST] [-t SECONDS] [-o FILE] [-v]\n"); return 2; }
  }
  __sanitizer_set_death_callback(dump);
  signal(SIGABRT, on_signal);
  signal(SIGSEGV, on_signal);
  signal(SIGALRM, on_signal);
  for (k = first; k < first + count; k++) {
    scn_scene s;
    rnd_opts o;
    char err[512];
    int quality = 0;
    unsigned long before = plat_inuse();
    cur = k;
    memset(&o, 0, sizeof o);
    gen(k, &o, &quality);
    if (outfile) {
      FILE *f = fopen(outfile, "w");
      if (!f) return 1;
      fwrite(text, 1, (size_t)tlen, f);
      fclose(f);
      return 0;
    }
    if (secs > 0 && difftime(time(0), t0) >= secs) break;
    alarm(20);
    if (scn_parse(&s, "gen", text, tlen, err, (int)sizeof err)) {
      if (s.nprims <= 200 && s.nverts <= 2000 && s.nlights <= 8) {
        o.q = s.q;
        knobs(&o.q, quality);
        o.effects = rn(4) ? s.effects : (int)(rnd32() & SCN_FX_ALL);
        /* flat mirrors by either path: every 4th scene by its map (from
        ** the scene number, so the random stream, and so each numbered
        ** scene, stays what it was) */
        o.q.planar = (k & 3) != 3;
        snprintf(opts, sizeof opts, "-s %dx%d -q shadow=%d -q zem=%d -q tess=%d -q filter=%d "
                 "-q lpstep=%d -q curv=%s -q palette=%s -q dither=%s -q planar=%s --effects-bits %d",
                 o.w, o.h, o.q.shadow, o.q.zem, o.q.tess, o.q.filter, o.q.lpstep,
                 o.q.curv ? "on" : "off", o.q.palette ? "median" : "ramps",
                 o.q.dither ? "on" : "off", o.q.planar ? "exact" : "zem", o.effects);
        render1(&s, &o, &cast);
        rendered++;
      }
      scn_free(&s);
    } else {
      rejected++;
      if (verbose) fprintf(stderr, "scene %ld rejected: %s\n", k, err);
      scn_free(&s);
    }
    alarm(0);
    if (plat_inuse() != before) {
      fprintf(stderr, "gen_scene: engine memory leaked: %lu bytes in use, %lu before\n",
              plat_inuse(), before);
      dump();
      abort();
    }
  }
  {
    double el = difftime(time(0), t0);
    long n = k - first;
    printf("gen: %ld scenes (%ld rendered, %ld rejected by the reader; %lu mirror pixels "
           "traced on the mesh), %.0f s, %.0f scenes/s\n",
           n, rendered, rejected, cast, el, el > 0 ? n / el : (double)n);
  }
  return 0;
}
