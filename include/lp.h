/*
** lp.h -- the light pass (lp_*), doc/DESIGN.txt sections 3 and 4.
**
** While a light's shadow buffer exists, every reflector is scan-converted
** into its faces once more.  Each mirror texel that passes the depth test
** (the mirror is what the light sees there) reflects the light ray, finds
** the reflected ray's hit in the reflector's environment map and deposits
** there the flux the texel carries, ks * I * dw (dw the texel's solid
** angle from the light), spread over the footprint the reflected beam has
** on the receiver: dw d1^2 |A(d)| / cos_r, A(d) = det(Id + d Q_r) from the
** wavefront curvature.  Flux is never divided by A: a caustic (A = 0)
** only makes the footprint small, grazing incidence only makes it large,
** and every deposit is conserved (doc/DESIGN.txt: the flux form).
*/
#ifndef LP_H
#define LP_H

#include "scn.h"
#include "tess.h"
#include "shd.h"
#include "zem.h"

/* Adaptive sampling (quality knob lpadapt, on by default): each face's
** mirror texels are taken in blocks of LP_TOP texels, refined as a
** quadtree down to lpstep texels.  A block is one sample (its centre's
** ray, carrying the solid angle of its lit texels) unless it must split:
** its four quarters' rays meet different receivers or map faces, change
** the sign of the beam's Jacobian (a fold: a caustic), land farther apart
** than their footprints (a jump: a facet edge with curv=off, another
** mirror triangle, a receiver's edge), or a quarter's footprint is wider
** than LP_FOOT map texels; a block that the mirror covers only in part
** (an occlusion edge) goes down to lpstep.  Flux is conserved exactly:
** the solid angle of lpstep x lpstep cells (their lit texels times the
** cell centre's) is summed into whatever block holds them, so the total
** does not depend on how the blocks split.  Off: every lpstep-th texel,
** each standing for lpstep^2 texels, as before. */
#define LP_TOP 16             /* largest block side, texels               */
#define LP_NLEV 7             /* block sides lpstep * 2^k, k < LP_NLEV    */
enum { LP_WHY_EDGE, LP_WHY_RECV, LP_WHY_FOLD, LP_WHY_JUMP, LP_WHY_MIRROR,
       LP_WHY_FOOT, LP_NWHY };

typedef struct lp_stats {
  unsigned long lev[LP_NLEV];    /* samples deposited, by side lpstep 2^k */
  unsigned long why[LP_NWHY];    /* blocks split, by reason (LP_WHY_*)    */
  unsigned long evals, wasted;   /* samples traced; of them, not used     */
  unsigned long cells;           /* lit lpstep x lpstep cells             */
} lp_stats;

void lp_stats_zero(lp_stats *st);

/* Returns 0 on out of memory.  step: the finest block side (adapt) or
** the uniform step: every step-th shadow texel in x and y, each standing
** for step^2 texels (quality knob lpstep).  st: counts added (or NULL). */
int lp_run(const scn_scene *s, const tess_mesh *m, const scn_light *L,
           shd_cube *sc, zem_map *maps, int curv, int step, int adapt,
           lp_stats *st);
/* The same for reflectors r0..r1 - 1 only (a batch of maps, mem.h): a
** map's deposits are those lp_run gives it (the faces and reflectors in
** the same order; nothing of one reflector's sampling depends on
** another's). */
int lp_run_set(const scn_scene *s, const tess_mesh *m, const scn_light *L,
               shd_cube *sc, zem_map *maps, int curv, int step, int adapt,
               lp_stats *st, int r0, int r1);

#endif
