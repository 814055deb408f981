/*
** hcmp.h -- image comparison for zbem-cmp and its tests (test only).
** Images are w*h*3 float linear radiance, row 0 at the top.
*/
#ifndef HCMP_H
#define HCMP_H

typedef struct {
  double rmse;       /* sqrt(mean (a-b)^2) over the pixels' channels     */
  double rel_l1;     /* sum |a-b| / sum |b| (b = reference)              */
  double max;        /* max |a-b|                                         */
  double psnr;       /* of the displayed sRGB images, peak 1; inf if equal */
  long n;            /* pixels compared                                   */
} hcmp_stats;

/* Reads PFM, EXR (radiance) or PCX, BMP, PPM (8-bit: through the palette
** and the inverse display curve, radiance = srgb^-1(v/255) / exposure;
** pal6: palette bytes hold 6-bit DAC values shifted left by 2, so
** v/255 is replaced by (v>>2)/63).  1 on success, 0 and err. */
int hcmp_read(const char *path, double exposure, int pal6, int *w, int *h,
              float **rgb, char *err, int n);
/* Statistics of a against reference b over the pixels where mask is NULL
** or mask channel ch (0..2; -1: any channel) is non-zero. */
void hcmp_compare(const float *a, const float *b, const float *mask, int ch,
                  int w, int h, double exposure, hcmp_stats *st);
/* False-colour difference: t = |mean(a-b)| / scale clipped to 1; a > b is
** red-yellow (t, t^2/2, 0), a < b blue-cyan (0, t^2/2, t); pixels outside
** the mask are a dim grey of the reference.  scale <= 0: the largest
** difference.  Linear values (write as EXR/PFM, or PPM through sRGB). */
void hcmp_diff(const float *a, const float *b, const float *mask, int ch,
               int w, int h, double scale, double exposure, float *out);

#endif
