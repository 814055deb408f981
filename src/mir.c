/*
** mir.c -- the mirror pixels of curved mirrors (see mir.h).
*/
#include "mir.h"
#include "pm.h"
#include "plat.h"

/* A grid corner's trace: its reflector (-1: no curved mirror there) and
** the triangle its reflected ray hit (-1: none, or left the scene). */
typedef struct mir_cn { int refl, tri; } mir_cn;

/* The reflector of curved mirror shown at pixel o, -1: none (not a
** mirror, or a flat one of pm.c's). */
static int mir_refl(const rnd_ctx *r, long o)
{
  int t = r->ztri[o], k;
  if (t < 0 || (k = r->mesh.tris[t].refl) < 0 || r->maps[k].planar) return -1;
  return k;
}

/* The mirror point of pixel (x, y), its unit normal turned towards the
** eye and the unit reflected eye ray (rnd.c pix_geom's point and normal,
** computed alike). */
static void mir_ray(const rnd_ctx *r, const v3 *col, const v3 *row, int x,
                    int y, v3 *P, v3 *rv)
{
  long o = (long)y * r->o.w + x;
  const tess_tri *t = &r->mesh.tris[r->ztri[o]];
  v3 dir = v3_add(row[y], col[x]), n, v;
  *P = v3_add(r->cam.eye, v3_scale(dir, fx_qinv(r->cam.near, r->zq[o])));
  tess_interp(&r->mesh, t, P, 1, &n, 0);
  if (v3_dot(t->n, dir) > 0) n = v3_neg(n);
  v = v3_unit(v3_neg(dir));
  *rv = v3_unit(v3_sub(v3_scale(n, 2 * v3_dot(n, v)), v));
}

/* Does the ray P + t rv meet triangle T beyond ZEM_TMIN inside it (its
** barycentrics, edges included)?  *th: the distance. */
static int mir_on_tri(const tess_mesh *m, const tess_tri *T, v3 P, v3 rv,
                      fx *th)
{
  v3 d;
  fx b1, b2;
  if (T->flags & TT_SLIVER) return 0;
  *th = zem_plane_t(T, P, rv);
  if (*th <= ZEM_TMIN) return 0;
  d = v3_sub(v3_add(P, v3_scale(rv, *th)), m->verts[T->v[0]].p);
  b1 = v3_dot(d, T->g1);
  b2 = v3_dot(d, T->g2);
  return b1 >= 0 && b2 >= 0 && b1 <= FX_ONE - b2;
}

/* Mirror pixel (x, y) of reflector k into the next record: its reflected
** ray tried first on the nT triangles T[] (its block's corners' hits: one,
** or up to four of one plane), else walked through k's map.  Returns the
** triangle hit (-1: it left the scene), -2 on out of memory. */
static int mir_pixel(rnd_ctx *r, const v3 *col, const v3 *row, int x, int y,
                     int k, const int *T, int nT)
{
  long o = (long)y * r->o.w + x;
  rnd_mirror *mp = &r->mir[r->nmir++];
  v3 P, rv;
  fx th;
  int i;
  mir_ray(r, col, row, x, y, &P, &rv);
  mp->o = o;
  mp->ks = r->s->mats[r->mesh.tris[r->ztri[o]].mat].ks;
  mp->E[0] = mp->E[1] = mp->E[2] = 0;
  r->st.mirror_pixels++;
  for (i = 0; i < nT; i++)
    if (mir_on_tri(&r->mesh, &r->mesh.tris[T[i]], P, rv, &th)) break;
  if (i < nT) {
    mp->tri = T[i];
    r->st.mirror_fast++;
  } else {
    mp->tri = zem_trace(&r->maps[k], &r->mesh, P, rv, ZEM_TMIN, &th);
    if (r->maps[k].oom) return -2;
  }
  if (mp->tri < 0) { r->st.mirror_misses++; return -1; }
  mp->H = v3_add(P, v3_scale(rv, th));
  tess_interp(&r->mesh, &r->mesh.tris[mp->tri], &mp->H, 1, &mp->nh, 0);
  if (v3_dot(r->mesh.tris[mp->tri].n, rv) > 0) mp->nh = v3_neg(mp->nh);
  return mp->tri;
}

/* The box of the picture that holds every curved mirror's pixel:
** columns x0..x1, rows y0..y1 (x1 < x0: none). */
typedef struct mir_box { int x0, y0, x1, y1; } mir_box;

/* Every pixel of rows y0..y1 of the box by its own walk.  0 on out of
** memory. */
static int mir_rows(rnd_ctx *r, const v3 *col, const v3 *row, const mir_box *bx,
                    int y0, int y1)
{
  int x, y, k;
  for (y = y0; y <= y1; y++)
    for (x = bx->x0; x <= bx->x1; x++)
      if ((k = mir_refl(r, (long)y * r->o.w + x)) >= 0 &&
          mir_pixel(r, col, row, x, y, k, 0, 0) < -1) return 0;
  return 1;
}

/* The grid corners of row y (the box's columns x0, x0 + 4, ... and x1)
** into c[0..gx].  0 on out of memory. */
static int mir_corners(rnd_ctx *r, const v3 *col, const v3 *row,
                       const mir_box *bx, int y, mir_cn *c, int gx)
{
  int i;
  for (i = 0; i <= gx; i++) {
    int x = bx->x0 + 4 * i < bx->x1 ? bx->x0 + 4 * i : bx->x1;
    c[i].refl = mir_refl(r, (long)y * r->o.w + x);
    c[i].tri = c[i].refl < 0 ? -1 : mir_pixel(r, col, row, x, y, c[i].refl, 0, 0);
    if (c[i].tri < -1) return 0;
  }
  return 1;
}

/* The triangles a pixel of reflector k tries first, given its block's
** four corners c: into T, their number returned.  When every corner shows
** k and its ray hit a triangle, either all the same one (T its one), or
** triangles of one plane (the same n and d: the distinct ones), the
** plane every corner's ray met; else none. */
static int mir_cands(const tess_mesh *m, const mir_cn *const *c, int k, int *T)
{
  int i, j, n = 1;
  const tess_tri *t0;
  for (i = 0; i < 4; i++) if (c[i]->refl != k || c[i]->tri < 0) return 0;
  T[0] = c[0]->tri;
  t0 = &m->tris[T[0]];
  for (i = 1; i < 4; i++) {
    const tess_tri *t = &m->tris[c[i]->tri];
    for (j = 0; j < n && T[j] != c[i]->tri; j++) {}
    if (j < n) continue;
    if (t->d != t0->d || t->n.x != t0->n.x || t->n.y != t0->n.y || t->n.z != t0->n.z)
      return 0;
    T[n++] = c[i]->tri;
  }
  return n;
}

/* The pixels of rows y0..y1 of the band between corner rows a (row y0)
** and b (row yb), but for the corners themselves (traced already): each
** tries its block's corners' triangles first (mir_cands).  0 on out of
** memory. */
static int mir_band(rnd_ctx *r, const v3 *col, const v3 *row, const mir_box *bx,
                    int y0, int y1, int yb, const mir_cn *a, const mir_cn *b,
                    int gx)
{
  int x, y;
  for (y = y0; y <= y1; y++) {
    int crow = y == y0 || y == yb;
    for (x = bx->x0; x <= bx->x1; x++) {
      int k, i, T[4], nT, u = x - bx->x0;
      const mir_cn *c[4];
      if ((k = mir_refl(r, (long)y * r->o.w + x)) < 0) continue;
      if (crow && (u % 4 == 0 || x == bx->x1)) continue;
      i = u / 4 < gx ? u / 4 : gx - 1;
      c[0] = a + i; c[1] = a + i + 1; c[2] = b + i; c[3] = b + i + 1;
      nT = mir_cands(&r->mesh, c, k, T);
      if (mir_pixel(r, col, row, x, y, k, T, nT) < -1) return 0;
    }
  }
  return 1;
}

/* The grid: the box in bands of 4 rows between corner rows (0, 4, ...
** and the last, relative to y0), each traced once.  0 on out of memory. */
static int mir_grid(rnd_ctx *r, const v3 *col, const v3 *row, const mir_box *bx)
{
  int gx = (bx->x1 - bx->x0 + 3) / 4, gy = (bx->y1 - bx->y0 + 3) / 4, j, ok;
  mir_cn *a = (mir_cn *)plat_alloc(2 * (unsigned long)(gx + 1) * sizeof(mir_cn));
  mir_cn *b = a + gx + 1, *keep = a;
  if (!a) return 0;
  ok = mir_corners(r, col, row, bx, bx->y0, a, gx);
  for (j = 0; ok && j < gy; j++) {
    int y0 = bx->y0 + 4 * j, y1 = y0 + 4 < bx->y1 ? y0 + 4 : bx->y1;
    mir_cn *t;
    ok = mir_corners(r, col, row, bx, y1, b, gx) &&
         mir_band(r, col, row, bx, y0, j == gy - 1 ? y1 : y1 - 1, y1, a, b, gx);
    t = a; a = b; b = t;
  }
  plat_free(keep);
  return ok;
}

int mir_trace(rnd_ctx *r, const v3 *col, const v3 *row)
{
  long n = 0;
  int x, y;
  mir_box bx;
  bx.x0 = r->o.w; bx.y0 = r->o.h; bx.x1 = bx.y1 = -1;
  for (y = 0; y < r->o.h; y++)
    for (x = 0; x < r->o.w; x++) {
      long o = (long)y * r->o.w + x;
      if (r->ztri[o] < 0 || r->mesh.tris[r->ztri[o]].refl < 0) continue;
      n++;
      if (mir_refl(r, o) < 0) continue;
      if (x < bx.x0) bx.x0 = x;
      if (x > bx.x1) bx.x1 = x;
      if (y < bx.y0) bx.y0 = y;
      bx.y1 = y;
    }
  if (!n) return 1;
  r->mir = (rnd_mirror *)plat_alloc((unsigned long)n * sizeof(rnd_mirror));
  if (!r->mir) return 0;
  if (!pm_eye(r, col, row)) return 0;    /* flat mirrors: their own pass */
  if (bx.x1 < 0) return 1;               /* no curved mirror in sight */
  /* a box one pixel thin has no block: every pixel walks */
  if (!r->o.q.mirgrid || bx.x1 == bx.x0 || bx.y1 == bx.y0)
    return mir_rows(r, col, row, &bx, bx.y0, bx.y1);
  return mir_grid(r, col, row, &bx);
}

void mir_shade(rnd_ctx *r)
{
  const scn_scene *s = r->s;
  int c, i;
  long q;
  for (q = 0; q < r->nmir; q++) {
    rnd_mirror *mp = &r->mir[q];
    if (mp->tri < 0) {
      for (c = 0; c < 3; c++)
        r->rgb[mp->o * 3 + c] = fx_add(r->rgb[mp->o * 3 + c], fx_mul(mp->ks, s->bg[c]));
      continue;
    }
    /* every lit map's reflected light at H (rnd.c gather_at's sum) */
    for (i = 0; i < r->mesh.nrefl; i++)
      if (r->maps[i].deposits)
        zem_irradiance(&r->maps[i], &r->mesh, mp->tri, &mp->H, r->o.q.filter, mp->E);
    for (c = 0; c < 3; c++) {
      fx L = fx_mul(r->kdpi[r->mesh.tris[mp->tri].mat * 3 + c], fx_add(mp->E[c], s->ambient[c]));
      r->rgb[mp->o * 3 + c] = fx_add(r->rgb[mp->o * 3 + c], fx_mul(mp->ks, L));
    }
  }
}
