/*
** pal.h -- from linear radiance to an 8-bit palettized image (pal_*).
**
** Display: shown = curve(exposure * radiance), curve = the sRGB transfer
** function, clipped at 1.  Two palettes:
**   PAL_RAMPS   fixed palette of per-material shade ramps, looked up
**               through a light table (Doom/Quake colormap style; fast).
**   PAL_MEDIAN  palette fitted to the image by median cut (Heckbert 1982),
**               optionally with 4x4 ordered (Bayer) dithering.
** Palette entries are 6-bit VGA DAC values (0..63).
*/
#ifndef PAL_H
#define PAL_H

#include "fx.h"

enum { PAL_RAMPS = 0, PAL_MEDIAN = 1 };

/* PAL_RAMPS: entry 0 is the background; ramps = min(materials used,
** PAL_MAX_RAMPS), each of min(255 / ramps, PAL_RAMP_MAX) levels; ramp r
** starts at entry 1 + r * levels and belongs to the r-th (in index order)
** of the most used materials; other materials share the ramp of the
** nearest base colour. */
#define PAL_MAX_RAMPS 15
#define PAL_RAMP_MAX  64

typedef struct pal_image {
  int w, h;
  unsigned char *idx;             /* w*h palette indices, row 0 at top   */
  unsigned char dac[256][3];      /* 6-bit DAC values                    */
  int ncolors;                    /* entries in use                       */
} pal_image;

/* Input of pal_make: the final pass's linear radiance and what it shows. */
typedef struct pal_input {
  int w, h;
  const fx *rgb;                  /* w*h*3 radiance, internal units      */
  const short *mat;               /* w*h material index, -1: background  */
  const fx (*matcol)[3];          /* nmats base colours (albedo), [0,1]  */
  int nmats;
  fx bgcol[3];                    /* background radiance, internal units */
  fx exposure;                    /* 16.16 multiplier                    */
  int rad_log2;                   /* real radiance = internal*2^rad_log2 */
} pal_input;

/* Fills out (allocates out->idx with plat_alloc); 0 on out of memory. */
int pal_make(const pal_input *in, int mode, int dither, pal_image *out);
void pal_free(pal_image *img);
/* curve(v) for a displayed linear value v in 16.16 ([0,1], clipped):
** 0..255. */
int pal_curve8(fx v);
/* Linear display value (16.16) of an 8-bit displayed value: the inverse. */
fx pal_uncurve8(int c);
/* Grey image of any buffer (shadow face, ZEM face): values 0..255 in idx,
** grey DAC palette. */
void pal_grey(pal_image *img);

#endif
