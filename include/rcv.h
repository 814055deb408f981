/*
** rcv.h -- reflected light at the eye's resolution (rcv_*), issue 14
** item 4.
**
** The environment maps hold reflected light per map texel; where a texel
** is coarser than the pixels it lights, a lookup blurs a sharp caustic
** edge over a texel or two.  With quality recv=screen the light pass also
** deposits every sample into the pixels the eye sees: the beam's
** footprint ellipse on the receiver plane (lp.c, the same one the map
** splat is made from) projected into the image, grown 1.75 times and
** widened by 3/4 of a pixel, weights (1 - x^T C^-1 x)^3 over the pixel
** centres whose visible point (the eye's z-buffer) is on the receiver's
** surface and plane, normalised to sum 1 (rcv.c says why this kernel).
** Pixels off the picture or where something nearer hides the receiver
** keep their weight (that light is there, unseen); those past the
** receiver's edge do not: the flux is kept on the rest, as the maps'
** splat keeps it.  The kernel is wider than the beam, so that the sum
** of neighbouring samples' kernels is smooth; at the edge of the lit
** footprint (a mirror's rim, a shadow on the mirror, a fold) it spills
** past the light's true edge, where zref's pixel centres see none (the
** ring around dish.nff's disc: 1% of direct-region error).  So each
** splat also marks the pixel centres inside its gate, the beam's own
** ellipse at 3/4 of its radius (rcv.c, RCV_GATE: it holds the sample's
** square of the lit mirror, and the gates of neighbouring samples leave
** no gap), as covered; a pixel no gate covers, next to one that a gate
** covers, takes no reflected light (its spill is dropped); one with no
** covered pixel round it keeps its light (a focus or a focal line under
** a pixel: no pixel centre lies in its footprints, and it has no edge to
** spill past).  Each pixel sums flux in the
** maps' nominal units (zem.h: flux over the solid angle (2/n0)^2 of a
** texel of a face of n0), and the shading turns it into irradiance with
** the pixel's own area, as zem_finalize does for an entry:
**   E = F (2 f / n0)^2 |m.d| / zeta^2
** (f the camera's focal length in pixels, d the pixel's ray with forward
** component 1, zeta its depth, m the unit normal of the triangle seen).
** The shading reads it for every directly seen pixel instead of the map
** lookup; mirror pixels still gather from the maps.
**
** Storage: tiles of RCV_T x RCV_T pixels, made when a deposit first lands
** in one (one channel when every light is grey), and a covered bit for
** every pixel.  Out of memory for a
** tile: the buffer is dropped and the shading uses the maps (rcv_on 0).
*/
#ifndef RCV_H
#define RCV_H

#include "tess.h"
#include "rast.h"

#define RCV_T_LOG2 4
#define RCV_T (1 << RCV_T_LOG2)
/* The covered bits (a bit a pixel, rcv.c) of w x h pixels, bytes */
#define RCV_COV_BYTES(w, h) (((unsigned long)(w) * (unsigned long)(h) + 7) / 8)

typedef struct rcv_buf {
  const tess_mesh *m;
  const rast_view *cam;
  const zb_i32 *zq;          /* the eye's depths and triangles (rnd_ctx) */
  const int *ztri;
  const v3 *col, *row;       /* pixel-centre rays (rnd.c centres)        */
  int w, h, tw, th;          /* pixels; tiles across and down            */
  int nch;                   /* channels stored: 1 (grey lights) or 3    */
  int n0;                    /* the nominal face size of the flux        */
  fx k;                      /* 2 f / n0                                 */
  fx tlim;                   /* a hit with |x / z| beyond is off the picture */
  fx elim;                   /* an extent at depth 1 clamped (rcv.c)     */
  fx gk;                     /* the gate's semi-axes over the kernel's (rcv.c) */
  fx **tile;                 /* tw * th, NULL: none deposited there      */
  unsigned char *cov;        /* pixel o's covered bit: bit o & 7 of cov[o >> 3] */
  v3 cmh;                    /* the receiver normal of the dot products: */
  fx *mcol, *mrow;           /* cmh . col[i], cmh . row[j], kept where   */
  zb_u32 *gcol, *grow, gen;  /* gcol[i] (grow[j]) is gen (rcv.c)         */
  fx *ww;                    /* a splat's weights and pixels (rcv.c)     */
  fx **at;
  int oom;                   /* a tile could not be made: buffer dropped */
  unsigned long splats, pixels, missed;  /* statistics                  */
} rcv_buf;

/* A buffer over the eye's w x h pixels; NULL on out of memory. */
rcv_buf *rcv_new(const tess_mesh *m, const rast_view *cam, const zb_i32 *zq,
                 const int *ztri, const v3 *col, const v3 *row, int w, int h,
                 int grey, int n0);
void rcv_free(rcv_buf *b);
/* Is the buffer in use (made and not dropped)? */
int rcv_on(const rcv_buf *b);
/* A sample's flux val[] (nominal units of a map of face size n) reaching
** triangle tri at H (unit normal mh), its footprint's conjugate semi-axes
** pe[2] on the receiver plane (world). */
void rcv_splat(rcv_buf *b, int tri, v3 H, v3 mh, const v3 *pe, int n,
               const fx *val);
/* Can a pixel of [x0, xe) x [y0, ye) hold light (a tile under it made)? */
int rcv_block(const rcv_buf *b, int x0, int xe, int y0, int ye);
/* Adds pixel (x, y)'s reflected irradiance to E[3]. */
void rcv_irr(const rcv_buf *b, int x, int y, fx *E);

#endif
