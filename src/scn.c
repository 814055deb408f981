/*
** scn.c -- the scene reader (scn_*): NFF plus zbem's statements, read into
** the canonical box of scn.h.
**
** The text is read twice, by tokens (never by lines; '#' starts a comment):
**   pass 1 checks every statement, counts what must be stored and estimates
**          the largest magnitude of any length (dec_est: 31-bit mantissa and a
**          binary exponent); from it geo_log2 = the least g such that
**          max * 2^-g <= 32.
**   pass 2 converts every length exactly as round(value * 2^(16 - g)) and
**          stores everything in arrays allocated once with pass 1's counts.
** Then rad_log2 is chosen (scn.h) and intensities converted, exactly.
**
** Numbers are converted exactly from their decimal text (dec.c).
**
** NFF light mapping: 'l x y z [r g b]' is a point light of radiant
** intensity I = pi * c * D^2, D = |light - at|, c = the colour given or, when
** absent, 1/(2 sqrt(N)) grey for the N 'l' lights of the file (SPD README).
** A Lambertian surface at 'at' facing the light then receives E = pi * c and
** shows radiance albedo * c, the brightness the SPD author intended.
** 'light x y z r g b' gives I in W/sr directly.
*/
#include "scn.h"
#include "knob.h"
#include "dec.h"
#include "plat.h"
#include "fmt.h"

#define SCN_MAX_POLYV  100000L   /* vertices of one polygon                 */
#define SCN_MAX_VERTS  2000000L  /* vertices of a scene                     */
#define SCN_MAX_PRIMS  1000000L  /* primitives of a scene                   */
#define SCN_MAX_MATS   1000000L  /* materials of a scene                    */
#define SCN_MAX_LIGHTS 10000L    /* lights of a scene                       */
#define SCN_MAX_FILE   (64L * 1024L * 1024L)  /* longest scene file, bytes  */
#define SCN_GEO_MIN  (-40)       /* geo_log2 range                          */
#define SCN_GEO_MAX  40
#define SCN_RAD_MIN  (-100)      /* rad_log2 range                          */
#define SCN_RAD_MAX  100
#define SCN_PI30     3373259426UL /* round(pi * 2^30)                       */

typedef struct scn_lst {    /* a light's intensity text, kept for the end */
  dec_num c[3];             /* r g b (when has)                          */
  int has;                  /* colour or intensity given                 */
  int nff;                  /* 1: NFF 'l', 0: zbem 'light'               */
} scn_lst;

typedef struct rd {
  scn_scene *s;
  const char *name;         /* file name for messages                    */
  const char *t;            /* text                                      */
  long len;                 /* its length                                */
  long pos, line;           /* scanner position, its line                */
  long tk, tn, tl;          /* lookahead token: start, length (0: end), line */
  long prevline;            /* line of the last token consumed           */
  long kk, kn, kl;          /* keyword of the current statement          */
  char *err; int nerr;      /* message buffer                            */
  int failed;
  int pass;                 /* 1: check, count, measure; 2: store        */
  int g, r;                 /* geo_log2, rad_log2                        */
  dec_est maxlen;               /* pass 1: largest length                    */
  dec_est maxa; dec_num maxd;   /* pass 1: largest number of a length, text  */
  dec_num pd[3];                /* the last point's coordinates              */
  long nstmt, nmat, nlight, nnff, nprim, nvert;
  int view, hither_given;
  int bg_given, am_given;
  dec_num bgd[3], amd[3];   /* background and ambient text               */
  scn_lst *ls;              /* pass 2: per light                         */
} rd;

static int is_ws(int c)
{
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' ||
         c == '\v';
}

/* Finds the next token from pos: skips blanks and '#' comments. */
static void rd_scan(rd *r)
{
  const unsigned char *t = (const unsigned char *)r->t;
  for (;;) {
    while (r->pos < r->len && is_ws(t[r->pos])) {
      if (t[r->pos] == '\n') r->line++;
      r->pos++;
    }
    if (r->pos < r->len && t[r->pos] == '#') {
      while (r->pos < r->len && t[r->pos] != '\n') r->pos++;
      continue;
    }
    break;
  }
  r->tk = r->pos;
  r->tl = r->line;
  while (r->pos < r->len && !is_ws(t[r->pos]) && t[r->pos] != '#') r->pos++;
  r->tn = r->pos - r->tk;
}

static void rd_next(rd *r)
{
  r->prevline = r->tl;
  rd_scan(r);
}


/* Whether the lookahead token is the word w. */
static int tok_is(const rd *r, const char *w) { return knob_is(r->t + r->tk, r->tn, w); }

static int tok_kw(const rd *r);    /* a statement's keyword (scn_stmts) */

/* A token made printable and short for a message. */
static void tok_show(char *b, const char *s, long n)
{
  if (n <= 0) { fmt_str(b, 32, "<eof>"); return; }
  knob_show(b, s, n);
}

/* Records the first error: "FILE:LINE: msg near 'token'". */
static int rd_fail_at(rd *r, const char *msg, const char *s, long n,
                      long line)
{
  char show[32];
  if (r->failed) return 0;
  r->failed = 1;
  if (n == 0 && r->prevline > 0) line = r->prevline;
  tok_show(show, s, n);
  if (r->err && r->nerr > 0)
    fmt_str(r->err, r->nerr, "%s:%ld: %s near '%s'", r->name, line, msg,
            show);
  return 0;
}

static int rd_fail(rd *r, const char *msg)
{
  return rd_fail_at(r, msg, r->t + r->tk, r->tn, r->tl);
}

static int rd_fail_kw(rd *r, const char *msg)
{
  return rd_fail_at(r, msg, r->t + r->kk, r->kn, r->kl);
}

static int rd_fail_dec(rd *r, const char *msg, const dec_num *d)
{
  return rd_fail_at(r, msg, d->s, d->n, d->line);
}

/* The lookahead must be a number: parse it into d and consume it. */
static int rd_dec(rd *r, dec_num *d)
{
  if (r->tn == 0 || !dec_parse(r->t + r->tk, r->tn, d))
    return rd_fail(r, "expected a number");
  d->line = r->tl;
  rd_next(r);
  return 1;
}

/* A plain number as 16.16. */
static int rd_fx(rd *r, dec_num *d, fx *v)
{
  if (!rd_dec(r, d)) return 0;
  if (!dec_conv(d, 0, 0, 16, v)) return rd_fail_dec(r, "number out of range", d);
  return 1;
}

/* A non-negative plain number as 16.16. */
static int rd_fxpos(rd *r, dec_num *d, fx *v, const char *msg)
{
  if (!rd_fx(r, d, v)) return 0;
  if (d->neg && !d->zero) return rd_fail_dec(r, msg, d);
  return 1;
}

/* An integer in [lo, hi]; msg when outside. */
static int rd_int(rd *r, long lo, long hi, long *v, const char *msg)
{
  dec_num d;
  fx x;
  if (!rd_dec(r, &d)) return 0;
  if (!dec_is_int(&d) || !dec_conv(&d, 0, 0, 0, &x) || x < lo || x > hi)
    return rd_fail_dec(r, msg, &d);
  *v = x;
  return 1;
}

/* A length: pass 1 its magnitude estimate into *a, pass 2 canonical. */
static int rd_len(rd *r, dec_num *d, fx *v, dec_est *a)
{
  if (!rd_dec(r, d)) return 0;
  *a = dec_est_make(0, 0);
  *v = 0;
  if (r->pass == 1) {
    if (!dec_estimate(d, a)) return rd_fail_dec(r, "number out of range", d);
    if (dec_est_less(r->maxa, *a)) { r->maxa = *a; r->maxd = *d; }
  } else if (!dec_conv(d, 0, 0, 16 - r->g, v)) {
    return rd_fail_dec(r, "number out of range", d);
  }
  return 1;
}

/* A point: *a = the largest |component| (pass 1); its text in r->pd. */
static int rd_point(rd *r, v3 *p, dec_est *a)
{
  dec_est ax, ay, az;
  if (!rd_len(r, &r->pd[0], &p->x, &ax) || !rd_len(r, &r->pd[1], &p->y, &ay) ||
      !rd_len(r, &r->pd[2], &p->z, &az)) return 0;
  *a = dec_est_max(ax, dec_est_max(ay, az));
  return 1;
}

/* A direction, normalised: the components are converted exactly at the
** common scale that puts the largest near 2^12 (so tiny and huge vectors
** keep their precision), then v3_unit.  All zero: msg, near the keyword
** or (atnum) near the first component. */
static int rd_dir(rd *r, v3 *u, const char *msg, int atnum)
{
  dec_num d[3];
  dec_est a[3], m;
  fx c[3];
  int i;
  for (i = 0; i < 3; i++) {
    if (!rd_dec(r, &d[i])) return 0;
    if (!dec_estimate(&d[i], &a[i])) return rd_fail_dec(r, "number out of range", &d[i]);
  }
  m = dec_est_max(a[0], dec_est_max(a[1], a[2]));
  if (m.m == 0) return atnum ? rd_fail_dec(r, msg, &d[0]) : rd_fail_kw(r, msg);
  if (r->pass == 2) {
    for (i = 0; i < 3; i++)
      if (!dec_conv(&d[i], 0, 0, -3 - m.e, &c[i]))
        return rd_fail_dec(r, "number out of range", &d[i]);
    *u = v3_unit(v3_make(c[0], c[1], c[2]));
  }
  return 1;
}

static void rd_extent(rd *r, dec_est a)
{
  r->maxlen = dec_est_max(r->maxlen, a);
}

/* The material for a primitive: the last 'f', or a default white one
** (created once) when the file has none before it. */
static int rd_mat(rd *r)
{
  scn_scene *s = r->s;
  if (r->pass == 1) {
    if (r->nmat == 0) r->nmat = 1;
    return 0;
  }
  if (s->nmats == 0) {
    scn_mat *m = &s->mats[0];
    int i;
    for (i = 0; i < 3; i++) { m->kd[i] = FX_ONE; m->col[i] = FX_ONE; }
    m->ks = 0;
    m->shine = FX_INT(10000);
    m->line = (int)r->kl;
    s->nmats = 1;
  }
  return s->nmats - 1;
}

/* Counts one primitive in pass 1; in pass 2 returns a fresh slot. */
static scn_prim *rd_prim(rd *r, int kind)
{
  scn_prim *p;
  if (r->pass == 1) {
    if (++r->nprim > SCN_MAX_PRIMS) { rd_fail_kw(r, "too many primitives"); return 0; }
    rd_mat(r);
    return 0;
  }
  p = &r->s->prims[r->s->nprims++];
  p->kind = kind;
  p->mat = rd_mat(r);
  p->line = (int)r->kl;
  p->a = v3_make(0, 0, 0);
  p->b = p->a;
  p->ra = p->rb = 0;
  p->v0 = p->nv = 0;
  return p;
}

/* Pass 2: the view (keyword at vk, vn, vl) must have a direction.
** 'from' and 'at' whose texts fd, ad differ but which round to one
** canonical point are the scene's size: reported at its largest number. */
static int rd_view_ok(rd *r, const dec_num *fd, const dec_num *ad, long vk,
                      long vn, long vl)
{
  v3 dir = v3_sub(r->s->at, r->s->from), c;
  if (dir.x == 0 && dir.y == 0 && dir.z == 0) {
    if (!dec_eq(&fd[0], &ad[0]) || !dec_eq(&fd[1], &ad[1]) || !dec_eq(&fd[2], &ad[2]))
      return rd_fail_dec(r, "scene too large for its view ('from' and 'at' "
                         "round to one point)", &r->maxd);
    return rd_fail_at(r, "'from' equals 'at'", r->t + vk, vn, vl);
  }
  c = v3_cross(v3_unit(dir), r->s->up);
  if (c.x == 0 && c.y == 0 && c.z == 0)
    return rd_fail_at(r, "'up' parallel to the view direction", r->t + vk, vn, vl);
  return 1;
}

/* v: from, at, up, angle, hither, resolution in any order. */
static int st_view(rd *r)
{
  scn_scene *s = r->s;
  int from = 0, at = 0, up = 0, i;
  dec_num d, fd[3], ad[3];
  dec_est a;
  v3 p;
  fx x;
  long w, h, vk = r->kk, vn = r->kn, vl = r->kl;
  r->view = 1;
  for (;;) {
    r->kk = r->tk; r->kn = r->tn; r->kl = r->tl;
    if (tok_is(r, "from")) {
      rd_next(r);
      if (!rd_point(r, &p, &a)) return 0;
      rd_extent(r, a);
      for (i = 0; i < 3; i++) fd[i] = r->pd[i];
      s->from = p; from = 1;
    } else if (tok_is(r, "at")) {
      rd_next(r);
      if (!rd_point(r, &p, &a)) return 0;
      rd_extent(r, a);
      for (i = 0; i < 3; i++) ad[i] = r->pd[i];
      s->at = p; at = 1;
    } else if (tok_is(r, "up")) {
      rd_next(r);
      if (!rd_dir(r, &p, "zero-length up vector", 0)) return 0;
      s->up = p; up = 1;
    } else if (tok_is(r, "angle")) {
      rd_next(r);
      if (!rd_fx(r, &d, &x)) return 0;
      if (x <= 0 || x >= FX_INT(180)) return rd_fail_dec(r, "angle out of range", &d);
      s->angle = x;
      s->angle_line = (int)r->kl;
    } else if (tok_is(r, "hither")) {
      rd_next(r);
      if (!rd_len(r, &d, &x, &a)) return 0;
      if (d.neg && !d.zero) return rd_fail_dec(r, "negative hither", &d);
      rd_extent(r, a);
      s->hither = x;
      r->hither_given = !d.zero;
    } else if (tok_is(r, "resolution")) {
      rd_next(r);
      if (!rd_int(r, 1, ZB_MAX_RES, &w, "resolution out of range") ||
          !rd_int(r, 1, ZB_MAX_RES, &h, "resolution out of range")) return 0;
      s->resx = (int)w; s->resy = (int)h;
      s->res_line = (int)r->kl;
    } else {
      break;
    }
  }
  if (!from) return rd_fail(r, "view without 'from'");
  if (!at) return rd_fail(r, "view without 'at'");
  if (!up) s->up = v3_make(0, 0, FX_ONE);
  return r->pass == 1 || rd_view_ok(r, fd, ad, vk, vn, vl);
}

/* Three radiometric numbers kept as text until rad_log2 is known. */
static int rd_rad3(rd *r, dec_num *d)
{
  int i;
  dec_est a;
  for (i = 0; i < 3; i++) {
    if (!rd_dec(r, &d[i])) return 0;
    if (d[i].neg && !d[i].zero) return rd_fail_dec(r, "negative value", &d[i]);
    if (!dec_estimate(&d[i], &a)) return rd_fail_dec(r, "number out of range", &d[i]);
  }
  return 1;
}

/* l x y z [r g b] (nff) and light x y z r g b. */
static int rd_light(rd *r, int nff)
{
  scn_lst st;
  v3 p;
  dec_est a;
  if (!rd_point(r, &p, &a)) return 0;
  rd_extent(r, a);
  st.nff = nff;
  st.has = !nff || (r->tn > 0 && dec_parse(r->t + r->tk, r->tn, &st.c[0]));
  if (st.has && !rd_rad3(r, st.c)) return 0;
  if (r->pass == 1) {
    if (++r->nlight > SCN_MAX_LIGHTS) return rd_fail_kw(r, "too many lights");
    if (nff) r->nnff++;
  } else {
    scn_light *l = &r->s->lights[r->s->nlights];
    l->pos = p;
    l->I[0] = l->I[1] = l->I[2] = 0;
    l->line = (int)r->kl;
    r->ls[r->s->nlights++] = st;
  }
  return 1;
}

/* kd = Kd * c exactly rounded (the product of two decimals), in [0,1]. */
static int rd_kd(rd *r, const dec_num *kd, const dec_num *c, fx *out)
{
  dec_big M;
  long e10;
  fx v;
  if (kd->zero || c->zero) { *out = 0; return 1; }
  if (c->L > DEC_EST_L || c->L < -DEC_EST_L) { *out = c->L > 0 ? FX_ONE : 0; return 1; }
  if (!dec_digits(c, 0, c->L - 30, &M, &e10)) return rd_fail_dec(r, "number out of range", c);
  if (!dec_conv(kd, e10, &M, 16, &v) || v > FX_ONE) v = FX_ONE;
  *out = v;
  return 1;
}

/* f r g b Kd Ks Shine T ior. */
static int st_mat(rd *r)
{
  dec_num c[3], kd, ks, sh, t, ior;
  fx col[3], x, kx, shine;
  int i;
  for (i = 0; i < 3; i++)
    if (!rd_fxpos(r, &c[i], &col[i], "negative colour")) return 0;
  if (!rd_fxpos(r, &kd, &x, "negative Kd") || !rd_fxpos(r, &ks, &kx, "negative Ks"))
    return 0;
  if (!rd_dec(r, &sh)) return 0;
  if (sh.neg && !sh.zero) return rd_fail_dec(r, "negative shine", &sh);
  if (!dec_conv(&sh, 0, 0, 16, &shine) || shine > FX_INT(10000))
    shine = FX_INT(10000);
  if (!rd_dec(r, &t) || !rd_dec(r, &ior)) return 0;
  if (r->pass == 1) {
    if (++r->nmat > SCN_MAX_MATS) return rd_fail_kw(r, "too many materials");
  } else {
    scn_mat *m = &r->s->mats[r->s->nmats];
    for (i = 0; i < 3; i++) {
      m->col[i] = col[i];
      if (!rd_kd(r, &kd, &c[i], &m->kd[i])) return 0;
    }
    m->ks = kx > FX_ONE ? FX_ONE : kx;
    m->shine = shine;
    m->line = (int)r->kl;
    r->s->nmats++;
    if (!t.zero && !t.neg && r->s->ntransparent++ == 0) r->s->t_line = m->line;
  }
  return 1;
}

/* s x y z r. */
static int st_sphere(rd *r)
{
  dec_num d;
  v3 c;
  fx rad;
  dec_est a, ar;
  scn_prim *p;
  if (!rd_point(r, &c, &a) || !rd_len(r, &d, &rad, &ar)) return 0;
  if (d.zero) return rd_fail_dec(r, "sphere of radius 0", &d);
  rd_extent(r, dec_est_add(a, ar));
  p = rd_prim(r, SCN_SPHERE);
  if (p) { p->a = c; p->ra = rad; }
  return !r->failed;
}

/* c bx by bz br ax ay az ar. */
static int st_cone(rd *r)
{
  dec_num d;
  v3 b, t;
  fx rb, rt;
  dec_est a1, a2, r1, r2;
  scn_prim *p;
  if (!rd_point(r, &b, &a1) || !rd_len(r, &d, &rb, &r1) ||
      !rd_point(r, &t, &a2) || !rd_len(r, &d, &rt, &r2)) return 0;
  rd_extent(r, dec_est_max(dec_est_add(a1, r1), dec_est_add(a2, r2)));
  if (r->pass == 2 && b.x == t.x && b.y == t.y && b.z == t.z)
    return rd_fail_kw(r, "cone of zero length");
  p = rd_prim(r, SCN_CONE);
  if (p) { p->a = b; p->b = t; p->ra = rb; p->rb = rt; }
  return !r->failed;
}

/* p n + n points, pp n + n (point, normal). */
static int rd_poly(rd *r, int patch)
{
  dec_num cnt;
  long n, i;
  scn_prim *p;
  dec_est a;
  v3 pt, nr;
  cnt.s = r->t + r->tk; cnt.n = r->tn; cnt.line = r->tl;
  if (!rd_int(r, 0, 0x7FFFFFFFL, &n, "bad vertex count")) return 0;
  if (n < 3) return rd_fail_dec(r, "polygon needs at least 3 vertices", &cnt);
  if (n > SCN_MAX_POLYV) return rd_fail_dec(r, "too many vertices in a polygon", &cnt);
  if (r->pass == 1) {
    r->nvert += n;
    if (r->nvert > SCN_MAX_VERTS) return rd_fail_dec(r, "too many vertices", &cnt);
  }
  p = rd_prim(r, patch ? SCN_PATCH : SCN_POLY);
  if (r->failed) return 0;
  if (p) { p->v0 = r->s->nverts; p->nv = (int)n; }
  for (i = 0; i < n; i++) {
    if (!rd_point(r, &pt, &a)) return 0;
    rd_extent(r, a);
    nr = v3_make(0, 0, 0);
    if (patch && !rd_dir(r, &nr, "zero-length normal", 1)) return 0;
    if (p) {
      scn_vert *v = &r->s->verts[r->s->nverts++];
      v->p = pt;
      v->n = nr;
    }
  }
  return 1;
}

/* dish vx vy vz ax ay az f r, cap vx vy vz ax ay az R r. */
static int rd_mirror(rd *r, int cap)
{
  dec_num df, dr;
  v3 v, ax;
  fx f, rim;
  dec_est a, af, ar;
  scn_prim *p;
  if (!rd_point(r, &v, &a) ||
      !rd_dir(r, &ax, cap ? "zero-length cap axis" : "zero-length dish axis", 0) ||
      !rd_len(r, &df, &f, &af)) return 0;
  if (cap && df.zero) return rd_fail_dec(r, "cap radius must not be 0", &df);
  if (!cap && (df.zero || df.neg))
    return rd_fail_dec(r, "focal length must be positive", &df);
  if (!rd_len(r, &dr, &rim, &ar)) return 0;
  if (dr.zero || dr.neg) return rd_fail_dec(r, "rim radius must be positive", &dr);
  if (cap && r->pass == 2 && rim > fx_abs(f))
    return rd_fail_dec(r, "rim radius larger than the sphere", &dr);
  rd_extent(r, dec_est_add(a, dec_est_add(af, ar)));
  p = rd_prim(r, cap ? SCN_CAP : SCN_DISH);
  if (p) { p->a = v; p->b = ax; p->ra = f; p->rb = rim; }
  return !r->failed;
}

/* quality key value ... (or key=value, the form of -q): pairs until the
** next statement. */
static int st_quality(rd *r)
{
  int got = 0;
  char why[80], msg[100];
  while (r->tn > 0 && !tok_kw(r)) {
    long kk = r->tk, kn = r->tn, kl = r->tl, e = 0, vk, vn;
    int c;
    while (e < kn && r->t[kk + e] != '=') e++;
    if (e < kn) { vk = kk + e + 1; vn = kn - e - 1; kn = e; }
    else {
      rd_next(r);
      if (r->tn == 0) return rd_fail(r, "missing quality value");
      vk = r->tk; vn = r->tn;
    }
    c = knob_set(&r->s->q, r->t + kk, kn, r->t + vk, vn, why, (int)sizeof why);
    if (c == 1) return rd_fail_at(r, "unknown quality key (accepted: "
                                  KNOB_KEYS ")", r->t + kk, kn, kl);
    if (c == 2) {
      fmt_str(msg, (int)sizeof msg, "bad quality value: %s", why);
      return rd_fail(r, msg);
    }
    rd_next(r);
    got = 1;
  }
  if (!got) return rd_fail(r, "missing quality key");
  r->s->q_line = (int)r->kl;
  return 1;
}

/* effects word ...: words until the next statement. */
static int st_effects(rd *r)
{
  int got = 0, e = 0;
  while (r->tn > 0 && !tok_kw(r)) {
    int b = knob_effect(r->t + r->tk, r->tn);
    if (b < 0) return rd_fail(r, "unknown effect (accepted: " KNOB_WORDS ")");
    e |= b;
    got = 1;
    rd_next(r);
  }
  if (!got) return rd_fail(r, "missing effect");
  r->s->effects = e;
  r->s->effects_given = 1;
  return 1;
}

static int st_l(rd *r) { return rd_light(r, 1); }
static int st_light(rd *r) { return rd_light(r, 0); }
static int st_p(rd *r) { return rd_poly(r, 0); }
static int st_pp(rd *r) { return rd_poly(r, 1); }
static int st_dish(rd *r) { return rd_mirror(r, 0); }
static int st_cap(rd *r) { return rd_mirror(r, 1); }
static int st_bg(rd *r) { r->bg_given = 1; return rd_rad3(r, r->bgd); }
static int st_ambient(rd *r) { r->am_given = 1; return rd_rad3(r, r->amd); }
static int st_exposure(rd *r)
{
  dec_num d; return rd_fxpos(r, &d, &r->s->exposure, "negative exposure");
}
static int st_memory(rd *r)             /* memory SIZE: quality mem=SIZE */
{
  char why[80];
  if (r->tn == 0 || tok_kw(r) || knob_set(&r->s->q, "mem", 3, r->t + r->tk, r->tn, why, 80))
    return rd_fail(r, "memory wants a size: bytes, or with K, M or G (16M)");
  rd_next(r); return 1;
}

/* The statements: a keyword and its reader, which starts after the
** keyword.  A new statement is one row. */
static const struct scn_stmt {
  const char *kw;
  int (*read)(rd *r);
} scn_stmts[] = {
  { "v", st_view }, { "b", st_bg }, { "l", st_l }, { "f", st_mat },
  { "c", st_cone }, { "s", st_sphere }, { "p", st_p }, { "pp", st_pp },
  { "light", st_light }, { "ambient", st_ambient },
  { "exposure", st_exposure }, { "dish", st_dish }, { "cap", st_cap },
  { "effects", st_effects }, { "quality", st_quality }, { "memory", st_memory },
  { 0, 0 }
};

/* The row of the lookahead's keyword, or -1. */
static int tok_stmt(const rd *r)
{
  int i;
  for (i = 0; scn_stmts[i].kw; i++)
    if (tok_is(r, scn_stmts[i].kw)) return i;
  return -1;
}

static int tok_kw(const rd *r)
{
  return tok_stmt(r) >= 0;
}

/* One statement at the lookahead. */
static int rd_stmt(rd *r)
{
  dec_num d;
  int i = tok_stmt(r);
  r->kk = r->tk; r->kn = r->tn; r->kl = r->tl;
  r->nstmt++;
  if (i >= 0) {
    rd_next(r);
    return scn_stmts[i].read(r);
  }
  if (dec_parse(r->t + r->tk, r->tn, &d))
    return rd_fail(r, "number where a statement was expected");
  return rd_fail(r, "unknown statement");
}

/* One pass over the whole text. */
static int rd_run(rd *r, int pass)
{
  r->pass = pass;
  r->pos = 0; r->line = 1; r->prevline = 1;
  r->nstmt = 0;
  rd_scan(r);
  while (r->tn > 0 && !r->failed) rd_stmt(r);
  return !r->failed;
}

/* Scene defaults (everything not in the file). */
static void scn_defaults(scn_scene *s)
{
  int i;
  s->from = s->at = v3_make(0, 0, 0);
  s->up = v3_make(0, 0, FX_ONE);
  s->angle = FX_INT(45);
  s->hither = 0;
  s->resx = s->resy = 256;
  s->angle_line = s->res_line = 0;
  for (i = 0; i < 3; i++) s->bg[i] = s->ambient[i] = 0;
  s->exposure = FX_ONE;
  s->effects = SCN_FX_ALL; s->effects_given = 0;
  s->q.shadow = ZB_DEF_SHADOW; s->q.zem = ZB_DEF_ZEM; s->q.tess = ZB_DEF_TESS;
  s->q.tesserr = ZB_DEF_TESSERR;
  s->q.curv = s->q.palette = s->q.dither = s->q.planar = 1;
  s->q.mirgrid = 1;
  s->q.mirtrace = 1;
  s->q.recv = ZB_DEF_RECV;
  s->q.filter = ZB_DEF_FILTER; s->q.lpstep = ZB_DEF_LPSTEP; s->q.lpadapt = 1;
  s->q.shade = 1;
  s->q.mem = 0;
  s->q.err = 0;
  s->q.aa = 1;
  s->q_line = 0;
  s->geo_log2 = s->rad_log2 = 0;
  s->ntransparent = s->t_line = 0;
  s->nmats = s->nlights = s->nprims = s->nverts = 0;
}

static void scn_init(scn_scene *s)
{
  s->mats = 0; s->lights = 0; s->prims = 0; s->verts = 0;
  s->oom = 0;
  scn_defaults(s);
}

/* An array of n elements of size sz (NULL for n = 0 is fine). */
static void *scn_array(long n, unsigned long sz, int *ok)
{
  void *p;
  if (n <= 0) return 0;
  p = plat_alloc((unsigned long)n * sz);
  if (!p) *ok = 0;
  return p;
}

/* D2 = |a - b|^2 exactly, in units of 2^-32 (coordinates 16.16). */
static int d2_big(v3 a, v3 b, dec_big *D2)
{
  fx d[3];
  d[0] = fx_sub(a.x, b.x); d[1] = fx_sub(a.y, b.y); d[2] = fx_sub(a.z, b.z);
  return dec_big_sumsq(D2, d, 3);
}

/* rad_log2 (scn.h: SCN_E_LOG2), also into *rr; g30 as in rd_finish. */
static int rd_rad(rd *r, long *rr, zb_u32 g30)
{
  scn_scene *s = r->s;
  dec_est a, e, mx = dec_est_make(0, 0), pi = dec_est_make(SCN_PI30, -30);
  long i, re = SCN_RAD_MIN + SCN_E_LOG2;       /* log2 bound of E */
  int c;
  for (i = 0; i < s->nlights; i++) {
    dec_big t;
    if (!d2_big(s->lights[i].pos, s->at, &t)) return 0;
    for (c = 0; c < 3; c++) {
      if (!r->ls[i].nff) {        /* I; E <= I / 2^floor(log2 D^2), or I */
        dec_estimate(&r->ls[i].c[c], &a); if (a.m) a.e -= 2L * r->g;
        e = a; e.e -= t.n ? dec_est_log2up(dec_est_big(&t)) - 33 : 0;
      } else {                                    /* E = pi c, I = E D^2 */
        if (r->ls[i].has) dec_estimate(&r->ls[i].c[c], &e); else e = dec_est_make(g30, -30);
        e = dec_est_mul(pi, e); a = dec_est_mul(e, dec_est_big(&t)); a.e -= 32;
      }
      mx = dec_est_max(mx, a);
      if (e.m && dec_est_log2up(e) > re) re = dec_est_log2up(e);
    }
  }
  for (c = 0; c < 6; c++)                         /* background, ambient */
    if ((c < 3 ? r->bg_given : r->am_given) && dec_estimate(c < 3 ? &r->bgd[c] :
        &r->amd[c - 3], &e) && e.m && dec_est_log2up(e) > re) re = dec_est_log2up(e);
  *rr = re > SCN_RAD_MIN + SCN_E_LOG2 ? re - SCN_E_LOG2 : 0;
  if (mx.m && dec_est_log2up(mx) - 4 < *rr) *rr = dec_est_log2up(mx) - 4;
  if (mx.m && dec_est_log2up(mx) - SCN_I_LOG2 > *rr) *rr = dec_est_log2up(mx) - SCN_I_LOG2;
  if (*rr < SCN_RAD_MIN) *rr = SCN_RAD_MIN;
  if (*rr > SCN_RAD_MAX) return rd_fail_at(r, "light too bright", "", 0, r->prevline);
  s->rad_log2 = r->r = (int)*rr;
  return 1;
}

/* After pass 2: hither default, rad_log2 and every radiometric value.
** Internal value = real * 2^(16 - rad_log2) in 16.16, real intensities of
** 'light' at canonical scale being I * 2^(-2 geo_log2). */
static int rd_finish(rd *r)
{
  scn_scene *s = r->s;
  zb_u32 g30 = r->nnff > 0 ? dec_rsqrt(r->nnff, 58)   /* 2^30 / (2 sqrt(n)) */ : 0;
  dec_big M, D;
  long i, rr;
  int c;
  if (!r->hither_given) s->hither = FX_ONE / 32;   /* 1/1024 of the box */
  if (s->hither == 0) s->hither = 1;
  if (!rd_rad(r, &rr, g30)) return 0;
  for (i = 0; i < s->nlights; i++) {
    scn_lst *l = &r->ls[i];
    scn_light *L = &s->lights[i];
    if (l->nff) {
      dec_big t, p;
      if (!d2_big(L->pos, s->at, &t)) return 0;
      dec_big_set(&p, SCN_PI30);
      if (!dec_big_mul(&M, &t, &p)) return 0;
    }
    for (c = 0; c < 3; c++) {
      int ok;
      if (!l->nff) {
        ok = dec_conv(&l->c[c], 0, 0, 16 - 2L * r->g - rr, &L->I[c]);
      } else if (l->has) {
        ok = dec_conv(&l->c[c], 0, &M, 16 - rr - 62, &L->I[c]);
      } else {
        zb_u32 q;
        dec_big_set(&D, g30);
        ok = dec_core(&D, &M, 0, 16 - rr - 92, &q) && q <= 0x7FFFFFFFUL;
        if (ok) L->I[c] = (fx)q;
      }
      if (!ok) {
        const dec_num *d = l->has ? &l->c[c] : 0;
        if (d) return rd_fail_dec(r, "intensity out of range", d);
        return rd_fail_at(r, "intensity out of range", "l", 1, L->line);
      }
    }
  }
  for (c = 0; c < 3; c++) {
    if (r->bg_given && !dec_conv(&r->bgd[c], 0, 0, 16 - rr, &s->bg[c]))
      return rd_fail_dec(r, "radiance out of range", &r->bgd[c]);
    if (r->am_given && !dec_conv(&r->amd[c], 0, 0, 16 - rr, &s->ambient[c]))
      return rd_fail_dec(r, "irradiance out of range", &r->amd[c]);
  }
  return 1;
}

/* A UTF-8 byte-order mark before the text, and the DOS end of file ^Z
** (the first one ends the text: CP/M and DOS editors pad with them), are
** not part of the scene. */
static void scn_trim(rd *r)
{
  const unsigned char *t = (const unsigned char *)r->t;
  long i;
  if (r->len >= 3 && t[0] == 0xEF && t[1] == 0xBB && t[2] == 0xBF) {
    r->t += 3;
    r->len -= 3;
  }
  for (i = 0; i < r->len && r->t[i] != 0x1A; i++) ;
  r->len = i;
}

int scn_parse(scn_scene *s, const char *name, const char *text, long len,
              char *err, int n)
{
  rd r;
  int ok = 1;
  long gl;
  scn_init(s);
  if (err && n > 0) err[0] = '\0';
  r.s = s; r.name = name ? name : "?"; r.t = text ? text : ""; r.len = text ? len : 0;
  if (r.len < 0) r.len = 0;
  scn_trim(&r);
  r.err = err; r.nerr = n; r.failed = 0;
  r.g = r.r = 0;
  r.maxlen = r.maxa = dec_est_make(0, 0);
  r.maxd.s = ""; r.maxd.n = 0; r.maxd.line = 1;
  r.nmat = r.nlight = r.nnff = r.nprim = r.nvert = 0;
  r.view = r.hither_given = r.bg_given = r.am_given = 0;
  r.ls = 0;
  r.kk = r.kn = 0; r.kl = 1;
  if (!rd_run(&r, 1)) return 0;
  if (r.nstmt == 0) return rd_fail(&r, "empty scene");
  if (!r.view) return rd_fail(&r, "missing view ('v')");
  gl = r.maxlen.m ? dec_est_log2up(r.maxlen) - 5 : 0;
  if (gl > SCN_GEO_MAX) return rd_fail_dec(&r, "scene too large", &r.maxd);
  if (gl < SCN_GEO_MIN) gl = SCN_GEO_MIN;
  r.g = (int)gl;
  scn_defaults(s);
  s->geo_log2 = r.g;
  s->mats = (scn_mat *)scn_array(r.nmat, sizeof(scn_mat), &ok);
  s->lights = (scn_light *)scn_array(r.nlight, sizeof(scn_light), &ok);
  s->prims = (scn_prim *)scn_array(r.nprim, sizeof(scn_prim), &ok);
  s->verts = (scn_vert *)scn_array(r.nvert, sizeof(scn_vert), &ok);
  r.ls = (scn_lst *)scn_array(r.nlight, sizeof(scn_lst), &ok);
  if (!ok) {
    s->oom = 1;
    rd_fail_at(&r, "out of memory", "", 0, 1);
  } else {
    r.hither_given = r.bg_given = r.am_given = 0;
    if (rd_run(&r, 2)) rd_finish(&r);
  }
  if (r.ls) plat_free(r.ls);
  return !r.failed;
}

int scn_load(scn_scene *s, const char *path, char *err, int n)
{
  plat_file *f;
  char *buf = 0;
  long cap = 0, len = 0, got;
  int ok;
  scn_init(s);
  if (err && n > 0) err[0] = '\0';
  f = plat_open(path, 0);
  if (!f) {
    if (err && n > 0) fmt_str(err, n, "%s: cannot open file", path);
    return 0;
  }
  for (;;) {
    if (len == cap) {
      long nc = cap ? cap * 2 : 65536L;
      char *nb;
      long i;
      if (cap >= SCN_MAX_FILE) {
        if (err && n > 0) fmt_str(err, n, "%s: file too large", path);
        break;
      }
      nb = (char *)plat_alloc((unsigned long)nc);
      if (!nb) {
        s->oom = 1;
        if (err && n > 0) fmt_str(err, n, "%s: out of memory", path);
        break;
      }
      for (i = 0; i < len; i++) nb[i] = buf[i];
      if (buf) plat_free(buf);
      buf = nb; cap = nc;
    }
    got = plat_read(f, buf + len, cap - len);
    if (got < 0) {
      if (err && n > 0) fmt_str(err, n, "%s: read error", path);
      break;
    }
    if (got == 0) { cap = -1; break; }
    len += got;
  }
  plat_close(f);
  ok = cap == -1 && scn_parse(s, path, buf, len, err, n);
  if (buf) plat_free(buf);
  return ok;
}

void scn_free(scn_scene *s)
{
  if (s->mats) plat_free(s->mats);
  if (s->lights) plat_free(s->lights);
  if (s->prims) plat_free(s->prims);
  if (s->verts) plat_free(s->verts);
  scn_init(s);
}
