/*
** knob.c -- the quality knobs and the effect words (see knob.h).
*/
#include "knob.h"
#include "dec.h"
#include "fmt.h"

int knob_is(const char *s, long n, const char *w)
{
  long i;
  for (i = 0; i < n; i++)
    if (w[i] == '\0' || w[i] != s[i]) return 0;
  return w[i] == '\0';
}

void knob_show(char *b, const char *s, long n)
{
  long i;
  for (i = 0; i < n && i < 24; i++) {
    unsigned char c = (unsigned char)s[i];
    b[i] = (c < 32 || c > 126 || c == '\'') ? '?' : (char)c;
  }
  if (n > 24) { b[i++] = '.'; b[i++] = '.'; b[i++] = '.'; }
  b[i] = '\0';
}

/* The presets (-q preset=NAME): the knobs of accuracy and cost, set
** together, from low (fast) to best (the most accurate settings the
** bench measured; bench/README.txt gives each one's error and time per
** scene).  Each sets shadow, zem, tess, tesserr, filter and lpstep and
** leaves the rest; later knobs override it.  Values per preset: shadow
** (0: chosen from the image), zem, tess, tesserr (16.16 degrees),
** filter, lpstep. */
static const long preset_val[KNOB_PRESETS][6] = {
    { 128, 32, 8, ZB_DEF_TESSERR, ZB_DEF_FILTER, ZB_DEF_LPSTEP },
    { ZB_DEF_SHADOW, ZB_DEF_ZEM, ZB_DEF_TESS, ZB_DEF_TESSERR, ZB_DEF_FILTER,
      ZB_DEF_LPSTEP },
    { 512, 128, 0, FX_ONE, ZB_DEF_FILTER, ZB_DEF_LPSTEP },
    { 1024, 256, 0, FX_HALF, 2, 1 }
};
const char *const knob_preset_names[KNOB_PRESETS + 1] = {
  "low", "default", "high", "best", 0
};

void knob_preset_set(scn_quality *q, int k)
{
  q->shadow = (int)preset_val[k][0]; q->zem = (int)preset_val[k][1];
  q->tess = (int)preset_val[k][2]; q->tesserr = (fx)preset_val[k][3];
  q->filter = (int)preset_val[k][4]; q->lpstep = (int)preset_val[k][5];
}

/* preset=NAME, or err=P: a fraction from 0.001 to 0.5 (tgt.h) */
static int knob_word(scn_quality *q, int err, const char *v, long vn,
                     char *why, int nw)
{
  int i;
  fx x;
  if (err) {
    /* 0.001 is 65.5 units of 2^-16: 65 lets it in whatever the rounding;
    ** above 0.5 a target would pass any pair of presets (tgt.h) */
    if (vn <= 0 || !dec_fx(v, vn, 16, &x) || x < 65 || x > FX_HALF) {
      fmt_str(why, nw, "err takes a relative error from 0.001 to 0.5 "
              "(0.02: 2%%)");
      return 2;
    }
    q->err = x;
    return 0;
  }
  for (i = 0; knob_preset_names[i]; i++)
    if (knob_is(v, vn, knob_preset_names[i])) break;
  if (!knob_preset_names[i]) {
    fmt_str(why, nw, "preset takes low, default, high or best");
    return 2;
  }
  knob_preset_set(q, i);
  return 0;
}

/* A two-word knob of kind k (0 on/off, 1 palette, 2 planar, 3 shade, 4
** recv, 5 mirtrace; 1/0 too): 1 or 0, or -1 with what it takes in why. */
static int knob_pair(int k, const char *v, long vn, const char *name,
                     char *why, int nw)
{
  static const char *const w1[] = { "on", "median", "exact", "fast", "screen", "auto" };
  static const char *const w0[] = { "off", "ramps", "zem", "exact", "map", "map" };
  if (knob_is(v, vn, w1[k]) || knob_is(v, vn, "1")) return 1;
  if (knob_is(v, vn, w0[k]) || knob_is(v, vn, "0")) return 0;
  if (k == 1) fmt_str(why, nw, "%s takes ramps or median (0 or 1)", name);
  else fmt_str(why, nw, "%s takes %s or %s (1 or 0)", name, w1[k], w0[k]);
  return -1;
}

/* Integer knobs have ranges (tess: 0, adaptive, or 3 and up); tesserr a
** decimal angle in degrees; the others take on/off (or 1/0), the palette
** ramps/median (or 0/1), planar exact/zem (1/0), shade fast/exact (1/0),
** recv screen/map (1/0), mirtrace auto/map (1/0). */
int knob_set(scn_quality *q, const char *k, long kn, const char *v, long vn,
             char *why, int nw)
{
  /* the first NUMERIC keys take an integer in [lo, hi]; the others on/off
  ** (palette: ramps/median) */
  enum { NUMERIC = 6, PALETTE = 8, PLANAR = 9, TESSERR = 11, SHADE = 12,
         RECV = 14, MIRTRACE = 15, PRESET = 16, ERR = 17 };
  static const char *const names[] = {
    "shadow", "zem", "tess", "filter", "lpstep", "aa", "curv", "dither",
    "palette", "planar", "lpadapt", "tesserr", "shade", "mirgrid", "recv",
    "mirtrace", "preset", "err", 0
  };
  static const long lo[] = { 1, 1, 0, 0, 1, 1 };
  static const long hi[] = { 4096, 1024, 1024, 8, 8, KNOB_AA_MAX };
  int *field[16];
  int i, which = -1, on = -1;
  field[0] = &q->shadow; field[1] = &q->zem; field[2] = &q->tess;
  field[3] = &q->filter; field[4] = &q->lpstep; field[5] = &q->aa;
  field[6] = &q->curv; field[7] = &q->dither; field[8] = &q->palette;
  field[9] = &q->planar; field[10] = &q->lpadapt; field[11] = 0; /* tesserr */
  field[12] = &q->shade; field[13] = &q->mirgrid; field[14] = &q->recv;
  field[15] = &q->mirtrace;
  for (i = 0; names[i]; i++)
    if (knob_is(k, kn, names[i])) { which = i; break; }
  if (knob_is(k, kn, "mem")) {            /* the memory budget (rnd.h) */
    if (dec_size(v, vn, &q->mem)) return 0;
    fmt_str(why, nw, "mem takes a size: bytes, or with K, M or G, below 4G");
    return 2;
  }
  if (which < 0) return 1;
  if (which >= PRESET) return knob_word(q, which == ERR, v, vn, why, nw);
  if (which == TESSERR) {
    fx x;
    /* degrees: 0.1 .. 45 (coarser than 45 is no longer a curved surface) */
    if (vn <= 0 || !dec_fx(v, vn, 16, &x) || x < FX_ONE / 10 || x > FX_INT(45)) {
      fmt_str(why, nw, "tesserr takes an angle in degrees from 0.1 to 45");
      return 2;
    }
    q->tesserr = x;
    return 0;
  }
  if (which < NUMERIC) {
    dec_num d;
    fx x;
    if (vn <= 0 || !dec_parse(v, vn, &d) || !dec_is_int(&d) ||
        !dec_conv(&d, 0, 0, 0, &x) || x < lo[which] || x > hi[which] ||
        (which == 2 && (x == 1 || x == 2))) {
      if (which == 2)
        fmt_str(why, nw, "tess takes 0 (adaptive, by tesserr) or an integer "
                "from 3 to 1024");
      else
        fmt_str(why, nw, "%s takes an integer from %ld to %ld", names[which],
                lo[which], hi[which]);
      return 2;
    }
    *field[which] = (int)x;
    return 0;
  }
  on = knob_pair(which == PALETTE ? 1 : which == PLANAR ? 2 : which == SHADE ? 3 :
                 which == RECV ? 4 : which == MIRTRACE ? 5 : 0, v, vn,
                 names[which], why, nw);
  if (on < 0) return 2;
  *field[which] = on;
  return 0;
}

int knob_effect(const char *w, long n)
{
  static const char *const names[] = {
    "shadows", "caustics", "reflections", "highlights", "all", "none", 0
  };
  static const int bits[] = {
    SCN_FX_SHADOWS, SCN_FX_CAUSTICS, SCN_FX_REFLECTIONS, SCN_FX_HIGHLIGHTS,
    SCN_FX_ALL, 0
  };
  int i;
  for (i = 0; names[i]; i++)
    if (knob_is(w, n, names[i])) return bits[i];
  return -1;
}

int knob_set_quality(scn_quality *q, const char *kv, char *err, int n)
{
  long i = 0, j;
  int c = 3;                      /* 1 unknown key, 2 bad value, 3 no '=' */
  char show[32], why[80];
  if (err && n > 0) err[0] = '\0';
  while (kv[i] && kv[i] != '=') i++;
  for (j = i; kv[j]; j++) ;
  if (kv[i] == '=' &&
      (c = knob_set(q, kv, i, kv + i + 1, j - i - 1, why, (int)sizeof why)) == 0)
    return 1;
  if (c == 2) knob_show(show, kv + i + 1, j - i - 1);
  else knob_show(show, kv, c == 1 ? i : j);
  if (err && n > 0) {
    if (c == 1)
      fmt_str(err, n, "unknown quality key '%s' (accepted: " KNOB_KEYS ")",
              show);
    else if (c == 2)
      fmt_str(err, n, "bad quality value '%s': %s", show, why);
    else
      fmt_str(err, n, "quality setting '%s' is not KEY=VALUE (e.g. zem=64)",
              show);
  }
  return 0;
}

int knob_parse_effects(const char *list, char *bad, int nb)
{
  long i = 0, j;
  int e = 0, b;
  char show[32];
  if (bad && nb > 0) bad[0] = '\0';
  if (!list) return -1;
  for (;;) {
    for (j = i; list[j] && list[j] != ','; j++) ;
    b = knob_effect(list + i, j - i);
    if (b < 0) {
      knob_show(show, list + i, j - i);
      if (bad && nb > 0) fmt_str(bad, nb, "%s", show);
      return -1;
    }
    e |= b;
    if (!list[j]) break;
    i = j + 1;
  }
  return e;
}
