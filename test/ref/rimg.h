/*
** rimg.h -- float RGB image files for the reference, the light tracer and
** the harness (test/bench only).  Pixels: w*h*3 floats, row 0 at the top.
**   PFM  little-endian colour PFM (scale -1.0), rows bottom to top.
**   EXR  32-bit float R,G,B scan lines, ZIP (needs OpenEXR: HAVE_EXR).
**   PPM  binary P6 preview: sRGB transfer of exposure*radiance, clipped.
** Kind by extension.  Functions return 1 on success, 0 and a message in err.
*/
#ifndef RIMG_H
#define RIMG_H

int rimg_write(const char *path, int w, int h, const float *rgb, double exposure,
               char *err, int n);
int rimg_read(const char *path, int *w, int *h, float **rgb, char *err, int n);
int rimg_write_pfm(const char *path, int w, int h, const float *rgb, char *err, int n);
int rimg_read_pfm(const char *path, int *w, int *h, float **rgb, char *err, int n);
int rimg_write_ppm(const char *path, int w, int h, const float *rgb, double exposure,
                   char *err, int n);
/* The outputs of zref and ltrace: the image OUT (PFM or EXR by extension),
** with PRE (if not NULL) PRE_direct/_refl/_mask in the same format, and
** with PREV (if not NULL) an sRGB PPM preview at exposure EXPO.  Failures
** are reported on stderr as "PROG: message"; 1 when all were written. */
int rimg_write_set(const char *prog, const char *out, const char *pre,
                   const char *prev, int w, int h, const float *rgb,
                   const float *dir, const float *refl, const float *mask,
                   double expo);
/* OpenEXR (test/harness/hexr.c); without HAVE_EXR they fail with a message. */
int rimg_write_exr(const char *path, int w, int h, const float *rgb, char *err, int n);
int rimg_read_exr(const char *path, int *w, int *h, float **rgb, char *err, int n);
int rimg_have_exr(void);
/* sRGB transfer function on [0,1] (clipped) and its inverse. */
double rimg_srgb(double v);
double rimg_unsrgb(double c);
/* 1 when path ends with ext (case-insensitive, ext without the dot). */
int rimg_ext(const char *path, const char *ext);

#endif
