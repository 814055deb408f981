/*
** vis.h -- the camera's visibility pass: for every pixel the depth q of
** the nearest surface (r->zq) and its triangle (r->ztri, -1: none).
*/
#ifndef VIS_H
#define VIS_H

#include "rnd.h"

/* Fills r->zq and r->ztri over r->o.w x r->o.h from r->mesh seen by
** r->cam; counts spans into r->st.  0 on out of memory. */
int vis_pass(rnd_ctx *r);

#endif
