/*
** hexr.c -- EXR files through the OpenEXR 3 core C API (openexr.h): float
** R,G,B scan-line images, ZIP compressed (rimg_*_exr of ../ref/rimg.h).
** Built with -DHAVE_EXR when pkg-config finds OpenEXR; otherwise the
** functions fail with a message saying so.
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "../ref/rimg.h"

#ifdef HAVE_EXR
#include <openexr.h>

int rimg_have_exr(void) { return 1; }

static int fail(char *err, int n, const char *path, const char *what, exr_result_t r) {
  snprintf(err, n, "%s: %s (%s)", path, what, exr_get_default_error_message(r));
  return 0;
}

int rimg_write_exr(const char *path, int w, int h, const float *rgb, char *err, int n) {
  exr_context_t f;
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  exr_encode_pipeline_t enc = EXR_ENCODE_PIPELINE_INITIALIZER;
  exr_result_t r;
  int part, spc, y, c, first = 1;
  static const char *names[3] = {"B", "G", "R"};   /* alphabetical */
  r = exr_start_write(&f, path, EXR_WRITE_FILE_DIRECTLY, &init);
  if (r != EXR_ERR_SUCCESS) return fail(err, n, path, "cannot write", r);
  r = exr_add_part(f, "rgb", EXR_STORAGE_SCANLINE, &part);
  if (!r) r = exr_initialize_required_attr_simple(f, part, w, h, EXR_COMPRESSION_ZIP);
  for (c = 0; c < 3 && !r; c++)
    r = exr_add_channel(f, part, names[c], EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1);
  if (!r) r = exr_write_header(f);
  if (!r) r = exr_get_scanlines_per_chunk(f, part, &spc);
  for (y = 0; y < h && !r; y += spc) {
    exr_chunk_info_t ci;
    r = exr_write_scanline_chunk_info(f, part, y, &ci);
    if (r) break;
    r = first ? exr_encoding_initialize(f, part, &ci, &enc) : exr_encoding_update(f, part, &ci, &enc);
    if (r) break;
    for (c = 0; c < enc.channel_count; c++) {
      const char *nm = enc.channels[c].channel_name;
      int off = nm[0] == 'R' ? 0 : nm[0] == 'G' ? 1 : 2;
      enc.channels[c].encode_from_ptr = (const uint8_t *)(rgb + (size_t)y * w * 3 + off);
      enc.channels[c].user_pixel_stride = 3 * sizeof(float);
      enc.channels[c].user_line_stride = w * 3 * sizeof(float);
      enc.channels[c].user_data_type = EXR_PIXEL_FLOAT;
      enc.channels[c].user_bytes_per_element = 4;
    }
    if (first) { r = exr_encoding_choose_default_routines(f, part, &enc); if (r) break; }
    first = 0;
    r = exr_encoding_run(f, part, &enc);
  }
  if (!first) exr_encoding_destroy(f, &enc);
  if (r) { exr_finish(&f); return fail(err, n, path, "write failed", r); }
  r = exr_finish(&f);
  if (r) return fail(err, n, path, "write failed", r);
  return 1;
}

int rimg_read_exr(const char *path, int *w, int *h, float **rgb, char *err, int n) {
  exr_context_t f;
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  exr_decode_pipeline_t dec = EXR_DECODE_PIPELINE_INITIALIZER;
  exr_attr_box2i_t dw;
  exr_storage_t st;
  exr_result_t r;
  int spc, y, c, first = 1, ww, hh;
  float *im;
  r = exr_start_read(&f, path, &init);
  if (r) return fail(err, n, path, "cannot read", r);
  r = exr_get_storage(f, 0, &st);
  if (!r && st != EXR_STORAGE_SCANLINE) { exr_finish(&f); snprintf(err, n, "%s: only scan-line EXR is read", path); return 0; }
  if (!r) r = exr_get_data_window(f, 0, &dw);
  if (!r) r = exr_get_scanlines_per_chunk(f, 0, &spc);
  if (r) { exr_finish(&f); return fail(err, n, path, "bad header", r); }
  ww = dw.max.x - dw.min.x + 1; hh = dw.max.y - dw.min.y + 1;
  im = calloc((size_t)ww * hh * 3, sizeof(float));
  for (y = dw.min.y; y <= dw.max.y && !r; y += spc) {
    exr_chunk_info_t ci;
    int y0;
    r = exr_read_scanline_chunk_info(f, 0, y, &ci);
    if (r) break;
    r = first ? exr_decoding_initialize(f, 0, &ci, &dec) : exr_decoding_update(f, 0, &ci, &dec);
    if (r) break;
    y0 = ci.start_y - dw.min.y;
    for (c = 0; c < dec.channel_count; c++) {
      const char *nm = dec.channels[c].channel_name;
      int off = !strcmp(nm, "R") ? 0 : !strcmp(nm, "G") ? 1 : !strcmp(nm, "B") ? 2 :
                !strcmp(nm, "Y") ? 0 : -1;
      if (off < 0) { dec.channels[c].decode_to_ptr = NULL; continue; }
      dec.channels[c].decode_to_ptr = (uint8_t *)(im + (size_t)y0 * ww * 3 + off);
      dec.channels[c].user_pixel_stride = 3 * sizeof(float);
      dec.channels[c].user_line_stride = ww * 3 * sizeof(float);
      dec.channels[c].user_data_type = EXR_PIXEL_FLOAT;
      dec.channels[c].user_bytes_per_element = 4;
    }
    if (first) { r = exr_decoding_choose_default_routines(f, 0, &dec); if (r) break; }
    first = 0;
    r = exr_decoding_run(f, 0, &dec);
  }
  if (!first) exr_decoding_destroy(f, &dec);
  exr_finish(&f);
  if (r) { free(im); return fail(err, n, path, "read failed", r); }
  *w = ww; *h = hh; *rgb = im;
  return 1;
}
#else
int rimg_have_exr(void) { return 0; }
int rimg_write_exr(const char *path, int w, int h, const float *rgb, char *err, int n) {
  (void)w; (void)h; (void)rgb;
  snprintf(err, n, "%s: built without OpenEXR (pkg-config OpenEXR not found)", path);
  return 0;
}
int rimg_read_exr(const char *path, int *w, int *h, float **rgb, char *err, int n) {
  (void)w; (void)h; (void)rgb;
  snprintf(err, n, "%s: built without OpenEXR (pkg-config OpenEXR not found)", path);
  return 0;
}
#endif
