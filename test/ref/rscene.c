/*
** rscene.c -- scene reading for the double-precision reference (rref_load).
** Token based (not line based), '#' comments, the statements and meanings of
** doc/SCENES.txt.  Lengths stay in world units (no canonical box).
*/
#define _POSIX_C_SOURCE 200809L     /* clock_gettime (rtool_now) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <ctype.h>
#include <time.h>
#include "rref.h"

typedef struct {
  const char *path;
  char *text; long len, pos;
  int line, tokline;
  char tok[128];
  char *err; int nerr;
  int failed;
} lexer;

static int lex_next(lexer *L) {
  long i = 0;
  for (;;) {
    while (L->pos < L->len && isspace((unsigned char)L->text[L->pos])) {
      if (L->text[L->pos] == '\n') L->line++;
      L->pos++;
    }
    if (L->pos < L->len && L->text[L->pos] == '#') {
      while (L->pos < L->len && L->text[L->pos] != '\n') L->pos++;
      continue;
    }
    break;
  }
  L->tokline = L->line;
  if (L->pos >= L->len) { L->tok[0] = 0; return 0; }
  while (L->pos < L->len && !isspace((unsigned char)L->text[L->pos]) &&
         L->text[L->pos] != '#') {
    if (i < (long)sizeof L->tok - 1) L->tok[i++] = L->text[L->pos];
    L->pos++;
  }
  L->tok[i] = 0;
  return 1;
}

/* Peeks whether the next token is a number (without consuming it). */
static int lex_peek_number(lexer *L) {
  long p = L->pos; int line = L->line, tl = L->tokline, r;
  char save[128]; char *end;
  memcpy(save, L->tok, sizeof save);
  r = lex_next(L);
  if (r) { strtod(L->tok, &end); r = (*end == 0 && end != L->tok); }
  L->pos = p; L->line = line; L->tokline = tl;
  memcpy(L->tok, save, sizeof save);
  return r;
}

static void lex_fail(lexer *L, const char *msg) {
  if (!L->failed)
    snprintf(L->err, L->nerr, "%s:%d: %s near '%s'", L->path, L->tokline, msg, L->tok);
  L->failed = 1;
}

static double lex_num(lexer *L) {
  char *end; double v;
  if (L->failed) return 0;
  if (!lex_next(L)) { lex_fail(L, "number expected, end of file"); return 0; }
  v = strtod(L->tok, &end);
  if (*end || end == L->tok || !isfinite(v)) { lex_fail(L, "number expected"); return 0; }
  return v;
}

static d3 lex_vec(lexer *L) {
  double x = lex_num(L), y = lex_num(L), z = lex_num(L);
  return d3v(x, y, z);
}

static const char *stmts[] = {"v", "b", "l", "f", "c", "s", "p", "pp", "light",
  "ambient", "exposure", "dish", "cap", "effects", "quality", 0};

static int is_stmt(const char *t) {
  int i;
  for (i = 0; stmts[i]; i++) if (!strcmp(t, stmts[i])) return 1;
  return 0;
}

static int peek_is_stmt(lexer *L) {
  long p = L->pos; int line = L->line, tl = L->tokline, r;
  char save[128];
  memcpy(save, L->tok, sizeof save);
  r = lex_next(L) ? is_stmt(L->tok) : 1;
  L->pos = p; L->line = line; L->tokline = tl;
  memcpy(L->tok, save, sizeof save);
  return r;
}

static rprim *add_prim(rscene *s, int kind, int line) {
  rprim *p;
  s->prims = realloc(s->prims, (size_t)(s->nprims + 1) * sizeof *s->prims);
  p = &s->prims[s->nprims++];
  memset(p, 0, sizeof *p);
  p->kind = kind; p->mat = s->nmats - 1; p->line = line;
  return p;
}

static void add_vert(rscene *s, d3 p, d3 n) {
  s->verts = realloc(s->verts, (size_t)(s->nverts + 1) * sizeof *s->verts);
  s->vnorm = realloc(s->vnorm, (size_t)(s->nverts + 1) * sizeof *s->vnorm);
  s->verts[s->nverts] = p; s->vnorm[s->nverts] = n; s->nverts++;
}

/* Derived data: frames, polygon normals, bounding spheres. */
static int finish_prim(rscene *s, rprim *p, lexer *L) {
  int i;
  switch (p->kind) {
  case R_SPHERE:
    p->inside = p->r < 0; p->r = fabs(p->r);
    if (p->r <= 0) { lex_fail(L, "sphere radius must not be 0"); return 0; }
    p->bc = p->c; p->br = p->r; break;
  case R_CONE:
    p->inside = p->r0 < 0 && p->r1 < 0;
    p->r0 = fabs(p->r0); p->r1 = fabs(p->r1);
    p->len = d3len(d3sub(p->p, p->c));
    if (p->len <= 0) { lex_fail(L, "cone axis has zero length"); return 0; }
    p->a = d3unit(d3sub(p->p, p->c));
    p->e1 = d3perp(p->a); p->e2 = d3cross(p->a, p->e1);
    p->bc = d3mul(d3add(p->c, p->p), 0.5);
    p->br = sqrt(0.25 * p->len * p->len + fmax(p->r0, p->r1) * fmax(p->r0, p->r1));
    break;
  case R_DISH:
    if (p->f <= 0 || p->rim <= 0) { lex_fail(L, "dish needs f > 0 and r > 0"); return 0; }
    p->a = d3unit(p->a); p->e1 = d3perp(p->a); p->e2 = d3cross(p->a, p->e1);
    { double hz = p->rim * p->rim / (4 * p->f);
      p->bc = d3mad(p->c, p->a, 0.5 * hz); p->br = sqrt(0.25 * hz * hz + p->rim * p->rim); }
    break;
  case R_CAP:
    if (p->R == 0 || p->rim <= 0 || p->rim > fabs(p->R)) {
      lex_fail(L, "cap needs 0 < r <= |R|"); return 0; }
    p->a = d3unit(p->a); p->e1 = d3perp(p->a); p->e2 = d3cross(p->a, p->e1);
    p->p = d3mad(p->c, p->a, p->R);            /* sphere centre */
    { double R = fabs(p->R), hz = R - sqrt(R * R - p->rim * p->rim);
      p->bc = d3mad(p->c, p->a, p->R > 0 ? 0.5 * hz : -0.5 * hz);
      p->br = sqrt(0.25 * hz * hz + p->rim * p->rim); }
    break;
  case R_POLY: case R_PATCH: {
    d3 n = d3v(0, 0, 0), c = d3v(0, 0, 0); double rr = 0;
    if (p->nv < 3) { lex_fail(L, "polygon needs 3 vertices"); return 0; }
    for (i = 0; i < p->nv; i++) {          /* Newell's normal */
      d3 a = s->verts[p->v0 + i], b = s->verts[p->v0 + (i + 1) % p->nv];
      n.x += (a.y - b.y) * (a.z + b.z); n.y += (a.z - b.z) * (a.x + b.x);
      n.z += (a.x - b.x) * (a.y + b.y);
      c = d3add(c, a);
    }
    if (d3len(n) == 0) { lex_fail(L, "degenerate polygon"); return 0; }
    p->n = d3unit(n);
    p->ax = fabs(p->n.x) > fabs(p->n.y) ? (fabs(p->n.x) > fabs(p->n.z) ? 0 : 2)
                                        : (fabs(p->n.y) > fabs(p->n.z) ? 1 : 2);
    c = d3mul(c, 1.0 / p->nv);
    for (i = 0; i < p->nv; i++) rr = fmax(rr, d3len(d3sub(s->verts[p->v0 + i], c)));
    p->bc = c; p->br = rr; p->c = s->verts[p->v0];
    break; }
  }
  return 1;
}

int rref_load(rscene *s, const char *path, char *err, int n) {
  lexer L; FILE *f; int i;
  memset(s, 0, sizeof *s);
  memset(&L, 0, sizeof L);
  L.path = path; L.err = err; L.nerr = n; L.line = 1;
  s->up = d3v(0, 1, 0); s->from = d3v(0, 0, 1); s->at = d3v(0, 0, 0);
  s->angle = 45; s->w = 200; s->h = 200; s->exposure = 1;
  f = fopen(path, "rb");
  if (!f) { snprintf(err, n, "%s: cannot open", path); return 0; }
  fseek(f, 0, SEEK_END); L.len = ftell(f); fseek(f, 0, SEEK_SET);
  L.text = malloc((size_t)L.len + 1);
  if (fread(L.text, 1, (size_t)L.len, f) != (size_t)L.len) L.len = 0;
  fclose(f);
  /* default material before any 'f': white diffuse */
  s->mats = malloc(sizeof *s->mats); s->nmats = 1;
  s->mats[0].kd[0] = s->mats[0].kd[1] = s->mats[0].kd[2] = 1; s->mats[0].ks = 0;
  while (!L.failed && lex_next(&L)) {
    char *t = L.tok; int line = L.tokline;
    if (!strcmp(t, "v")) {
      while (!L.failed && !peek_is_stmt(&L)) {
        lex_next(&L);
        if (!strcmp(L.tok, "from")) s->from = lex_vec(&L);
        else if (!strcmp(L.tok, "at")) s->at = lex_vec(&L);
        else if (!strcmp(L.tok, "up")) s->up = lex_vec(&L);
        else if (!strcmp(L.tok, "angle")) s->angle = lex_num(&L);
        else if (!strcmp(L.tok, "hither")) s->hither = lex_num(&L);
        else if (!strcmp(L.tok, "resolution")) { s->w = (int)lex_num(&L); s->h = (int)lex_num(&L); }
        else lex_fail(&L, "unknown view keyword");
      }
    } else if (!strcmp(t, "b")) {
      for (i = 0; i < 3; i++) s->bg[i] = lex_num(&L);
    } else if (!strcmp(t, "l") || !strcmp(t, "light")) {
      int k = s->nlights, nff = !strcmp(t, "l");
      if (k >= 64) { lex_fail(&L, "too many lights"); break; }
      s->lpos[k] = lex_vec(&L);
      s->lnff[k] = nff; s->lhascol[k] = 0;
      if (!nff || lex_peek_number(&L)) {
        for (i = 0; i < 3; i++) s->lcol[k][i] = lex_num(&L);
        s->lhascol[k] = 1;
      }
      for (i = 0; i < 3; i++) s->lI[k][i] = s->lcol[k][i];
      s->nnff += nff; s->nlights++;
    } else if (!strcmp(t, "ambient")) {
      for (i = 0; i < 3; i++) s->ambient[i] = lex_num(&L);
    } else if (!strcmp(t, "exposure")) {
      s->exposure = lex_num(&L);
    } else if (!strcmp(t, "f")) {
      double c[3], kd, ks;
      for (i = 0; i < 3; i++) c[i] = lex_num(&L);
      kd = lex_num(&L); ks = lex_num(&L); lex_num(&L); lex_num(&L); lex_num(&L);
      s->mats = realloc(s->mats, (size_t)(s->nmats + 1) * sizeof *s->mats);
      for (i = 0; i < 3; i++) s->mats[s->nmats].kd[i] = kd * c[i];
      s->mats[s->nmats].ks = ks;
      s->nmats++;
    } else if (!strcmp(t, "s")) {
      rprim *p = add_prim(s, R_SPHERE, line);
      p->c = lex_vec(&L); p->r = lex_num(&L);
      if (!L.failed) finish_prim(s, p, &L);
    } else if (!strcmp(t, "c")) {
      rprim *p = add_prim(s, R_CONE, line);
      p->c = lex_vec(&L); p->r0 = lex_num(&L); p->p = lex_vec(&L); p->r1 = lex_num(&L);
      if (!L.failed) finish_prim(s, p, &L);
    } else if (!strcmp(t, "dish")) {
      rprim *p = add_prim(s, R_DISH, line);
      p->c = lex_vec(&L); p->a = lex_vec(&L); p->f = lex_num(&L); p->rim = lex_num(&L);
      if (!L.failed) finish_prim(s, p, &L);
    } else if (!strcmp(t, "cap")) {
      rprim *p = add_prim(s, R_CAP, line);
      p->c = lex_vec(&L); p->a = lex_vec(&L); p->R = lex_num(&L); p->rim = lex_num(&L);
      if (!L.failed) finish_prim(s, p, &L);
    } else if (!strcmp(t, "p") || !strcmp(t, "pp")) {
      int patch = !strcmp(t, "pp"), nv = (int)lex_num(&L), v0 = s->nverts;
      rprim *p;
      if (nv < 3 || nv > 100000) { lex_fail(&L, "bad vertex count"); break; }
      for (i = 0; i < nv && !L.failed; i++) {
        d3 a = lex_vec(&L), b = d3v(0, 0, 0);
        if (patch) b = d3unit(lex_vec(&L));
        add_vert(s, a, b);
      }
      p = add_prim(s, patch ? R_PATCH : R_POLY, line);
      p->v0 = v0; p->nv = nv;
      if (!L.failed) finish_prim(s, p, &L);
    } else if (!strcmp(t, "effects") || !strcmp(t, "quality")) {
      while (!peek_is_stmt(&L)) lex_next(&L);   /* not the reference's business */
    } else {
      lex_fail(&L, "unknown statement");
    }
  }
  free(L.text);
  if (L.failed) return 0;
  /* NFF lights: I = pi * c * D^2, c = colour or 1/(2 sqrt(N)) grey. */
  for (i = 0; i < s->nlights; i++) if (s->lnff[i]) {
    double D = d3len(d3sub(s->lpos[i], s->at)), g = 1.0 / (2.0 * sqrt((double)s->nnff));
    int c;
    for (c = 0; c < 3; c++)
      s->lI[i][c] = M_PI * (s->lhascol[i] ? s->lcol[i][c] : g) * D * D;
  }
  {
    double sc = 1e-30;
    for (i = 0; i < s->nprims; i++)
      sc = fmax(sc, d3len(s->prims[i].bc) + s->prims[i].br);
    sc = fmax(sc, d3len(s->from));
    s->scale = sc;
  }
  return 1;
}

void rref_free(rscene *s) {
  free(s->mats); free(s->prims); free(s->verts); free(s->vnorm);
  memset(s, 0, sizeof *s);
}

void rtool_init(rtool *t, const char *out) {
  t->out = out; t->pre = t->prev = t->scene = NULL;
  t->w = t->h = 0; t->erode = 1; t->expo = -1;
}

int rtool_arg(rtool *t, rrender *rr, int argc, char **argv, int *i) {
  const char *a = argv[*i], *v = *i + 1 < argc ? argv[*i + 1] : NULL;
  int val = 1;
  if (!strcmp(a, "-o") && v) t->out = v;
  else if (!strcmp(a, "-c") && v) t->pre = v;
  else if (!strcmp(a, "-p") && v) t->prev = v;
  else if (!strcmp(a, "-r") && v) { if (sscanf(v, "%dx%d", &t->w, &t->h) != 2) return -1; }
  else if (!strcmp(a, "-aa") && v) rr->aa = atoi(v);
  else if (!strcmp(a, "-b") && v) rr->bounces = atoi(v);
  else if (!strcmp(a, "-e") && v) t->expo = atof(v);
  else {
    val = 0;
    if (!strcmp(a, "-noerode")) t->erode = 0;
    else if (!strcmp(a, "-v")) rr->verbose = 1;
    else if (a[0] != '-') { if (t->scene) return -1; t->scene = a; }
    else return 0;
  }
  *i += val;
  return 1;
}

double rtool_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}
