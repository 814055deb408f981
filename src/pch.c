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

/* (Written with vec.c's and fx.c's functions rather than the inline
** ones: ZBEM.COM's one translation unit inlines those at every use.) */
void pch_point(const tess_vert *V, const int *v, const int *w, int L, v3 *p, v3 *n)
{
  int o[3], k = 0, i, j;
  fx f, h = 0;
  const tess_vert *u0, *u;
  for (i = 0; i < 3; i++) if (w[i]) o[k++] = i;
  for (i = 1; i < k; i++)
    for (j = i; j > 0 && pch_before(&V[v[o[j]]], &V[v[o[j - 1]]]); j--) {
      int t = o[j]; o[j] = o[j - 1]; o[j - 1] = t;
    }
  /* the flat point and the interpolated normal: u0 + sum f_i (u_i - u0) */
  u0 = &V[v[o[0]]];
  *p = u0->p;
  *n = u0->n;
  for (i = 1; i < k; i++) {
    u = &V[v[o[i]]];
    f = (fx)((zb_i32)w[o[i]] * FX_ONE / L);
    *p = v3_add(*p, v3_sub(v3_lerp(u0->p, u->p, f), u0->p));
    *n = v3_add(*n, v3_sub(v3_lerp(u0->n, u->n, f), u0->n));
  }
  *n = v3_unit(*n);
  if (v3_maxabs(*n) == 0) *n = u0->n;                /* opposite normals */
  for (i = 0; i < k; i++) {
    v3 d, s;
    fx c;
    u = &V[v[o[i]]];
    d = v3_sub(u->p, *p);
    s = v3_add(*n, u->n);
    c = fx_dot3_exact(n->x, u->n.x, n->y, u->n.y, n->z, u->n.z);
    f = (fx)((zb_i32)w[o[i]] * FX_ONE / L);
    /* only normals within 90 degrees of n: 1 + n.n_k >= 1 */
    if (c > 0)
      h = fx_add(h, fx_muldiv_exact(f, fx_dot3_exact(d.x, s.x, d.y, s.y, d.z, s.z), FX_ONE + c));
  }
  *p = v3_lerp(*p, v3_add(*p, *n), h);
}

int pch_parts(const tess_vert *V, const seg_opts *o, int a, int b, int cap)
{
  const tess_vert *A = &V[a], *B = &V[b];
  int n;
  if (pch_before(B, A)) { const tess_vert *t = A; A = B; B = t; }
  n = seg_patch_edge(o, A->p, A->n, B->p, B->n);
  return n > cap ? cap : n;
}
