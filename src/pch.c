/*
** pch.c -- pp patches as curved surfaces (see pch.h).
*/
#include "pch.h"

int pch_before(const tess_vert *a, const tess_vert *b)
{
  if (a->p.x != b->p.x) return a->p.x < b->p.x;
  if (a->p.y != b->p.y) return a->p.y < b->p.y;
  if (a->p.z != b->p.z) return a->p.z < b->p.z;
  if (a->n.x != b->n.x) return a->n.x < b->n.x;
  if (a->n.y != b->n.y) return a->n.y < b->n.y;
  return a->n.z < b->n.z;
}

void pch_point(const tess_vert *V, const int *v, const int *w, int L, v3 *p, v3 *n)
{
  int o[3], k = 0, i, j;
  fx f[3], h = 0;
  const tess_vert *u0;
  for (i = 0; i < 3; i++) if (w[i]) o[k++] = i;
  for (i = 1; i < k; i++)
    for (j = i; j > 0 && pch_before(&V[v[o[j]]], &V[v[o[j - 1]]]); j--) {
      int t = o[j]; o[j] = o[j - 1]; o[j - 1] = t;
    }
  u0 = &V[v[o[0]]];
  *p = u0->p;
  *n = u0->n;
  for (i = 0; i < k; i++) f[i] = (fx)((zb_i32)w[o[i]] * FX_ONE / L);
  for (i = 1; i < k; i++) {
    const tess_vert *u = &V[v[o[i]]];
    *p = v3_add(*p, v3_scale(v3_sub(u->p, u0->p), f[i]));
    *n = v3_add(*n, v3_scale(v3_sub(u->n, u0->n), f[i]));
  }
  *n = v3_unit(*n);
  if (v3_maxabs(*n) == 0) { *n = u0->n; return; }  /* opposite normals: flat */
  for (i = 0; i < k; i++) {
    const tess_vert *u = &V[v[o[i]]];
    fx c = v3_dot(*n, u->n);
    /* only normals within 90 degrees of n: 1 + c >= 1 */
    if (c > 0)
      h = fx_add(h, fx_mul(f[i], fx_div(v3_dot(v3_sub(u->p, *p), v3_add(*n, u->n)),
                                        FX_ONE + c)));
  }
  *p = v3_add(*p, v3_scale(*n, h));
}

int pch_parts(const tess_vert *V, const seg_opts *o, int a, int b, int cap)
{
  const tess_vert *A = &V[a], *B = &V[b];
  int n;
  if (pch_before(B, A)) { const tess_vert *t = A; A = B; B = t; }
  n = seg_patch_edge(o, A->p, A->n, B->p, B->n);
  return n > cap ? cap : n;
}
