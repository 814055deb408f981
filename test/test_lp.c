/*
** test_lp.c -- the light pass's steps (src/lp.c: beam_incident,
** beam_wavefront, beam_footprint, beam_splat), each against the closed
** forms of doc/DESIGN.txt section 4 (C99 + libm; run from the repository root).
** lp.c is included whole: its steps are static, so that the one-unit
** DOS build inlines them as before.
**
**  wavefront-flat       synthetic: S = 0, angles 0..80 deg, d1 0.3..20:
**                       Q11 = Q22 = 1/d1 to 2^-15 (2 ulp), Q12 = 0.
**  wavefront-sphere     synthetic: inside of a sphere of radius R at normal
**                       incidence: Q11 = Q22 = 1/d1 - 2/R, Q12 = 0, to
**                       2^-14 (the mirror equation).
**  wavefront-paraboloid synthetic: paraboloid z = rho^2/4f (f = 0.5, 1, 2),
**                       the light at its focus, its analytic shape operator
**                       at rho = 0 .. 1.2 f: Q_r = 0, |Q_ij| <= 2^-11.
**  incident-flat        scenes/flat.nff, every 7th shadow texel on the
**                       mirror (lpstep 1 and 3): W, d1, |dir|^3, cos and r
**                       against the exact ray through the sample's centre
**                       met with the mirror's plane: |W| to 2^-14, d1 and
**                       |dir|^3 to 2^-14 relative, cos to 2^-14, r to
**                       2^-14 rad; the normal is the plane's and S = 0.
**  incident-paraboloid  test/mirror/wall.nff (the light at the focus),
**                       every 5th texel: r along the axis to 0.25 degree
**                       (the tessellated normal's error); then
**                       beam_wavefront on it: |Q_ij| <= 3% of 1/d1 (the
**                       interpolated shape operator's error).
**  footprint-flat       flat.nff, every 3rd lpstep-2 texel whose reflected
**                       ray meets the floor, run through all the steps:
**                       the reflected wavefront is the mirror-image
**                       source's, so the beam disc (radius a = d1 sqrt dw,
**                       dw = side^2/|dir|^3) has grown to a (d1 + d)/d1 at
**                       the floor (d the closed-form distance); projected
**                       along r onto the floor and into the map's texels
**                       (the map projection differentiated numerically):
**                       C = E E^T + I to 1% of its largest entry, hx, hy
**                       to 1%, centre (u, v) to 1/32 texel.  The growth
**                       must reach 1.5 and change C by > 10% (the check
**                       tells it).  Beams near the LP_MAXSIDE clamps and
**                       grazing receivers (|r.m| < 1/64) are left out.
**  footprint-paraboloid wall.nff, rays meeting the wall: collimated, the
**                       beam stays the disc of radius a (d1 from the ray
**                       met with the exact paraboloid), projected along the
**                       axis onto the wall: C and hx, hy to 1%, centre to
**                       1/4 texel (W lies on a facet, not the paraboloid).
**  splat                flat.nff footprints inside one map face: the flux
**                       deposited sums to the beam's within (1 + val) ulp
**                       per entry, all of it on entries of the texels of
**                       the ellipse's box; each entry's share is
**                       (1 - x^T C^-1 x) / sum over the receiver's entries
**                       to 2^-12; a splat finds nothing only when no
**                       texel under it holds the receiver.  Weights must
**                       differ by > 1.5 x (the check tells a flat splat).
**  adapt-conserve       adaptive sampling (lp_run, lpadapt on) on
**                       scenes/dish.nff and cap.nff, refined three ways
**                       (footprint half a texel, 4 texels, and every block
**                       forced to the finest): the solid angle carried by
**                       the samples deposited sums exactly (integers) to
**                       that of the lit cells, the same in every run; the
**                       flux reaching the mirror is that solid angle's
**                       (less that of samples that do not reflect, at most
**                       1/1000) to (1 + I) ulp a sample; the sample counts
**                       must differ (else the check cannot tell); the
**                       uniform pass (lpadapt off) reaches the same flux
**                       to 2%.
**  adapt-refine         lp_disagree on made-up neighbours: the same beam
**                       passes; another receiver, the other sign of the
**                       Jacobian, landing far apart, a miss beside a hit
**                       and (curv off) another mirror triangle split.
**                       On the scenes: every sample larger than the finest
**                       lies wholly on the mirror (occlusion edges are
**                       refined), dish.nff (light at the focus: a
**                       collimated beam) keeps samples of 8 texels and
**                       more and splits where the disc meets another
**                       receiver.
** Each group also needs a minimum number of samples, so that it cannot
** pass by testing nothing.
*/
static int t_force;
static long t_foot = 32768;
static unsigned long t_wcells, t_wdep, t_wnoref, t_ndep, t_big, t_bigpart;
#define LP_FORCE t_force
#define LP_FOOT ((fx)t_foot)
#define LP_HOOK_CELLS(c) t_cells(c)
#define LP_HOOK_COMMIT(c, q, side) t_commit(c, q, side)
struct lp_ctx;
struct lp_smp;
static void t_cells(const struct lp_ctx *c);
static void t_commit(const struct lp_ctx *c, const struct lp_smp *q, int side);
#include "../src/lp.c"

static void t_cells(const lp_ctx *c)
{
  long k, n = (long)(c->rw / c->step) * (c->rh / c->step);
  for (k = 0; k < n; k++) t_wcells += c->pw[k];
}

/* every sample deposited: its solid angle; the ones larger than the
** finest, and of them those not wholly lit */
static void t_commit(const lp_ctx *c, const lp_smp *q, int side)
{
  t_wdep += q->w;
  if (!q->ok) t_wnoref += q->w;
  t_ndep++;
  if (side > c->step) { t_big++; if (!q->full) t_bigpart++; }
}

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "tgroup.h"

#define PI 3.14159265358979323846
#define ULP (1.0 / 65536.0)

/* ---- doubles ---- */
typedef struct d3 { double x, y, z; } d3;
static d3 dv(double x, double y, double z) { d3 a = { x, y, z }; return a; }
static d3 D(v3 a) { return dv(a.x * ULP, a.y * ULP, a.z * ULP); }
static double F(fx a) { return a * ULP; }
static fx X(double a) { return (fx)lround(a * 65536.0); }
static v3 V(d3 a) { return v3_make(X(a.x), X(a.y), X(a.z)); }
static d3 add(d3 a, d3 b) { return dv(a.x + b.x, a.y + b.y, a.z + b.z); }
static d3 sub(d3 a, d3 b) { return dv(a.x - b.x, a.y - b.y, a.z - b.z); }
static d3 mul(d3 a, double s) { return dv(a.x * s, a.y * s, a.z * s); }
static double dot(d3 a, d3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static double len(d3 a) { return sqrt(dot(a, a)); }
static d3 unit(d3 a) { return mul(a, 1 / len(a)); }
static d3 cross(d3 a, d3 b)
{
  return dv(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static double angle(d3 a, d3 b)
{
  double c = dot(unit(a), unit(b));
  return acos(c > 1 ? 1 : c < -1 ? -1 : c);
}
/* symmetric tensor sum k e e^T into k6 (TK_* order) */
static void tensor_add(double *k, double s, d3 e)
{
  k[TK_XX] += s * e.x * e.x; k[TK_YY] += s * e.y * e.y; k[TK_ZZ] += s * e.z * e.z;
  k[TK_XY] += s * e.x * e.y; k[TK_XZ] += s * e.x * e.z; k[TK_YZ] += s * e.y * e.z;
}

/* ---- a scene and the light pass's context, as lp_run sets it up ---- */
typedef struct world {
  scn_scene s;
  tess_mesh m;
  shd_cube sc;
  zem_map z[4];
  lp_ctx c;
} world;

static world *world_load(const char *path, int step)
{
  world *w = calloc(1, sizeof *w);
  char err[300];
  int r;
  if (!w) return 0;
  if (!scn_load(&w->s, path, err, (int)sizeof err)) {
    printf("%s\n", err);
    return 0;
  }
  /* the uniform 32 segments of before the adaptive tessellation (seg.h),
  ** on which these figures were measured: at the adaptive default the
  ** dish's beam, collimated better, lands on the wall alone and crosses
  ** no receiver edge (adapt-refine) */
  if (!tess_build(&w->s, w->s.q.tess ? w->s.q.tess : 32, &w->m) || w->m.nrefl < 1 ||
      w->m.nrefl > 4) return 0;
  shd_init(&w->sc, &w->m, w->s.lights[0].pos,
           w->s.q.shadow > 0 ? w->s.q.shadow : ZB_SHADOW_AUTO_MIN, FX_ONE / 64);
  for (r = 0; r < w->m.nrefl; r++) zem_init(&w->z[r], &w->m, r, w->s.q.zem);
  w->c.s = &w->s; w->c.m = &w->m; w->c.L = &w->s.lights[0]; w->c.sc = &w->sc;
  w->c.maps = w->z; w->c.curv = 1; w->c.oom = 0; w->c.step = step;
  w->c.depth = 0; w->c.rel = 0;
  w->c.side = fx_div(FX_INT(2 * step), FX_INT(w->sc.n));
  return w;
}

static void world_free(world *w)
{
  int r;
  if (!w) return;
  for (r = 0; r < w->m.nrefl; r++) zem_free(&w->z[r]);
  tess_free(&w->m);
  scn_free(&w->s);
  free(w);
}

/* ---- the samples: shadow texels on the mirror (every 'every'-th of the
** step-aligned ones), by the same scan conversion as lp_run's ---- */
typedef struct sample { int tri, face, x, y; } sample;
static sample *smp;
static int nsmp, capsmp, every, step_now, face_now, count_now;

static void coll_span(const rast_poly *p, int y, int x0, int x1)
{
  int x;
  if (y % step_now) return;
  for (x = x0; x < x1; x++) {
    if (x % step_now || count_now++ % every) continue;
    if (nsmp == capsmp) {
      capsmp = capsmp ? 2 * capsmp : 1024;
      smp = realloc(smp, (size_t)capsmp * sizeof *smp);
      if (!smp) exit(1);
    }
    smp[nsmp].tri = p->tri; smp[nsmp].face = face_now; smp[nsmp].x = x; smp[nsmp].y = y;
    nsmp++;
  }
}

static void collect(world *w, int ev)
{
  int f, i;
  nsmp = 0; every = ev; step_now = w->c.step; count_now = 0;
  for (f = 0; f < 6; f++) {
    rast_view v = w->sc.face[f];
    face_now = f;
    for (i = 0; i < w->m.ntris; i++) {
      const tess_tri *t = &w->m.tris[i];
      if (t->refl < 0) continue;
      rast_tri(&v, w->m.verts[t->v[0]].p, w->m.verts[t->v[1]].p,
               w->m.verts[t->v[2]].p, t->n, t->d, 0, coll_span, i, w);
    }
  }
}

/* the exact ray of a sample: fwd + right (x2 - n)/n + down (y2 - n)/n */
static d3 sample_dir(const world *w, const sample *q)
{
  const rast_view *v = &w->sc.face[q->face];
  double n = w->sc.n, x2 = 2 * q->x + w->c.step, y2 = 2 * q->y + w->c.step;
  return add(D(v->fwd), add(mul(D(v->right), (x2 - n) / n), mul(D(v->down), (y2 - n) / n)));
}

/* run the steps up to the footprint for sample q; 0: no footprint */
static int run_beam(world *w, const sample *q, lp_beam *b, lp_splat *sp)
{
  const tess_tri *T = &w->m.tris[q->tri];
  zem_map *z = &w->z[T->refl];
  w->c.face = q->face;
  if (!beam_incident(&w->c, T, q->x, q->y, b)) return 0;
  b->tri = zem_trace(z, &w->m, b->W, b->r, ZEM_TMIN, &b->th);
  if (b->tri < 0) return 0;
  b->H = v3_add(b->W, v3_scale(b->r, b->th));
  tess_interp(&w->m, &w->m.tris[b->tri], &b->H, 1, &b->mh, 0);
  beam_wavefront(b);
  return beam_footprint(b, z, w->c.side, sp);
}

/* ---- the map's projection in doubles ---- */
static void proj(const zem_map *z, int f, d3 P, double *u, double *v)
{
  const rast_view *w = &z->face[f];
  d3 c = sub(P, D(z->c));
  double zc = dot(c, D(w->fwd));
  *u = F(w->cx) + F(w->f) * dot(c, D(w->right)) / zc;
  *v = F(w->cy) + F(w->f) * dot(c, D(w->down)) / zc;
}

/* texel offset of world vector e at P, by central differences */
static void jac(const zem_map *z, int f, d3 P, d3 e, double *eu, double *ev)
{
  double h = 1e-4 / len(e), u0, v0, u1, v1;
  proj(z, f, add(P, mul(e, h)), &u1, &v1);
  proj(z, f, sub(P, mul(e, h)), &u0, &v0);
  *eu = (u1 - u0) / (2 * h);
  *ev = (v1 - v0) / (2 * h);
}

/* expected C of a circular beam of radius rad across r at H, projected
** along r onto the receiver (normal m); face f */
static void expect_C(const zem_map *z, int f, d3 H, d3 r, d3 m, double rad,
                     double C[3], double E[2][2])
{
  d3 e1 = unit(cross(r, fabs(r.x) < 0.5 ? dv(1, 0, 0) : dv(0, 1, 0)));
  d3 e[2];
  int q;
  e[0] = e1;
  e[1] = cross(r, e1);
  C[0] = C[1] = C[2] = 0;
  for (q = 0; q < 2; q++) {
    d3 pe = mul(e[q], rad);
    pe = sub(pe, mul(r, dot(pe, m) / dot(r, m)));
    jac(z, f, H, pe, &E[q][0], &E[q][1]);
    C[0] += E[q][0] * E[q][0];
    C[1] += E[q][0] * E[q][1];
    C[2] += E[q][1] * E[q][1];
  }
  C[0] += 1;
  C[2] += 1;
}

/* the code's C, back from its scaled inverse: C = [cxx cxy; cxy cyy] det,
** det C = 1 / (cxx cyy - cxy^2) det^2... : C = adj(Cinv) / det(Cinv) */
static void code_C(const lp_splat *sp, double C[3])
{
  /* Cinv = [cyy -cxy; -cxy cxx] */
  double a = F(sp->cyy), b = -F(sp->cxy), c = F(sp->cxx), d = a * c - b * b;
  C[0] = c / d;
  C[1] = -b / d;
  C[2] = a / d;
}

static double rel3(const double A[3], const double B[3])
{
  double m = fmax(fabs(B[0]), fmax(fabs(B[1]), fabs(B[2])));
  return fmax(fabs(A[0] - B[0]), fmax(fabs(A[1] - B[1]), fabs(A[2] - B[2]))) / m;
}

/* ---- wavefront ---- */
static void set_beam(lp_beam *b, d3 iv, d3 n, const double *k, double d1)
{
  int i;
  memset(b, 0, sizeof *b);
  b->iv = V(iv);
  b->nrm = V(n);
  for (i = 0; i < 6; i++) b->k[i] = X(k[i]);
  b->d1 = X(d1);
  b->cosi = clampf(-v3_dot(b->iv, b->nrm), FX_ONE / 4096, FX_ONE);
}

static void test_wavefront_flat(void)
{
  grp g;
  double ds[] = { 0.3, 1, 2.5, 7.3, 20 }, k[6] = { 0 }, worst = 0;
  int a, i;
  g_begin(&g, "wavefront-flat");
  for (a = 0; a <= 80; a += 10)
    for (i = 0; i < 5; i++) {
      lp_beam b;
      double t = a * PI / 180, e;
      set_beam(&b, dv(sin(t), 0.3 * sin(t), -cos(t)), dv(0, 0, 1), k, ds[i]);
      b.iv = V(unit(dv(sin(t), 0.3 * sin(t), -cos(t))));
      beam_wavefront(&b);
      e = fmax(fabs(F(b.Q11) - 1 / F(b.d1)), fabs(F(b.Q22) - 1 / F(b.d1)));
      worst = fmax(worst, e);
      g_ok(&g, e <= 2 * ULP && b.Q12 == 0, "angle %d d1 %g: Q %g %g %g, 1/d1 %g",
           a, ds[i], F(b.Q11), F(b.Q22), F(b.Q12), 1 / F(b.d1));
    }
  printf("  worst |Q - 1/d1| = %.2g (%.2f ulp)\n", worst, worst / ULP);
  g_end(&g);
}

static void test_wavefront_sphere(void)
{
  grp g;
  double Rs[] = { 0.7, 2, 5 }, ds[] = { 0.4, 1.5, 6 }, worst = 0;
  int i, j;
  g_begin(&g, "wavefront-sphere");
  for (i = 0; i < 3; i++)
    for (j = 0; j < 3; j++) {
      lp_beam b;
      double k[6] = { 0 }, want, e;
      tensor_add(k, 1 / Rs[i], dv(1, 0, 0));
      tensor_add(k, 1 / Rs[i], dv(0, 1, 0));
      set_beam(&b, dv(0, 0, -1), dv(0, 0, 1), k, ds[j]);
      beam_wavefront(&b);
      want = 1 / F(b.d1) - 2 / Rs[i];
      e = fmax(fabs(F(b.Q11) - want), fabs(F(b.Q22) - want));
      worst = fmax(worst, fmax(e, fabs(F(b.Q12))));
      g_ok(&g, e <= 4 * ULP && fabs(F(b.Q12)) <= 4 * ULP,
           "R %g d1 %g: Q %g %g %g, want %g", Rs[i], ds[j], F(b.Q11), F(b.Q22),
           F(b.Q12), want);
    }
  printf("  worst error %.2g (%.2f ulp)\n", worst, worst / ULP);
  g_end(&g);
}

/* paraboloid z = rho^2 / 4f around the z axis, focus (0, 0, f): the point
** at (rho, phi), its normal towards the focus and shape operator */
static void paraboloid(double f, double rho, double phi, d3 *P, d3 *n, double *k)
{
  double u = rho / (2 * f), km = (1 / (2 * f)) / pow(1 + u * u, 1.5);
  double kc = (1 / (2 * f)) / sqrt(1 + u * u);
  int i;
  *P = dv(rho * cos(phi), rho * sin(phi), rho * rho / (4 * f));
  *n = unit(dv(-u * cos(phi), -u * sin(phi), 1));
  for (i = 0; i < 6; i++) k[i] = 0;
  tensor_add(k, km, unit(dv(cos(phi), sin(phi), u)));
  tensor_add(k, kc, dv(-sin(phi), cos(phi), 0));
}

static void test_wavefront_paraboloid(void)
{
  grp g;
  double fs[] = { 0.5, 1, 2 }, rh[] = { 0, 0.1, 0.3, 0.6, 0.9, 1.2 }, worst = 0;
  int i, j, p;
  g_begin(&g, "wavefront-paraboloid");
  for (i = 0; i < 3; i++)
    for (j = 0; j < 6; j++)
      for (p = 0; p < 4; p++) {
        lp_beam b;
        d3 P, n, L = dv(0, 0, fs[i]);
        double k[6], e;
        paraboloid(fs[i], rh[j] * fs[i], 0.4 + p * PI / 2.2, &P, &n, k);
        set_beam(&b, unit(sub(P, L)), n, k, len(sub(P, L)));
        beam_wavefront(&b);
        e = fmax(fabs(F(b.Q11)), fmax(fabs(F(b.Q22)), fabs(F(b.Q12))));
        worst = fmax(worst, e);
        g_ok(&g, e <= 1.0 / 2048, "f %g rho %g: Q %g %g %g (1/d1 %g)", fs[i],
             rh[j] * fs[i], F(b.Q11), F(b.Q22), F(b.Q12), 1 / F(b.d1));
      }
  printf("  worst |Q_ij| = %.2g (%.1f ulp)\n", worst, worst / ULP);
  g_end(&g);
}

/* ---- incident ---- */
static void test_incident_flat(void)
{
  grp g;
  int st, i, tot = 0;
  double wW = 0, wd = 0, wc = 0, wr = 0, w3 = 0;
  g_begin(&g, "incident-flat");
  for (st = 1; st <= 3; st += 2) {
    world *w = world_load("scenes/flat.nff", st);
    d3 L;
    g_ok(&g, w != 0, "cannot load scenes/flat.nff");
    if (!w) break;
    L = D(w->s.lights[0].pos);
    collect(w, 7);
    for (i = 0; i < nsmp; i++) {
      const tess_tri *T = &w->m.tris[smp[i].tri];
      d3 dir = sample_dir(w, &smp[i]), n = D(T->n), W, iv, r;
      double t = (F(T->d) - dot(n, L)) / dot(n, dir), d1, c, eW, ed, ec, er, e3;
      lp_beam b;
      int k, ok;
      w->c.face = smp[i].face;
      ok = beam_incident(&w->c, T, smp[i].x, smp[i].y, &b);
      W = add(L, mul(dir, t));
      d1 = len(sub(W, L));
      iv = unit(dir);
      c = fabs(dot(iv, n));
      if (dot(iv, n) > 0) n = mul(n, -1);
      r = sub(iv, mul(n, 2 * dot(iv, n)));
      g_ok(&g, ok, "sample %d not reflected", i);
      if (!ok) continue;
      tot++;
      eW = len(sub(D(b.W), W));
      ed = fabs(F(b.d1) / d1 - 1);
      e3 = fabs(F(b.dir3) / pow(len(dir), 3) - 1);
      ec = fabs(F(b.cosi) - c);
      er = angle(D(b.r), r);
      wW = fmax(wW, eW); wd = fmax(wd, ed); wc = fmax(wc, ec); wr = fmax(wr, er);
      w3 = fmax(w3, e3);
      g_ok(&g, eW <= 1.0 / 16384 && ed <= 1.0 / 16384 && e3 <= 1.0 / 16384
           && ec <= 1.0 / 16384 && er <= 1.0 / 16384,
           "step %d sample %d: |W| %.2g d1 %.2g dir3 %.2g cos %.2g r %.2g", st, i,
           eW, ed, e3, ec, er);
      g_ok(&g, angle(D(b.nrm), n) <= 1.0 / 8192, "normal off the plane's");
      for (k = 0; k < 6; k++) g_ok(&g, b.k[k] == 0, "flat mirror with S != 0");
    }
    world_free(w);
  }
  g_ok(&g, tot >= 500, "only %d samples", tot);
  printf("  %d samples; worst |W| %.2g, d1 %.2g, |dir|^3 %.2g (rel), cos %.2g, r %.2g rad\n",
         tot, wW, wd, w3, wc, wr);
  g_end(&g);
}

static const scn_prim *find_prim(const scn_scene *s, int kind)
{
  int i;
  for (i = 0; i < s->nprims; i++) if (s->prims[i].kind == kind) return &s->prims[i];
  return 0;
}

static void test_incident_paraboloid(void)
{
  grp g;
  world *w = world_load("test/mirror/wall.nff", 1);
  const scn_prim *dp;
  double wa = 0, wq = 0;
  int i, tot = 0;
  g_begin(&g, "incident-paraboloid");
  g_ok(&g, w != 0, "cannot load test/mirror/wall.nff");
  if (!w) { g_end(&g); return; }
  dp = find_prim(&w->s, SCN_DISH);
  g_ok(&g, dp != 0, "no dish");
  if (dp) {
    d3 axis = D(dp->b), focus = add(D(dp->a), mul(axis, F(dp->ra)));
    g_ok(&g, len(sub(focus, D(w->s.lights[0].pos))) < 1e-4, "light not at the focus");
    collect(w, 5);
    for (i = 0; i < nsmp; i++) {
      lp_beam b;
      double ea, eq;
      w->c.face = smp[i].face;
      if (!beam_incident(&w->c, &w->m.tris[smp[i].tri], smp[i].x, smp[i].y, &b)) continue;
      tot++;
      ea = angle(D(b.r), axis) * 180 / PI;
      beam_wavefront(&b);
      eq = fmax(fabs(F(b.Q11)), fmax(fabs(F(b.Q22)), fabs(F(b.Q12)))) * F(b.d1);
      wa = fmax(wa, ea); wq = fmax(wq, eq);
      g_ok(&g, ea <= 0.25 && eq <= 0.03, "sample %d: r %.3g deg off the axis, |Q| d1 %.3g",
           i, ea, eq);
    }
  }
  g_ok(&g, tot >= 1000, "only %d samples", tot);
  printf("  %d samples; worst r %.3g deg off the axis, |Q_ij| d1 %.3g\n", tot, wa, wq);
  world_free(w);
  g_end(&g);
}

/* ---- footprint ---- */
static int in_clamp(double E[2][2], const double C[3])
{
  int q, k;
  for (q = 0; q < 2; q++)
    for (k = 0; k < 2; k++) if (fabs(E[q][k]) > 0.9 * LP_MAXSIDE) return 1;
  return sqrt(C[0]) > 0.9 * LP_MAXSIDE / 2 || sqrt(C[2]) > 0.9 * LP_MAXSIDE / 2;
}

static void check_footprint(grp *g, const zem_map *z, const lp_splat *sp, d3 H,
                            const double C[3], double tolc, double tolu,
                            double *wc, double *wu)
{
  double Cc[3], u, v, eu, ec, eh;
  code_C(sp, Cc);
  proj(z, sp->fh, H, &u, &v);
  eu = fmax(fabs(F(sp->u) - u), fabs(F(sp->v) - v));
  ec = rel3(Cc, C);
  eh = fmax(fabs(F(sp->hx) / fmax(1, sqrt(C[0])) - 1), fabs(F(sp->hy) / fmax(1, sqrt(C[2])) - 1));
  *wc = fmax(*wc, fmax(ec, eh));
  *wu = fmax(*wu, eu);
  g_ok(g, ec <= tolc && eh <= tolc && eu <= tolu,
       "C (%.4g %.4g %.4g) want (%.4g %.4g %.4g); h %.4g %.4g; (u, v) off %.3g",
       Cc[0], Cc[1], Cc[2], C[0], C[1], C[2], F(sp->hx), F(sp->hy), eu);
}

static void test_footprint_flat(void)
{
  grp g;
  world *w = world_load("scenes/flat.nff", 2);
  double wc = 0, wu = 0, grow = 0, wgrow = 0;
  int i, tot = 0;
  g_begin(&g, "footprint-flat");
  g_ok(&g, w != 0, "cannot load scenes/flat.nff");
  if (!w) { g_end(&g); return; }
  collect(w, 3);
  for (i = 0; i < nsmp; i++) {
    const tess_tri *T = &w->m.tris[smp[i].tri];
    const zem_map *z = &w->z[T->refl];
    lp_beam b;
    lp_splat sp;
    d3 L = D(w->s.lights[0].pos), dir = sample_dir(w, &smp[i]), n = D(T->n), W, iv, r, m, H;
    double t, d1, a, th, C[3], C0[3], E[2][2];
    const tess_tri *R;
    if (!run_beam(w, &smp[i], &b, &sp)) continue;
    R = &w->m.tris[b.tri];
    if (w->s.prims[R->prim].kind != SCN_POLY || R->refl >= 0) continue;   /* the floor */
    t = (F(T->d) - dot(n, L)) / dot(n, dir);
    W = add(L, mul(dir, t));
    d1 = len(sub(W, L));
    iv = unit(dir);
    r = sub(iv, mul(n, 2 * dot(iv, n)));
    m = D(R->n);
    th = (F(R->d) - dot(m, W)) / dot(m, r);
    H = add(W, mul(r, th));
    if (fabs(dot(r, m)) < 1.0 / 64) continue;    /* clamped projection */
    /* the beam disc a = d1 sqrt(dw), dw = side^2 / |dir|^3, grown as the
    ** mirror image's: (d1 + th) / d1 */
    a = d1 * F(w->c.side) / pow(len(dir), 1.5);
    expect_C(z, sp.fh, H, r, m, a * (d1 + th) / d1, C, E);
    if (in_clamp(E, C)) continue;
    expect_C(z, sp.fh, H, r, m, a, C0, E);
    tot++;
    grow = fmax(grow, (d1 + th) / d1);
    wgrow = fmax(wgrow, rel3(C0, C));
    check_footprint(&g, z, &sp, H, C, 0.01, 1.0 / 32, &wc, &wu);
  }
  g_ok(&g, tot >= 300, "only %d samples", tot);
  g_ok(&g, grow >= 1.5 && wgrow > 0.1, "growth up to %.3g only: the check cannot tell", grow);
  printf("  %d samples; worst C %.3g (rel), (u, v) %.3g texel; growth up to %.3g "
         "(C without it off by %.3g)\n", tot, wc, wu, grow, wgrow);
  world_free(w);
  g_end(&g);
}

/* the sample ray met with the analytic paraboloid (vertex V, axis A,
** focal length f) from the focus L: the smaller positive root */
static int ray_paraboloid(d3 V, d3 A, double f, d3 L, d3 dir, d3 *W)
{
  /* P = L + t d; local z = (P - V).A, rho^2 = |P - V|^2 - z^2; rho^2 = 4 f z */
  d3 o = sub(L, V);
  double dz = dot(dir, A), oz = dot(o, A);
  double qa = dot(dir, dir) - dz * dz, qb = 2 * (dot(o, dir) - oz * dz) - 4 * f * dz;
  double qc = dot(o, o) - oz * oz - 4 * f * oz, disc = qb * qb - 4 * qa * qc, t;
  if (disc < 0) return 0;
  t = (-qb + sqrt(disc)) / (2 * qa);
  if (t <= 0) return 0;
  *W = add(L, mul(dir, t));
  return 1;
}

static void test_footprint_paraboloid(void)
{
  grp g;
  world *w = world_load("test/mirror/wall.nff", 2);
  const scn_prim *dp;
  double wc = 0, wu = 0;
  int i, tot = 0;
  g_begin(&g, "footprint-paraboloid");
  g_ok(&g, w != 0, "cannot load test/mirror/wall.nff");
  if (!w) { g_end(&g); return; }
  dp = find_prim(&w->s, SCN_DISH);
  collect(w, 3);
  for (i = 0; dp && i < nsmp; i++) {
    const tess_tri *T = &w->m.tris[smp[i].tri];
    const zem_map *z = &w->z[T->refl];
    lp_beam b;
    lp_splat sp;
    d3 L = D(w->s.lights[0].pos), dir = sample_dir(w, &smp[i]), A = D(dp->b), W, m, H;
    double d1, a, th, C[3], E[2][2];
    const tess_tri *R;
    if (!run_beam(w, &smp[i], &b, &sp)) continue;
    R = &w->m.tris[b.tri];
    if (w->s.prims[R->prim].kind != SCN_POLY || fabs(F(R->n.x)) < 0.99) continue;  /* the wall */
    if (!ray_paraboloid(D(dp->a), A, F(dp->ra), L, dir, &W)) continue;
    d1 = len(sub(W, L));
    m = D(R->n);
    th = (F(R->d) - dot(m, W)) / dot(m, A);
    H = add(W, mul(A, th));
    /* collimated: the disc of radius a, projected along the axis */
    a = d1 * F(w->c.side) / pow(len(dir), 1.5);
    expect_C(z, sp.fh, H, A, m, a, C, E);
    if (in_clamp(E, C)) continue;
    tot++;
    check_footprint(&g, z, &sp, H, C, 0.01, 1.0 / 4, &wc, &wu);
  }
  g_ok(&g, tot >= 300, "only %d samples", tot);
  printf("  %d samples; worst C %.3g (rel), (u, v) %.3g texel\n", tot, wc, wu);
  world_free(w);
  g_end(&g);
}

/* ---- splat ---- */
static void test_splat(void)
{
  grp g;
  world *w = world_load("scenes/flat.nff", 2);
  fx val[3] = { FX_ONE, FX_ONE / 3, 7 * FX_ONE / 4 };
  double ws = 0, ratio = 0, wcons = 0;
  int nlost = 0;
  fx (*snap)[3] = 0;
  int i, tot = 0;
  g_begin(&g, "splat");
  g_ok(&g, w != 0, "cannot load scenes/flat.nff");
  if (!w) { g_end(&g); return; }
  collect(w, 41);
  for (i = 0; i < nsmp; i++) {
    const tess_tri *T = &w->m.tris[smp[i].tri];
    zem_map *z = &w->z[T->refl];
    lp_beam b;
    lp_splat sp;
    int i0, i1, j0, j1, ii, jj, ch, nent, ok, nch = 0;
    double wsum = 0, wmin = 2, wmax = 0, got[3] = { 0, 0, 0 }, inbox[3] = { 0, 0, 0 };
    zb_u32 e;
    if (!run_beam(w, &smp[i], &b, &sp)) continue;
    i0 = (int)floor(F(sp.u - sp.hx)); i1 = (int)floor(F(sp.u + sp.hx));
    j0 = (int)floor(F(sp.v - sp.hy)); j1 = (int)floor(F(sp.v + sp.hy));
    if (i0 < 0 || j0 < 0 || i1 >= z->n || j1 >= z->n) continue;  /* one face */
    nent = (int)z->nent;
    snap = realloc(snap, (size_t)nent * sizeof *snap);
    for (e = 1; e < (zb_u32)nent; e++)
      for (ch = 0; ch < 3; ch++) snap[e][ch] = zem_entry_at(z, e)->flux[ch];
    /* the expected weights, over the texels whose entry takes any */
    for (jj = j0; jj <= j1; jj++)
      for (ii = i0; ii <= i1; ii++) {
        double ox = ii + 0.5 - F(sp.u), oy = jj + 0.5 - F(sp.v);
        double r2 = F(sp.cyy) * ox * ox - 2 * F(sp.cxy) * ox * oy + F(sp.cxx) * oy * oy;
        if (r2 < 1 && zem_find_plane(z, &w->m, sp.fh, ii, jj, b.tri)) wsum += 1 - fmax(r2, 0);
      }
    ok = beam_splat(z, &w->m, b.tri, &sp, val);
    /* lost only when no texel of the ellipse holds the receiver */
    g_ok(&g, ok || wsum < 1e-3, "sample %d: nothing deposited (weights %.3g)", i, wsum);
    if (!ok) { nlost++; continue; }
    tot++;
    for (e = 1; e < (zb_u32)nent; e++) {
      const zem_entry *en = zem_entry_at(z, e);
      if (en->flux[0] == snap[e][0] && en->flux[1] == snap[e][1] && en->flux[2] == snap[e][2])
        continue;
      nch++;
      for (ch = 0; ch < 3; ch++) got[ch] += F(en->flux[ch] - snap[e][ch]);
    }
    for (jj = j0; jj <= j1; jj++)
      for (ii = i0; ii <= i1; ii++) {
        double ox = ii + 0.5 - F(sp.u), oy = jj + 0.5 - F(sp.v), want, share;
        double r2 = F(sp.cyy) * ox * ox - 2 * F(sp.cxy) * ox * oy + F(sp.cxx) * oy * oy;
        zb_u32 en = zem_find_plane(z, &w->m, sp.fh, ii, jj, b.tri), e2;
        for (e2 = z->head[sp.fh][(long)jj * z->n + ii]; e2; e2 = zem_entry_at(z, e2)->next)
          for (ch = 0; ch < 3; ch++) inbox[ch] += F(zem_entry_at(z, e2)->flux[ch] - snap[e2][ch]);
        if (!en) continue;
        want = r2 < 1 ? (1 - fmax(r2, 0)) / wsum : 0;
        share = F(zem_entry_at(z, en)->flux[0] - snap[en][0]) / F(val[0]);
        ws = fmax(ws, fabs(share - want));
        if (want > 0) { wmin = fmin(wmin, want); wmax = fmax(wmax, want); }
        g_ok(&g, fabs(share - want) <= 1.0 / 4096, "sample %d texel (%d, %d): share %.5f want %.5f",
             i, ii, jj, share, want);
        g_ok(&g, w->m.tris[zem_entry_at(z, en)->tri].prim == w->m.tris[b.tri].prim || want == 0,
             "deposit on another surface");
      }
    if (wmin > 0) ratio = fmax(ratio, wmax / wmin);
    /* each share and product rounds: (1 + val) ulp an entry */
    for (ch = 0; ch < 3; ch++) {
      double e = fabs(got[ch] - F(val[ch])) / ((1 + F(val[ch])) * ULP);
      wcons = fmax(wcons, e / nch);
      g_ok(&g, e <= nch, "sample %d ch %d: deposited %.6f of %.6f (%d entries)", i, ch,
           got[ch], F(val[ch]), nch);
      g_ok(&g, got[ch] == inbox[ch], "sample %d: flux deposited outside the ellipse's box", i);
    }
  }
  free(snap);
  g_ok(&g, tot >= 50, "only %d samples", tot);
  g_ok(&g, ratio > 1.5, "weights all alike (max/min %.3g): the check cannot tell", ratio);
  printf("  %d splats (%d lost: no receiver entry under them); worst share error %.2g; flux kept to %.2g (1 + val) ulp an entry; "
         "weights up to %.3g x apart\n", tot, nlost, ws, wcons, ratio);
  world_free(w);
  g_end(&g);
}

/* ---- adaptive sampling ---- */

typedef struct t_run {
  unsigned long wcells, wdep, wnoref, ndep, big, bigpart;
  double flux, want;      /* flux reaching the mirror; I (N/n)^2 dw of the reflecting samples */
  double I;               /* the light's intensity (canonical units)  */
  lp_stats st;
} t_run;

static int run_adapt(const char *path, int adapt, int force, long foot, t_run *r)
{
  world *w = world_load(path, 2);
  int i, ok;
  if (!w) return 0;
  t_force = force; t_foot = foot;
  t_wcells = t_wdep = t_wnoref = t_ndep = t_big = t_bigpart = 0;
  lp_stats_zero(&r->st);
  ok = lp_run(&w->s, &w->m, &w->s.lights[0], &w->sc, w->z, 1, 2, adapt, &r->st);
  r->wcells = t_wcells; r->wdep = t_wdep; r->wnoref = t_wnoref; r->ndep = t_ndep;
  r->I = F(w->s.lights[0].I[0]);
  r->want = F(w->s.lights[0].I[0]) * pow((double)w->z[0].n / w->sc.n, 2) *
            (double)(t_wdep - t_wnoref) * ULP;
  r->big = t_big; r->bigpart = t_bigpart;
  r->flux = 0;
  for (i = 0; i < w->m.nrefl; i++)
    r->flux += (w->z[i].flux_in[0].hi * 4294967296.0 + w->z[i].flux_in[0].lo) * ULP;
  world_free(w);
  t_force = 0; t_foot = 32768;
  return ok;
}

static void test_adapt_conserve(void)
{
  static const char *const scenes[] = { "scenes/dish.nff", "scenes/cap.nff" };
  static const long foot[3] = { 32768, 4 * 65536L, 32768 };
  grp g;
  int k, v;
  g_begin(&g, "adapt-conserve");
  for (k = 0; k < 2; k++) {
    t_run r[3], u;
    for (v = 0; v < 3; v++)
      g_ok(&g, run_adapt(scenes[k], 1, v == 2, foot[v], &r[v]), "%s: lp_run failed", scenes[k]);
    g_ok(&g, run_adapt(scenes[k], 0, 0, 32768, &u), "%s: uniform lp_run failed", scenes[k]);
    for (v = 0; v < 3; v++) {
      g_ok(&g, r[v].wcells > 1000, "%s: only %lu of solid angle lit", scenes[k], r[v].wcells);
      g_ok(&g, r[v].wdep == r[v].wcells, "%s run %d: samples carry %lu, the cells %lu",
           scenes[k], v, r[v].wdep, r[v].wcells);
      g_ok(&g, r[v].wcells == r[0].wcells, "%s run %d: cells %lu, run 0 %lu", scenes[k], v,
           r[v].wcells, r[0].wcells);
      /* the flux reaching the mirror is that solid angle's, less the
      ** samples whose ray does not reflect (lp_eval: behind the light, on
      ** a one-sided mirror's back); each rounds twice (fx_mul): an ulp,
      ** then I times one */
      g_ok(&g, fabs(r[v].flux - r[v].want) <= (1 + r[v].I) * ULP * (double)r[v].ndep,
           "%s run %d: flux %.6f, its samples' solid angle %.6f", scenes[k], v, r[v].flux, r[v].want);
      g_ok(&g, r[v].wnoref <= r[v].wcells / 1000, "%s run %d: %lu of %lu not reflected",
           scenes[k], v, r[v].wnoref, r[v].wcells);
    }
    g_ok(&g, r[1].ndep != r[2].ndep && (r[0].ndep != r[1].ndep || r[0].ndep != r[2].ndep),
         "%s: sample counts %lu %lu %lu do not differ: the check cannot tell", scenes[k],
         r[0].ndep, r[1].ndep, r[2].ndep);
    g_ok(&g, r[2].big == 0, "%s: forced to the finest, %lu larger samples", scenes[k], r[2].big);
    g_ok(&g, fabs(u.flux - r[0].flux) <= 0.02 * r[0].flux, "%s: uniform flux %.5f, adaptive %.5f",
         scenes[k], u.flux, r[0].flux);
    printf("  %s: samples %lu (footprint 1/2 texel), %lu (4 texels), %lu (finest), all carrying %lu; "
           "flux not reflected %.2g %.2g %.2g; uniform flux / adaptive %.5f\n",
           scenes[k], r[0].ndep, r[1].ndep, r[2].ndep, r[0].wcells, (double)r[0].wnoref / r[0].wcells,
           (double)r[1].wnoref / r[1].wcells, (double)r[2].wnoref / r[2].wcells, u.flux / r[0].flux);
  }
  g_end(&g);
}

/* a made-up beam at (u, v) of map face fh on receiver rtri */
static lp_smp t_smp(int ok, int mtri, int rtri, int fh, double u, double v, double ext, int fold)
{
  lp_smp q;
  memset(&q, 0, sizeof q);
  q.ok = ok; q.mtri = mtri; q.rtri = rtri; q.full = 1;
  q.sp.fh = fh; q.sp.u = X(u); q.sp.v = X(v); q.sp.ext = X(ext); q.sp.fold = fold;
  return q;
}

static void test_adapt_refine(void)
{
  grp g;
  world *w = world_load("scenes/dish.nff", 2);
  int rA = -1, rB = -1, i, k;
  g_begin(&g, "adapt-refine");
  g_ok(&g, w != 0, "cannot load scenes/dish.nff");
  if (!w) { g_end(&g); return; }
  /* two receiver triangles of different primitives, one of the same */
  for (i = 0; i < w->m.ntris && rB < 0; i++)
    if (w->m.tris[i].refl < 0) {
      if (rA < 0) rA = i;
      else if (w->m.tris[i].prim != w->m.tris[rA].prim) rB = i;
    }
  g_ok(&g, rA >= 0 && rB >= 0, "no two receivers");
  if (rA >= 0 && rB >= 0) {
    lp_smp a = t_smp(1, 0, rA, 2, 10, 10, 0.4, 1), b;
    w->c.curv = 1;
    b = t_smp(1, 1, rA, 2, 10.6, 10.2, 0.4, 1);
    g_ok(&g, lp_disagree(&w->c, &a, &b) == 0, "neighbours alike split (%d)", lp_disagree(&w->c, &a, &b));
    b = t_smp(1, 0, rB, 2, 10.6, 10.2, 0.4, 1);
    g_ok(&g, lp_disagree(&w->c, &a, &b) == 1 + LP_WHY_RECV, "another receiver: %d", lp_disagree(&w->c, &a, &b));
    b = t_smp(1, 0, rA, 3, 10.6, 10.2, 0.4, 1);
    g_ok(&g, lp_disagree(&w->c, &a, &b) == 1 + LP_WHY_RECV, "another map face: %d", lp_disagree(&w->c, &a, &b));
    b = t_smp(-1, 0, -1, 0, 0, 0, 0, 0);
    g_ok(&g, lp_disagree(&w->c, &a, &b) == 1 + LP_WHY_RECV, "a miss: %d", lp_disagree(&w->c, &a, &b));
    b = t_smp(1, 0, rA, 2, 10.6, 10.2, 0.4, -1);
    g_ok(&g, lp_disagree(&w->c, &a, &b) == 1 + LP_WHY_FOLD, "a fold: %d", lp_disagree(&w->c, &a, &b));
    b = t_smp(1, 0, rA, 2, 14.5, 10.2, 0.4, 1);
    g_ok(&g, lp_disagree(&w->c, &a, &b) == 1 + LP_WHY_JUMP, "4.5 texels apart: %d", lp_disagree(&w->c, &a, &b));
    b = t_smp(1, 0, rA, 2, 14.5, 10.2, 1.5, 1);
    g_ok(&g, lp_disagree(&w->c, &a, &b) == 0, "4.5 texels apart, wide beams: %d", lp_disagree(&w->c, &a, &b));
    b = t_smp(1, 1, rA, 2, 10.6, 10.2, 0.4, 1);
    w->c.curv = 0;
    g_ok(&g, lp_disagree(&w->c, &a, &b) == 1 + LP_WHY_MIRROR, "curv off, another facet: %d", lp_disagree(&w->c, &a, &b));
  }
  world_free(w);
  for (k = 0; k < 2; k++) {
    const char *sc = k ? "scenes/cap.nff" : "scenes/dish.nff";
    t_run r;
    g_ok(&g, run_adapt(sc, 1, 0, 32768, &r), "%s: lp_run failed", sc);
    g_ok(&g, r.bigpart == 0, "%s: %lu of %lu samples above the finest not wholly on the mirror",
         sc, r.bigpart, r.big);
    g_ok(&g, r.st.why[LP_WHY_EDGE] > 0, "%s: no occlusion edge refined", sc);
    if (!k) g_ok(&g, r.st.lev[2] + r.st.lev[3] + r.st.lev[4] + r.st.lev[5] > 100,
                 "%s: collimated, yet only %lu samples of 8 texels or more", sc,
                 r.st.lev[2] + r.st.lev[3] + r.st.lev[4] + r.st.lev[5]);
    if (!k) g_ok(&g, r.st.why[LP_WHY_RECV] > 0, "%s: no receiver edge refined", sc);
    printf("  %s: %lu samples, %lu above the finest; splits edge %lu receiver %lu fold %lu jump %lu footprint %lu\n",
           sc, r.ndep, r.big, r.st.why[LP_WHY_EDGE], r.st.why[LP_WHY_RECV], r.st.why[LP_WHY_FOLD],
           r.st.why[LP_WHY_JUMP], r.st.why[LP_WHY_FOOT]);
  }
  g_end(&g);
}

int main(void)
{
  test_wavefront_flat();
  test_wavefront_sphere();
  test_wavefront_paraboloid();
  test_incident_flat();
  test_incident_paraboloid();
  test_footprint_flat();
  test_footprint_paraboloid();
  test_splat();
  test_adapt_conserve();
  test_adapt_refine();
  free(smp);
  return t_finish();
}
