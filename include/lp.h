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

/* Returns 0 on out of memory.  step: the pass samples every step-th
** shadow texel in x and y, each standing for step^2 texels (quality knob
** lpstep). */
int lp_run(const scn_scene *s, const tess_mesh *m, const scn_light *L,
           shd_cube *sc, zem_map *maps, int curv, int step);

#endif
