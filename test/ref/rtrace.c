/*
** rtrace.c -- ray hits, mirror geometry, specular paths and the irradiance
** of a reflected wavefront, in double precision (rref_*; see rref.h).
**
** Sides.  'ng' of a hit is the canonical normal: sphere/cone outward, polygon
** counter-clockwise front, dish towards the bowl (concave side), cap the face
** towards +a.  Eye rays (camera and the reflections it sees) cull the side of
** a one-sided 's' or 'c' that does not exist (outside unless the radius is
** negative); light rays (shadows, both legs of a specular path) are blocked
** by every surface from both sides: the objects are opaque sheets.
** Reflecting sides: sphere/cone the existing side, dish the inside, cap the
** +a face, polygons both faces.  The other face of a dish or cap is diffuse
** only (its Kd; black when Kd = 0).
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "rref.h"

/* ---- ray hits ------------------------------------------------------------ */

static int quad(double A, double B, double C, double t[2]) {
  double D, q;
  if (fabs(A) < 1e-300) {
    if (fabs(B) < 1e-300) return 0;
    t[0] = t[1] = -C / B; return 1;
  }
  D = B * B - 4 * A * C;
  if (D < 0) return 0;
  q = -0.5 * (B + copysign(sqrt(D), B));
  t[0] = q / A; t[1] = q != 0 ? C / q : q / A;
  if (t[0] > t[1]) { double x = t[0]; t[0] = t[1]; t[1] = x; }
  return 2;
}

static int poly_inside(const rscene *s, const rprim *p, d3 q) {
  int i, j, in = 0;
  double qu, qv;
#define U(v) (p->ax == 0 ? (v).y : (v).x)
#define V(v) (p->ax == 2 ? (v).y : (v).z)
  qu = U(q); qv = V(q);
  for (i = 0, j = p->nv - 1; i < p->nv; j = i++) {
    d3 a = s->verts[p->v0 + i], b = s->verts[p->v0 + j];
    double au = U(a), av = V(a), bu = U(b), bv = V(b);
    if ((av > qv) != (bv > qv) && qu < (bu - au) * (qv - av) / (bv - av) + au) in = !in;
  }
#undef U
#undef V
  return in;
}

/* Hit of one primitive: smallest t in (tmin, tmax); fills ng. */
static int prim_hit(const rscene *s, const rprim *p, d3 o, d3 d, double tmin,
                    double tmax, int eye, double *tt, d3 *ng) {
  double t[2]; int n, i;
  d3 q;
  /* bounding-sphere reject */
  {
    d3 oc = d3sub(o, p->bc);
    double b = d3dot(oc, d), dd = d3dot(d, d), c = d3dot(oc, oc) - p->br * p->br * 1.0000001;
    if (c > 0 && (b > 0 || b * b < dd * c)) return 0;
  }
  switch (p->kind) {
  case R_SPHERE: case R_CAP: {
    d3 C = p->kind == R_SPHERE ? p->c : p->p;
    double R = p->kind == R_SPHERE ? p->r : fabs(p->R);
    d3 oc = d3sub(o, C);
    n = quad(d3dot(d, d), 2 * d3dot(oc, d), d3dot(oc, oc) - R * R, t);
    for (i = 0; i < n; i++) {
      d3 w, g;
      if (t[i] <= tmin || t[i] >= tmax) continue;
      w = d3mad(o, d, t[i]);
      if (p->kind == R_SPHERE) {
        g = d3mul(d3sub(w, C), 1.0 / R);
        if (eye && ((d3dot(d, g) < 0) == p->inside)) continue;
      } else {
        d3 wv = d3sub(w, p->c);
        double ax = d3dot(wv, p->a);
        if (d3dot(d3sub(w, C), d3sub(p->c, C)) <= 0) continue;
        if (d3dot(wv, wv) - ax * ax > p->rim * p->rim) continue;
        g = d3mul(d3sub(C, w), 1.0 / p->R);
      }
      *tt = t[i]; *ng = g; return 1;
    }
    return 0; }
  case R_CONE: {
    double k = (p->r1 - p->r0) / p->len;
    d3 oq = d3sub(o, p->c);
    double oa = d3dot(oq, p->a), da = d3dot(d, p->a), rr = p->r0 + k * oa;
    n = quad(d3dot(d, d) - da * da - k * k * da * da,
             2 * (d3dot(oq, d) - oa * da - k * da * rr),
             d3dot(oq, oq) - oa * oa - rr * rr, t);
    for (i = 0; i < n; i++) {
      double h; d3 w, rad, g;
      if (t[i] <= tmin || t[i] >= tmax) continue;
      h = oa + t[i] * da;
      if (h < 0 || h > p->len || p->r0 + k * h < 0) continue;
      w = d3mad(o, d, t[i]);
      rad = d3unit(d3sub(d3sub(w, p->c), d3mul(p->a, h)));
      g = d3unit(d3sub(rad, d3mul(p->a, k)));
      if (eye && ((d3dot(d, g) < 0) == p->inside)) continue;
      *tt = t[i]; *ng = g; return 1;
    }
    return 0; }
  case R_DISH: {
    d3 oq = d3sub(o, p->c);
    double qx = d3dot(oq, p->e1), qy = d3dot(oq, p->e2), qz = d3dot(oq, p->a);
    double dx = d3dot(d, p->e1), dy = d3dot(d, p->e2), dz = d3dot(d, p->a);
    n = quad(dx * dx + dy * dy, 2 * (qx * dx + qy * dy - 2 * p->f * dz),
             qx * qx + qy * qy - 4 * p->f * qz, t);
    for (i = 0; i < n; i++) {
      double x, y;
      if (t[i] <= tmin || t[i] >= tmax) continue;
      x = qx + t[i] * dx; y = qy + t[i] * dy;
      if (x * x + y * y > p->rim * p->rim) continue;
      *tt = t[i];
      *ng = d3unit(d3sub(p->a, d3mul(d3add(d3mul(p->e1, x), d3mul(p->e2, y)), 0.5 / p->f)));
      return 1;
    }
    return 0; }
  case R_POLY: case R_PATCH: {
    double dn = d3dot(d, p->n), th;
    if (dn == 0) return 0;
    th = d3dot(d3sub(p->c, o), p->n) / dn;
    if (th <= tmin || th >= tmax) return 0;
    q = d3mad(o, d, th);
    if (!poly_inside(s, p, q)) return 0;
    *tt = th; *ng = p->n; return 1; }
  }
  return 0;
}

int rref_hit(const rscene *s, d3 o, d3 d, double tmin, double tmax, int eye,
             int skip, rhit *h) {
  int i, found = 0;
  for (i = 0; i < s->nprims; i++) {
    double t; d3 g;
    if (i == skip) continue;
    if (prim_hit(s, &s->prims[i], o, d, tmin, tmax, eye, &t, &g)) {
      tmax = t; found = 1;
      h->t = t; h->prim = i; h->ng = g;
    }
  }
  if (found) h->p = d3mad(o, d, h->t);
  return found;
}

int rref_clear(const rscene *s, d3 a, d3 b) {
  d3 d = d3sub(b, a);
  double len = d3len(d), eps = 1e-8 * s->scale;
  rhit h;
  if (len <= 2 * eps) return 1;
  d = d3mul(d, 1.0 / len);
  return !rref_hit(s, a, d, eps, len - eps, 0, -1, &h);
}

/* ---- mirror geometry ----------------------------------------------------- */

/* Canonical reflecting-side normal of a curved mirror at w (no side test). */
static d3 mnormal(const rprim *p, d3 w) {
  switch (p->kind) {
  case R_SPHERE: {
    d3 g = d3unit(d3sub(w, p->c));
    return p->inside ? d3mul(g, -1) : g; }
  case R_CAP:
    return d3unit(d3mul(d3sub(p->p, w), p->R > 0 ? 1 : -1));
  case R_CONE: {
    double k = (p->r1 - p->r0) / p->len, h = d3dot(d3sub(w, p->c), p->a);
    d3 rad = d3unit(d3sub(d3sub(w, p->c), d3mul(p->a, h)));
    d3 g = d3unit(d3sub(rad, d3mul(p->a, k)));
    return p->inside ? d3mul(g, -1) : g; }
  case R_DISH: {
    d3 q = d3sub(w, p->c);
    double x = d3dot(q, p->e1), y = d3dot(q, p->e2);
    return d3unit(d3sub(p->a, d3mul(d3add(d3mul(p->e1, x), d3mul(p->e2, y)), 0.5 / p->f))); }
  }
  return p->n;
}

int rref_mnormal(const rscene *s, int k, d3 w, d3 q, d3 *n) {
  const rprim *p = &s->prims[k];
  d3 g = mnormal(p, w);
  double side = d3dot(d3sub(q, w), g);
  if (p->kind == R_POLY || p->kind == R_PATCH) {
    *n = side >= 0 ? g : d3mul(g, -1);
    return side != 0;
  }
  *n = g;
  return side > 0;
}

static void outer(double S[3][3], d3 u, double k) {
  double a[3] = {u.x, u.y, u.z};
  int i, j;
  for (i = 0; i < 3; i++) for (j = 0; j < 3; j++) S[i][j] += k * a[i] * a[j];
}

void rref_shape(const rscene *s, int k, d3 w, double S[3][3]) {
  const rprim *p = &s->prims[k];
  d3 n = mnormal(p, w);
  memset(S, 0, 9 * sizeof(double));
  switch (p->kind) {
  case R_SPHERE: case R_CAP: {
    double kk = p->kind == R_SPHERE ? (p->inside ? 1 / p->r : -1 / p->r) : 1 / p->R;
    d3 t1 = d3perp(n), t2 = d3cross(n, t1);
    outer(S, t1, kk); outer(S, t2, kk);
    break; }
  case R_CONE: {
    double h = d3dot(d3sub(w, p->c), p->a);
    d3 radv = d3sub(d3sub(w, p->c), d3mul(p->a, h));
    double rho = d3len(radv);
    d3 rad = d3mul(radv, 1 / rho), u = d3cross(p->a, rad);
    outer(S, u, -d3dot(rad, n) / rho);
    break; }
  case R_DISH: {
    d3 q = d3sub(w, p->c);
    double x = d3dot(q, p->e1), y = d3dot(q, p->e2), rho = sqrt(x * x + y * y);
    double u = rho / (2 * p->f), k0 = 1 / (2 * p->f);
    double km = k0 / pow(1 + u * u, 1.5), kc = k0 / sqrt(1 + u * u);
    d3 c, m;
    if (rho < 1e-12 * p->rim) { c = d3perp(n); }
    else c = d3cross(p->a, d3unit(d3add(d3mul(p->e1, x), d3mul(p->e2, y))));
    m = d3cross(n, c);
    outer(S, m, km); outer(S, c, kc);
    break; }
  }
}

static double quadform(double S[3][3], d3 a, d3 b) {
  double u[3] = {a.x, a.y, a.z}, v[3] = {b.x, b.y, b.z}, r = 0;
  int i, j;
  for (i = 0; i < 3; i++) for (j = 0; j < 3; j++) r += u[i] * S[i][j] * v[j];
  return r;
}

double rref_path_E(const rscene *s, int k, d3 L, d3 w, d3 n, d3 P, d3 m) {
  double S[3][3], d1, ct, d, Stt, Sss, Sts, Q11, Q22, Q12, A, rm;
  d3 i, r, sv, tv;
  i = d3sub(w, L); d1 = d3len(i); i = d3mul(i, 1 / d1);
  ct = -d3dot(i, n);
  if (ct <= 0) return 0;
  r = d3mad(i, n, 2 * ct);
  rm = -d3dot(r, m);
  if (rm <= 0) return 0;
  d = d3len(d3sub(P, w));
  rref_shape(s, k, w, S);
  sv = d3cross(i, n);
  sv = d3len(sv) < 1e-12 ? d3perp(n) : d3unit(sv);
  tv = d3cross(sv, n);
  Stt = quadform(S, tv, tv); Sss = quadform(S, sv, sv); Sts = quadform(S, tv, sv);
  Q11 = 1 / d1 - 2 * Stt / ct; Q22 = 1 / d1 - 2 * Sss * ct; Q12 = -2 * Sts;
  A = 1 + d * (Q11 + Q22) + d * d * (Q11 * Q22 - Q12 * Q12);
  if (A == 0) return 0;       /* exactly on a caustic: measure zero */
  return rm / (d1 * d1 * fabs(A));
}

/* ---- specular paths: law of reflection by Newton ------------------------- */

/* The chart of curved mirror p around base point b: what the point at
** offset (u, v) needs of b, computed once per base point (chart_at). */
typedef struct { d3 b, g, t1, t2; double h, ph, x, y; } cbase;

static void chart_base(const rprim *p, d3 b, cbase *cb) {
  cb->b = b;
  switch (p->kind) {
  case R_SPHERE: case R_CAP: {
    d3 C = p->kind == R_SPHERE ? p->c : p->p;
    cb->g = d3unit(d3sub(b, C)); cb->t1 = d3perp(cb->g); cb->t2 = d3cross(cb->g, cb->t1);
    break; }
  case R_CONE: {
    d3 q = d3sub(b, p->c);
    cb->h = d3dot(q, p->a); cb->ph = atan2(d3dot(q, p->e2), d3dot(q, p->e1));
    break; }
  case R_DISH: {
    d3 q = d3sub(b, p->c);
    cb->x = d3dot(q, p->e1); cb->y = d3dot(q, p->e2);
    break; }
  }
}

/* Point of the chart of curved mirror p around base point cb->b, offset (u,v). */
static d3 chart_at(const rprim *p, const cbase *cb, double u, double v) {
  switch (p->kind) {
  case R_SPHERE: case R_CAP: {
    d3 C = p->kind == R_SPHERE ? p->c : p->p;
    double R = p->kind == R_SPHERE ? p->r : fabs(p->R);
    d3 q = d3add(d3mul(cb->g, R), d3add(d3mul(cb->t1, u), d3mul(cb->t2, v)));
    return d3add(C, d3mul(d3unit(q), R)); }
  case R_CONE: {
    double rs = fmax(p->r0, p->r1), k = (p->r1 - p->r0) / p->len, rho;
    double h = cb->h + u, ph = cb->ph + v / rs;
    rho = p->r0 + k * h;
    return d3add(d3add(p->c, d3mul(p->a, h)),
                 d3mul(d3add(d3mul(p->e1, cos(ph)), d3mul(p->e2, sin(ph))), rho)); }
  case R_DISH: {
    double x = cb->x + u, y = cb->y + v;
    return d3add(d3add(p->c, d3mul(p->a, (x * x + y * y) / (4 * p->f))),
                 d3add(d3mul(p->e1, x), d3mul(p->e2, y))); }
  }
  return cb->b;
}

/* Point of the chart of curved mirror p around base point b, offset (u,v). */
static d3 chart(const rprim *p, d3 b, double u, double v) {
  cbase cb;
  chart_base(p, b, &cb);
  return chart_at(p, &cb, u, v);
}

static int in_domain(const rprim *p, d3 w) {
  switch (p->kind) {
  case R_CAP: {
    d3 wv = d3sub(w, p->c);
    double ax = d3dot(wv, p->a);
    return d3dot(d3sub(w, p->p), d3sub(p->c, p->p)) > 0 &&
           d3dot(wv, wv) - ax * ax <= p->rim * p->rim; }
  case R_CONE: {
    double h = d3dot(d3sub(w, p->c), p->a);
    return h >= 0 && h <= p->len && p->r0 + (p->r1 - p->r0) / p->len * h >= 0; }
  case R_DISH: {
    d3 q = d3sub(w, p->c);
    double x = d3dot(q, p->e1), y = d3dot(q, p->e2);
    return x * x + y * y <= p->rim * p->rim; }
  }
  return 1;
}

/* 1 when w has wandered so far outside the mirror's domain that Newton is
** not converging to a point of it (saves the iterations of seeds whose
** root lies beyond the rim). */
static int far_out(const rprim *p, d3 w) {
  switch (p->kind) {
  case R_CAP: {           /* angle from the vertex, seen from the centre */
    double R = fabs(p->R), c = d3dot(d3sub(w, p->p), d3sub(p->c, p->p)) / (R * R);
    return acos(fmax(-1, fmin(1, c))) > fmin(M_PI, 1.5 * asin(p->rim / R) + 0.1); }
  case R_CONE: {
    double h = d3dot(d3sub(w, p->c), p->a);
    return h < -0.5 * p->len || h > 1.5 * p->len; }
  case R_DISH: {
    d3 q = d3sub(w, p->c);
    double x = d3dot(q, p->e1), y = d3dot(q, p->e2);
    return x * x + y * y > 2.25 * p->rim * p->rim; }
  }
  return 0;
}

/* Residual of the law of reflection at chart point (u,v) around cb->b:
** the tangential part of unit(L-w)+unit(P-w), in the basis e1,e2 at b. */
static void resid(const rprim *p, const cbase *cb, double u, double v, d3 L, d3 P,
                  d3 e1, d3 e2, double F[2]) {
  d3 w = chart_at(p, cb, u, v), n = mnormal(p, w);
  d3 h = d3add(d3unit(d3sub(L, w)), d3unit(d3sub(P, w)));
  d3 ht = d3sub(h, d3mul(n, d3dot(h, n)));
  F[0] = d3dot(ht, e1); F[1] = d3dot(ht, e2);
}

/* Newton from seed b; 1 and the point in *out when it converged.  The
** chart base and the residual at the point a step accepted are what the
** next iteration starts from (the same numbers: computed once). */
static int newton(const rprim *p, d3 b, d3 L, d3 P, d3 *out) {
  double size = p->br, hstep = 1e-6 * p->br, F[2];
  int it;
  cbase cb;
  d3 n = mnormal(p, b), e1 = d3perp(n), e2 = d3cross(n, e1);
  chart_base(p, b, &cb);
  resid(p, &cb, 0, 0, L, P, e1, e2, F);
  for (it = 0; it < 40; it++) {
    double Fu1[2], Fv1[2], J[2][2], det, du, dv, f0, st, lam, G[2];
    cbase nc;
    d3 nb = b, nn = n, g1 = e1, g2 = e2;
    f0 = hypot(F[0], F[1]);
    if (f0 < 1e-13) { *out = b; return 1; }
    /* forward differences: the Jacobian only steers, the residual is exact */
    resid(p, &cb, hstep, 0, L, P, e1, e2, Fu1);
    resid(p, &cb, 0, hstep, L, P, e1, e2, Fv1);
    J[0][0] = (Fu1[0] - F[0]) / hstep; J[1][0] = (Fu1[1] - F[1]) / hstep;
    J[0][1] = (Fv1[0] - F[0]) / hstep; J[1][1] = (Fv1[1] - F[1]) / hstep;
    det = J[0][0] * J[1][1] - J[0][1] * J[1][0];
    if (det == 0 || !isfinite(det)) return 0;
    du = -(J[1][1] * F[0] - J[0][1] * F[1]) / det;
    dv = -(-J[1][0] * F[0] + J[0][0] * F[1]) / det;
    st = hypot(du, dv);
    if (!isfinite(st)) return 0;
    if (st > 0.3 * size) { du *= 0.3 * size / st; dv *= 0.3 * size / st; st = 0.3 * size; }
    /* damped step: accept the first of 1, 1/2, 1/4, ... that reduces |F| */
    for (lam = 1; lam > 1e-3; lam *= 0.5) {
      nb = chart_at(p, &cb, lam * du, lam * dv);
      nn = mnormal(p, nb); g1 = d3perp(nn); g2 = d3cross(nn, g1);
      chart_base(p, nb, &nc);
      resid(p, &nc, 0, 0, L, P, g1, g2, G);
      if (hypot(G[0], G[1]) < f0 || lam * st < 1e-12 * size) break;
    }
    if (lam <= 1e-3) return 0;
    b = nb; cb = nc;
    if (far_out(p, b)) return 0;
    if (lam * st < 1e-14 * size) {
      resid(p, &cb, 0, 0, L, P, e1, e2, F);
      if (hypot(F[0], F[1]) < 1e-9) { *out = b; return 1; }
      return 0;
    }
    n = nn; e1 = g1; e2 = g2; F[0] = G[0]; F[1] = G[1];
  }
  return 0;
}

static int seeds(const rprim *p, int ns, d3 *out, int max) {
  int i, j, n = 0;
  switch (p->kind) {
  case R_SPHERE: {
    int N = ns * ns;
    for (i = 0; i < N && n < max; i++) {
      double z = 1 - (2.0 * i + 1) / N, r = sqrt(fmax(0, 1 - z * z)), ph = i * 2.399963229728653;
      out[n++] = d3add(p->c, d3mul(d3v(r * cos(ph), r * sin(ph), z), p->r));
    }
    break; }
  case R_CAP: case R_DISH:
    for (i = 0; i < ns; i++) for (j = 0; j < ns; j++) {
      double x = ((i + 0.5) / ns * 2 - 1) * p->rim, y = ((j + 0.5) / ns * 2 - 1) * p->rim;
      d3 q;
      if (x * x + y * y > p->rim * p->rim || n >= max) continue;
      q = d3add(p->c, d3add(d3mul(p->e1, x), d3mul(p->e2, y)));
      if (p->kind == R_CAP)
        out[n++] = d3add(p->p, d3mul(d3unit(d3sub(q, p->p)), fabs(p->R)));
      else
        out[n++] = chart(p, p->c, x, y);
    }
    break;
  case R_CONE: {          /* ns/2 heights (a generator is straight) x 2 ns angles */
    int nh = ns / 2 > 2 ? ns / 2 : 2;
    for (i = 0; i < nh; i++) for (j = 0; j < 2 * ns; j++) {
      double h = (i + 0.5) / nh * p->len, ph = (j + 0.5) / (2 * ns) * 2 * M_PI;
      double rho = p->r0 + (p->r1 - p->r0) / p->len * h;
      if (n >= max) continue;
      out[n++] = d3add(d3add(p->c, d3mul(p->a, h)),
                       d3mul(d3add(d3mul(p->e1, cos(ph)), d3mul(p->e2, sin(ph))), rho));
    }
    break; }
  }
  return n;
}

int rref_specular(const rscene *s, const ropts *o, int k, d3 L, d3 P, int vis,
                  d3 *w, d3 *nrm, int max) {
  const rprim *p = &s->prims[k];
  int cnt = 0, i, j, ns;
  d3 sd[1024];
  if (p->kind == R_POLY || p->kind == R_PATCH) {
    /* flat: the mirror image of L, joined to P, crosses the plane at w */
    double sl = d3dot(d3sub(L, p->c), p->n), sp = d3dot(d3sub(P, p->c), p->n);
    d3 Li, q, n;
    if (sl * sp <= 0) return 0;
    Li = d3mad(L, p->n, -2 * sl);       /* at signed distance -sl */
    q = d3add(Li, d3mul(d3sub(P, Li), sl / (sl + sp)));
    if (!poly_inside(s, p, q)) return 0;
    n = sl > 0 ? p->n : d3mul(p->n, -1);
    if (d3len(d3sub(q, P)) < 1e-9 * s->scale) return 0;
    if (vis && (!rref_clear(s, L, q) || !rref_clear(s, q, P))) return 0;
    if (max > 0) { w[0] = q; nrm[0] = n; }
    return 1;
  }
  if (p->kind == R_CONE && !p->inside) {
    /* the outside of a cone is convex: from a point P inside the infinite
       cone that carries it, every tangent plane has P behind it, so no
       point passes the side test below (n . (P - q) > 0); the margin keeps
       that exact against rounding */
    double hP = d3dot(d3sub(P, p->c), p->a), rad = p->r0 + (p->r1 - p->r0) / p->len * hP;
    if (rad > 0 && d3len(d3sub(d3sub(P, p->c), d3mul(p->a, hP))) < rad * (1 - 1e-6)) return 0;
  }
  ns = o && o->nseed > 0 ? o->nseed : 8;
  if (ns > 22) ns = 22;
  if ((p->kind == R_SPHERE && !p->inside) || (p->kind == R_CAP && p->R < 0)) {
    /* convex: the specular point on the whole sphere is unique (from the
       point of the sphere on the bisector of L and P seen from the centre
       Newton converges); the cap keeps it only when it lies on the cap */
    d3 C = p->kind == R_SPHERE ? p->c : p->p;
    double R = p->kind == R_SPHERE ? p->r : -p->R;
    d3 bis = d3add(d3unit(d3sub(L, C)), d3unit(d3sub(P, C)));
    if (d3len(bis) > 1e-6) {
      sd[0] = d3mad(C, d3unit(bis), R);
      ns = 1;
    } else ns = seeds(p, ns, sd, 1024);
  } else
    ns = seeds(p, ns, sd, 1024);
  for (i = 0; i < ns && cnt < max; i++) {
    d3 q, n;
    int dup = 0;
    if (!newton(p, sd[i], L, P, &q)) continue;
    if (!in_domain(p, q)) continue;
    n = mnormal(p, q);
    if (d3dot(d3sub(L, q), n) <= 0 || d3dot(d3sub(P, q), n) <= 0) continue;
    if (d3len(d3sub(q, P)) < 1e-7 * p->br || d3len(d3sub(q, L)) < 1e-7 * p->br) continue;
    for (j = 0; j < cnt; j++) if (d3len(d3sub(w[j], q)) < 1e-7 * p->br) dup = 1;
    if (dup) continue;
    if (vis && (!rref_clear(s, L, q) || !rref_clear(s, q, P))) continue;
    w[cnt] = q; nrm[cnt] = n; cnt++;
  }
  return cnt;
}

int rref_caustic(const rscene *s, const ropts *o, d3 P, d3 m, int self,
                 double E[3]) {
  int l, k, j, paths = 0;
  (void)self;
  for (k = 0; k < s->nprims; k++) {
    const rprim *p = &s->prims[k];
    double ks = s->mats[p->mat].ks;
    if (ks <= 0) continue;
    for (l = 0; l < s->nlights; l++) {
      d3 w[16], n[16];
      int c = rref_specular(s, o, k, s->lpos[l], P, 1, w, n, 16);
      for (j = 0; j < c; j++) {
        double e = ks * rref_path_E(s, k, s->lpos[l], w[j], n[j], P, m);
        E[0] += e * s->lI[l][0]; E[1] += e * s->lI[l][1]; E[2] += e * s->lI[l][2];
      }
      paths += c;
    }
  }
  return paths;
}

void rref_refl_exact(void *ctx, const rscene *s, d3 P, d3 m, int prim,
                     double E[3]) {
  rref_caustic(s, (const ropts *)ctx, P, m, prim, E);
}

/* ---- camera and image ---------------------------------------------------- */

void rref_camray(const rscene *s, int w, int h, double px, double py,
                 d3 *o, d3 *d) {
  d3 f = d3unit(d3sub(s->at, s->from));
  d3 r = d3unit(d3cross(f, s->up)), u = d3cross(r, f);
  double th = tan(0.5 * s->angle * M_PI / 180);
  double x = (2 * px / w - 1) * th * w / h, y = (1 - 2 * py / h) * th;
  *o = s->from;
  *d = d3unit(d3add(f, d3add(d3mul(r, x), d3mul(u, y))));
}

typedef struct { double rad[3], dir[3], refl[3]; int prim, mirror; } sample;

/* Diffuse radiance of point P (normal m facing the viewer) on prim k. */
static void shade_diffuse(const rscene *s, const rrender *r, d3 P, d3 m, int k,
                          double dir[3], double refl[3]) {
  const double *kd = s->mats[s->prims[k].mat].kd;
  double Ed[3] = {0, 0, 0}, Er[3] = {0, 0, 0};
  int l, c;
  if (kd[0] <= 0 && kd[1] <= 0 && kd[2] <= 0) {
    for (c = 0; c < 3; c++) dir[c] = refl[c] = 0;
    return;
  }
  for (l = 0; l < s->nlights; l++) {
    d3 v = d3sub(s->lpos[l], P);
    double d2 = d3dot(v, v), cs = d3dot(v, m) / sqrt(d2);
    if (cs <= 0 || !rref_clear(s, P, s->lpos[l])) continue;
    for (c = 0; c < 3; c++) Ed[c] += s->lI[l][c] * cs / d2;
  }
  if (r->refl) r->refl(r->ctx, s, P, m, k, Er);
  for (c = 0; c < 3; c++) {
    dir[c] = kd[c] / M_PI * (Ed[c] + s->ambient[c]);
    refl[c] = kd[c] / M_PI * Er[c];
  }
}

static void trace(const rscene *s, const rrender *r, d3 o, d3 d, double tmin,
                  int depth, sample *out) {
  rhit h; d3 m, n;
  int c, k;
  double dir[3], refl[3];
  const rmat *mt;
  for (c = 0; c < 3; c++) out->rad[c] = out->dir[c] = out->refl[c] = 0;
  out->prim = -1; out->mirror = 0;
  if (!rref_hit(s, o, d, tmin, 1e300, 1, -1, &h)) {
    for (c = 0; c < 3; c++) out->rad[c] = s->bg[c];
    return;
  }
  k = h.prim; mt = &s->mats[s->prims[k].mat];
  out->prim = k;
  m = d3dot(h.ng, d) < 0 ? h.ng : d3mul(h.ng, -1);
  shade_diffuse(s, r, h.p, m, k, dir, refl);
  for (c = 0; c < 3; c++) {
    out->rad[c] = dir[c] + refl[c]; out->dir[c] = dir[c]; out->refl[c] = refl[c];
  }
  if (mt->ks > 0 && rref_mnormal(s, k, h.p, o, &n)) {
    out->mirror = 1;
    if (depth < r->bounces) {
      sample sub;
      d3 rd = d3mad(d, n, -2 * d3dot(d, n));
      trace(s, r, h.p, rd, 1e-8 * s->scale, depth + 1, &sub);
      for (c = 0; c < 3; c++) out->rad[c] += mt->ks * sub.rad[c];
    }
  }
}

void rref_pixel(const rscene *s, const rrender *r, int w, int h, int i, int j,
                int aa, double rgb[3], double dir[3], double refl[3], int *mirror,
                int *prim) {
  int a, b, c, mir = 0, pr = -2, mixed = 0;
  double acc[3][3] = {{0}};
  d3 fw = d3unit(d3sub(s->at, s->from));
  if (aa < 1) aa = 1;
  for (a = 0; a < aa; a++) for (b = 0; b < aa; b++) {
    d3 o, d; sample sm;
    rref_camray(s, w, h, i + (a + 0.5) / aa, j + (b + 0.5) / aa, &o, &d);
    trace(s, r, o, d, s->hither / d3dot(d, fw), 0, &sm);
    for (c = 0; c < 3; c++) {
      acc[0][c] += sm.rad[c]; acc[1][c] += sm.dir[c]; acc[2][c] += sm.refl[c];
    }
    mir |= sm.mirror;
    if (pr == -2) pr = sm.prim; else if (pr != sm.prim) mixed = 1;
  }
  for (c = 0; c < 3; c++) {
    rgb[c] = acc[0][c] / (aa * aa);
    dir[c] = mir ? 0 : acc[1][c] / (aa * aa);
    refl[c] = mir ? 0 : acc[2][c] / (aa * aa);
  }
  *mirror = mir;
  *prim = mixed ? -3 : pr;
}

int rref_render(const rscene *s, const rrender *r, int w, int h, rimage *im) {
  int i, j, c;
  im->w = w; im->h = h;
  im->rgb = calloc((size_t)w * h * 3, sizeof(float));
  im->dir = calloc((size_t)w * h * 3, sizeof(float));
  im->refl = calloc((size_t)w * h * 3, sizeof(float));
  im->mask = calloc((size_t)w * h * 3, sizeof(float));
  im->prim = calloc((size_t)w * h, sizeof(int));
  if (!im->rgb || !im->dir || !im->refl || !im->mask || !im->prim) return 0;
  for (j = 0; j < h; j++) {
    for (i = 0; i < w; i++) {
      double rgb[3], dir[3], refl[3];
      int mir, prim;
      size_t q = (size_t)j * w + i;
      rref_pixel(s, r, w, h, i, j, r->aa, rgb, dir, refl, &mir, &prim);
      for (c = 0; c < 3; c++) {
        im->rgb[3 * q + c] = (float)rgb[c];
        im->dir[3 * q + c] = (float)dir[c];
        im->refl[3 * q + c] = (float)refl[c];
      }
      im->prim[q] = prim;
      im->mask[3 * q + 2] = mir ? 1.0f : 0.0f;
    }
    if (r->verbose && (j % 16 == 15)) { fprintf(stderr, "\r%d/%d", j + 1, h); }
  }
  if (r->verbose) fprintf(stderr, "\n");
  return 1;
}

static int cmpf(const void *a, const void *b) {
  float x = *(const float *)a, y = *(const float *)b;
  return (x > y) - (x < y);
}

/* Masks: R caustic region: non-mirror surface pixels whose reflected part
** exceeds 5% of the 99th percentile of the reflected part or 10% of their
** direct part.  G direct region: non-mirror surface pixels outside the
** caustic region with direct part > 0 and reflected part <= 1% of it.
** B mirror pixels.  erode: drop pixels next to a change of primary
** primitive (silhouettes, where tessellated geometry must differ). */
void rref_masks(rimage *im, int erode) {
  size_t n = (size_t)im->w * im->h, i, cnt = 0;
  float *v = malloc(n * sizeof(float)), ref = 0;
  int x, y;
  for (i = 0; i < n; i++) {
    float rf = (im->refl[3 * i] + im->refl[3 * i + 1] + im->refl[3 * i + 2]) / 3;
    if (rf > 0) v[cnt++] = rf;
  }
  if (cnt) { qsort(v, cnt, sizeof(float), cmpf); ref = v[(size_t)(0.99 * (cnt - 1))]; }
  free(v);
  for (y = 0; y < im->h; y++) for (x = 0; x < im->w; x++) {
    size_t q = (size_t)y * im->w + x;
    float rf = (im->refl[3 * q] + im->refl[3 * q + 1] + im->refl[3 * q + 2]) / 3;
    float dr = (im->dir[3 * q] + im->dir[3 * q + 1] + im->dir[3 * q + 2]) / 3;
    int mir = im->mask[3 * q + 2] > 0, surf = im->prim[q] >= 0 || im->prim[q] == -3;
    int edge = im->prim[q] == -3;
    if (erode) {
      int p0 = im->prim[q];
      if (x > 0 && im->prim[q - 1] != p0) edge = 1;
      if (x < im->w - 1 && im->prim[q + 1] != p0) edge = 1;
      if (y > 0 && im->prim[q - im->w] != p0) edge = 1;
      if (y < im->h - 1 && im->prim[q + im->w] != p0) edge = 1;
    }
    im->mask[3 * q] = im->mask[3 * q + 1] = 0;
    if (erode && edge) { im->mask[3 * q + 2] = 0; continue; }
    if (mir || !surf) continue;
    if (rf > 0 && (rf > 0.05f * ref || rf > 0.1f * dr)) im->mask[3 * q] = 1;
    else if (dr > 0 && rf <= 0.01f * dr) im->mask[3 * q + 1] = 1;
  }
}

void rref_image_free(rimage *im) {
  free(im->rgb); free(im->dir); free(im->refl); free(im->mask); free(im->prim);
  memset(im, 0, sizeof *im);
}
