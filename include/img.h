/*
** img.h -- image files (img_*), each written byte by byte (no struct is
** ever fwritten, so byte order is explicit), as pending outputs of the
** platform layer (plat_create): the caller's plat_commit puts them in
** place, all at the end, only if every one was written whole; an existing
** file is never destroyed by a failed run.
**   PCX  ZSoft version 5, 8 bits, RLE, 256-colour palette at the end.
**   BMP  8-bit uncompressed, bottom-up rows, 256-entry palette.
**   PPM  binary P6 of the palettized colours.
**   PNG  8-bit palettized (colour type 3), 256-entry PLTE, one IDAT of
**        stored (uncompressed) deflate blocks: CRC-32 and Adler-32 kept.
**   PFM  little-endian colour PFM (scale -1.0), rows bottom to top, linear
**        radiance; the floats are built with integer code (no FPU).
** Each function returns 1 on success, 0 on failure with a message in err.
*/
#ifndef IMG_H
#define IMG_H

#include "pal.h"

enum { IMG_PCX, IMG_BMP, IMG_PPM, IMG_PFM, IMG_PNG, IMG_UNKNOWN };

int img_kind(const char *path);          /* by extension, case-insensitive */
int img_write_pal(const char *path, int kind, const pal_image *im,
                  char *err, int n);     /* PCX, BMP, PPM or PNG */
/* rgb: w*h*3 internal radiance; real = rgb / 65536 * 2^rad_log2. */
int img_write_pfm(const char *path, int w, int h, const fx *rgb,
                  int rad_log2, char *err, int n);
/* IEEE single bits of v * 2^e / 65536 (v a 16.16), round to nearest even. */
zb_u32 img_float_bits(zb_i32 v, int e);

#endif
