/*
** cube.c -- a mesh scan-converted into a cube face or the camera (cube.h).
*/
#include "cube.h"
#include "plat.h"

zb_u32 *cube_oc(const rast_view face[6], const tess_mesh *m)
{
  zb_u32 *oc = (zb_u32 *)plat_alloc((unsigned long)(m->nverts + 1) * sizeof(zb_u32));
  int i;
  if (!oc) return 0;
  for (i = 0; i < m->nverts; i++) oc[i] = rast_cube_oc(face, m->verts[i].p);
  return oc;
}

unsigned long cube_scan(rast_view *v, const zb_u32 *oc, int f,
                        const tess_mesh *m, int cull, cube_take_fn take,
                        rast_span_fn fn, void *ctx, const int *stop)
{
  unsigned long n = 0;
  int i;
  for (i = 0; i < m->ntris && !(stop && *stop); i++) {
    const tess_tri *t = &m->tris[i];
    if (take && !take(ctx, t)) continue;
    if (oc && RAST_OC_OUT(oc[t->v[0]], oc[t->v[1]], oc[t->v[2]], f))
      continue;                       /* rast_tri would reject it */
    rast_tri(v, m->verts[t->v[0]].p, m->verts[t->v[1]].p, m->verts[t->v[2]].p,
             t->n, t->d, cull && (t->flags & TT_CULL) != 0, fn, i, ctx);
    n++;
  }
  return n;
}
