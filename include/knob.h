/*
** knob.h -- the quality knobs and the effect words (knob_*): what a
** scene's 'quality' and 'effects' statements and the -q and --effects
** options accept, with the messages that say so.
*/
#ifndef KNOB_H
#define KNOB_H

#include "scn.h"

#define KNOB_KEYS "shadow zem tess filter lpstep aa curv dither palette planar lpadapt tesserr shade mirgrid recv mirtrace preset err mem"
#define KNOB_WORDS "shadows caustics reflections highlights all none"
/* Below these face sizes the light is lost: a warning says so. */
#define KNOB_SHADOW_MIN 16
#define KNOB_ZEM_MIN    16
/* The largest aa (aa x aa samples a pixel): the internal picture is at
** most ZB_MAX_RES a side, so aa 4 leaves 256 x 256 pixels. */
#define KNOB_AA_MAX     4

/* The presets, low to best (-q preset=NAME; tgt.c tries them in order). */
#define KNOB_PRESETS 4
extern const char *const knob_preset_names[KNOB_PRESETS + 1];
/* Sets q's shadow, zem, tess, tesserr, filter and lpstep to preset k. */
void knob_preset_set(scn_quality *q, int k);

/* Whether the n characters at s are the word w (scn.c's words too). */
int knob_is(const char *s, long n, const char *w);
/* The n characters at s, printable and at most 24 (then "..."), into b
** (32 bytes): a word shown in a message (scn.c's tokens too). */
void knob_show(char *b, const char *s, long n);

/* Knob KEY (kn characters) = V (vn characters): 0 set, 1 unknown key,
** 2 bad value (what the key takes in why, nw bytes: "filter takes an
** integer from 0 to 8"). */
int knob_set(scn_quality *q, const char *k, long kn, const char *v, long vn,
             char *why, int nw);
/* One effect word (n characters): its SCN_FX_* bits, or -1. */
int knob_effect(const char *w, long n);
/* KEY=VALUE ("shadow=256"): 1, or 0 and a message in err (n bytes). */
int knob_set_quality(scn_quality *q, const char *kv, char *err, int n);
/* "shadows,caustics" (also "all", "none") into SCN_FX_* bits; -1 when a
** word is unknown or empty, that word (shown short, printable) in bad
** (nb bytes). */
int knob_parse_effects(const char *list, char *bad, int nb);

#endif
