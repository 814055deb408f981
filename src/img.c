/*
** img.c -- image files (see img.h).  Every byte is put one at a time into
** a small buffer (little-endian fields written low byte first), so the
** files do not depend on the host's byte order or struct layout.
**
** PNG: the zlib stream holds stored (uncompressed) deflate blocks, so no
** compressor is needed: CRC-32 (a 16-entry nibble table) and Adler-32 are
** kept as the bytes go out.
**
** Safe replacement: each file is a pending output of the platform layer
** (plat_create: a new file under a unique temporary name in the target's
** folder); it is put in place by the caller's plat_commit, with the other
** outputs of the run, only when all were written whole.
*/
#include "img.h"
#include "plat.h"
#include "fmt.h"

#define IMG_BUF 512

typedef struct img_out {
  plat_file *f;                 /* the pending file (plat_create)      */
  int ok;                       /* 0 once any write failed             */
  int n;                        /* bytes waiting in buf                */
  unsigned char buf[IMG_BUF];
} img_out;

static void out_flush(img_out *o)
{
  if (o->n > 0 && o->ok && plat_write(o->f, o->buf, o->n) != o->n) o->ok = 0;
  o->n = 0;
}

static void out_byte(img_out *o, unsigned v)
{
  if (o->n == IMG_BUF) out_flush(o);
  o->buf[o->n++] = (unsigned char)(v & 0xFFU);
}

static void out_u16(img_out *o, unsigned long v)
{
  out_byte(o, (unsigned)(v & 0xFFU));
  out_byte(o, (unsigned)((v >> 8) & 0xFFU));
}

static void out_u32(img_out *o, unsigned long v)
{
  out_u16(o, v & 0xFFFFUL);
  out_u16(o, (v >> 16) & 0xFFFFUL);
}

static void out_str(img_out *o, const char *s)
{
  while (*s) out_byte(o, (unsigned char)*s++);
}

static void out_zeros(img_out *o, int n)
{
  while (n-- > 0) out_byte(o, 0);
}

/* 6-bit DAC value to 8 bits, the top bits repeated (63 -> 255). */
static unsigned dac8(unsigned char d)
{
  unsigned v = d & 63U;
  return (v << 2) | (v >> 4);
}

static void set_err(char *err, int n, const char *what, const char *path)
{
  if (err && n > 0) fmt_str(err, n, "%s: %s", path, what);
}

static int lower(int c)
{
  return c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c;
}

/* Start of the extension (after the last '.' of the last path
** component), or NULL. */
static const char *ext_of(const char *path)
{
  const char *p, *dot = 0;
  for (p = path; *p; p++) {
    if (*p == '/' || *p == '\\' || *p == ':') dot = 0;
    else if (*p == '.') dot = p + 1;
  }
  return dot;
}

int img_kind(const char *path)
{
  static const char *const names[5] = { "pcx", "bmp", "ppm", "pfm", "png" };
  const char *e = path ? ext_of(path) : 0;
  int k, i;
  if (!e) return IMG_UNKNOWN;
  for (k = 0; k < 5; k++) {
    for (i = 0; i < 3 && lower((unsigned char)e[i]) == names[k][i]; i++) {}
    if (i == 3 && e[3] == 0) return k;
  }
  return IMG_UNKNOWN;
}

/* Creates path's pending file; 0 with a message on failure. */
static int out_begin(img_out *o, const char *path, char *err, int n)
{
  o->ok = 1;
  o->n = 0;
  o->f = plat_create(path);
  if (!o->f) {
    set_err(err, n, "cannot create a new file in its folder", path);
    return 0;
  }
  return 1;
}

/* Flushes and closes; 0 with a message when a write failed (the file
** stays pending, marked failed: plat_commit will not use it). */
static int out_end(img_out *o, const char *path, char *err, int n)
{
  int ok;
  out_flush(o);
  ok = o->ok;
  if (!plat_close(o->f)) ok = 0;
  if (!ok) set_err(err, n, "write failed", path);
  return ok;
}

/* PCX body: ZSoft version 5 header, RLE lines (runs of at most 63, never
** across a line; bytes per line even, padded with 0), then 0x0C and the
** 256-colour palette in 8-bit values. */
static void pcx_body(img_out *o, const pal_image *im)
{
  unsigned long bpl = (unsigned long)im->w + ((unsigned long)im->w & 1UL);
  unsigned long x, run;
  const unsigned char *row;
  int y, i;
  unsigned v;
  out_byte(o, 0x0A);                    /* ZSoft                 */
  out_byte(o, 5);                       /* version 3.0+          */
  out_byte(o, 1);                       /* RLE                   */
  out_byte(o, 8);                       /* bits per pixel        */
  out_u16(o, 0); out_u16(o, 0);         /* xmin, ymin            */
  out_u16(o, (unsigned long)im->w - 1); out_u16(o, (unsigned long)im->h - 1);
  out_u16(o, 72); out_u16(o, 72);       /* dpi                   */
  out_zeros(o, 48);                     /* 16-colour palette     */
  out_byte(o, 0);                       /* reserved              */
  out_byte(o, 1);                       /* planes                */
  out_u16(o, bpl);
  out_u16(o, 1);                        /* colour palette        */
  out_u16(o, 0); out_u16(o, 0);         /* screen size           */
  out_zeros(o, 54);
  for (y = 0; y < im->h; y++) {
    row = im->idx + (unsigned long)y * (unsigned long)im->w;
    for (x = 0; x < bpl; x += run) {
      v = x < (unsigned long)im->w ? row[x] : 0;
      for (run = 1; run < 63 && x + run < bpl &&
           (x + run < (unsigned long)im->w ? row[x + run] : 0U) == v; run++) {}
      if (run > 1 || v >= 0xC0) out_byte(o, 0xC0U | (unsigned)run);
      out_byte(o, v);
    }
  }
  out_byte(o, 0x0C);
  for (i = 0; i < 256; i++) {
    out_byte(o, dac8(im->dac[i][0]));
    out_byte(o, dac8(im->dac[i][1]));
    out_byte(o, dac8(im->dac[i][2]));
  }
}

/* BMP body: BITMAPFILEHEADER + BITMAPINFOHEADER (8 bits, BI_RGB),
** 256 BGRX entries, rows bottom-up padded to 4 bytes. */
static void bmp_body(img_out *o, const pal_image *im)
{
  unsigned long row = ((unsigned long)im->w + 3UL) & ~3UL;
  unsigned long data = row * (unsigned long)im->h, x;
  const unsigned char *r;
  int y, i;
  out_byte(o, 'B'); out_byte(o, 'M');
  out_u32(o, 14UL + 40UL + 1024UL + data);
  out_u32(o, 0);                        /* reserved              */
  out_u32(o, 14UL + 40UL + 1024UL);     /* offset of the pixels  */
  out_u32(o, 40);
  out_u32(o, (unsigned long)im->w);
  out_u32(o, (unsigned long)im->h);     /* > 0: bottom-up        */
  out_u16(o, 1);                        /* planes                */
  out_u16(o, 8);                        /* bits per pixel        */
  out_u32(o, 0);                        /* BI_RGB                */
  out_u32(o, data);
  out_u32(o, 2835); out_u32(o, 2835);   /* 72 dpi in pixels/m    */
  out_u32(o, 256); out_u32(o, 0);       /* colours used, important */
  for (i = 0; i < 256; i++) {
    out_byte(o, dac8(im->dac[i][2]));
    out_byte(o, dac8(im->dac[i][1]));
    out_byte(o, dac8(im->dac[i][0]));
    out_byte(o, 0);
  }
  for (y = im->h - 1; y >= 0; y--) {
    r = im->idx + (unsigned long)y * (unsigned long)im->w;
    for (x = 0; x < row; x++) out_byte(o, x < (unsigned long)im->w ? r[x] : 0U);
  }
}

/* PPM body: binary P6, maxval 255, the palette colours of the pixels. */
static void ppm_body(img_out *o, const pal_image *im)
{
  char hdr[40];
  unsigned long i, np = (unsigned long)im->w * (unsigned long)im->h;
  fmt_str(hdr, (int)sizeof hdr, "P6\n%d %d\n255\n", im->w, im->h);
  out_str(o, hdr);
  for (i = 0; i < np; i++) {
    const unsigned char *d = im->dac[im->idx[i]];
    out_byte(o, dac8(d[0]));
    out_byte(o, dac8(d[1]));
    out_byte(o, dac8(d[2]));
  }
}

/* ---- PNG: 8-bit palettized, zlib stream of stored deflate blocks ---- */

#define PNG_BLOCK 65535UL               /* most bytes in a stored block */

typedef struct png_out {
  img_out *o;
  zb_u32 crc;                           /* CRC-32 of the chunk so far   */
  zb_u32 s1, s2;                        /* Adler-32 of the zlib data    */
} png_out;

/* CRC-32 (polynomial 0xEDB88320, reflected), four bits at a time. */
static zb_u32 crc_byte(zb_u32 c, unsigned v)
{
  static const zb_u32 t[16] = {
    0x00000000UL, 0x1DB71064UL, 0x3B6E20C8UL, 0x26D930ACUL,
    0x76DC4190UL, 0x6B6B51F4UL, 0x4DB26158UL, 0x5005713CUL,
    0xEDB88320UL, 0xF00F9344UL, 0xD6D6A3E8UL, 0xCB61B38CUL,
    0x9B64C2B0UL, 0x86D3D2D4UL, 0xA00AE278UL, 0xBDBDF21CUL
  };
  c ^= (zb_u32)(v & 0xFFU);
  c = (c >> 4) ^ t[c & 15U];
  c = (c >> 4) ^ t[c & 15U];
  return c & 0xFFFFFFFFUL;
}

/* A byte of a chunk's type or data: into the file and the CRC. */
static void png_byte(png_out *p, unsigned v)
{
  out_byte(p->o, v);
  p->crc = crc_byte(p->crc, v);
}

static void png_be32(png_out *p, zb_u32 v)
{
  int s;
  for (s = 24; s >= 0; s -= 8) png_byte(p, (unsigned)((v >> s) & 0xFFU));
}

/* A byte of the zlib data (inside a stored block): Adler-32 too. */
static void png_zbyte(png_out *p, unsigned v)
{
  png_byte(p, v);
  p->s1 += v & 0xFFU;
  if (p->s1 >= 65521UL) p->s1 -= 65521UL;
  p->s2 += p->s1;
  if (p->s2 >= 65521UL) p->s2 -= 65521UL;
}

/* A chunk's length and type; its CRC starts over the type. */
static void png_chunk(png_out *p, zb_u32 len, const char *type)
{
  int i, s;
  for (s = 24; s >= 0; s -= 8) out_byte(p->o, (unsigned)((len >> s) & 0xFFU));
  p->crc = 0xFFFFFFFFUL;
  for (i = 0; i < 4; i++) png_byte(p, (unsigned char)type[i]);
}

static void png_end_chunk(png_out *p)
{
  zb_u32 c = p->crc ^ 0xFFFFFFFFUL;
  int s;
  for (s = 24; s >= 0; s -= 8) out_byte(p->o, (unsigned)((c >> s) & 0xFFU));
}

/* IDAT: zlib header (deflate, 32K window, no dictionary, check bits),
** the rows (filter byte 0, then w indices) cut into stored blocks of at
** most 65535 bytes, Adler-32 big-endian. */
static void png_idat(png_out *p, const pal_image *im)
{
  zb_u32 w = (zb_u32)im->w, raw = ((zb_u32)im->w + 1UL) * (zb_u32)im->h;
  zb_u32 nblk = (raw + PNG_BLOCK - 1UL) / PNG_BLOCK, left = 0, done = 0, x;
  const unsigned char *row;
  int y;
  png_chunk(p, 2UL + raw + 5UL * nblk + 4UL, "IDAT");
  png_byte(p, 0x78); png_byte(p, 0x01);
  p->s1 = 1; p->s2 = 0;
  for (y = 0; y < im->h; y++) {
    row = im->idx + (zb_u32)y * w;
    for (x = 0; x <= w; x++, done++, left--) {
      if (left == 0) {                  /* a stored block's header */
        zb_u32 len = raw - done < PNG_BLOCK ? raw - done : PNG_BLOCK;
        png_byte(p, done + len == raw ? 1U : 0U);     /* BFINAL, stored */
        png_byte(p, (unsigned)(len & 0xFFU));
        png_byte(p, (unsigned)(len >> 8));
        png_byte(p, (unsigned)(~len & 0xFFU));
        png_byte(p, (unsigned)((~len >> 8) & 0xFFU));
        left = len;
      }
      png_zbyte(p, x == 0 ? 0U : row[x - 1UL]);   /* filter 0: none */
    }
  }
  png_be32(p, (p->s2 << 16) | p->s1);
  png_end_chunk(p);
}

/* PNG body: signature, IHDR (8 bits, colour type 3: palette), PLTE of
** 256 colours, IDAT, IEND. */
static void png_body(img_out *o, const pal_image *im)
{
  static const unsigned char sig[8] = { 137, 80, 78, 71, 13, 10, 26, 10 };
  png_out p;
  int i;
  p.o = o;
  for (i = 0; i < 8; i++) out_byte(o, sig[i]);
  png_chunk(&p, 13, "IHDR");
  png_be32(&p, (zb_u32)im->w);
  png_be32(&p, (zb_u32)im->h);
  png_byte(&p, 8); png_byte(&p, 3);     /* bit depth, palette        */
  png_byte(&p, 0); png_byte(&p, 0); png_byte(&p, 0);  /* deflate, no
                                        ** filter choice, not interlaced */
  png_end_chunk(&p);
  png_chunk(&p, 768, "PLTE");
  for (i = 0; i < 256; i++) {
    png_byte(&p, dac8(im->dac[i][0]));
    png_byte(&p, dac8(im->dac[i][1]));
    png_byte(&p, dac8(im->dac[i][2]));
  }
  png_end_chunk(&p);
  png_idat(&p, im);
  png_chunk(&p, 0, "IEND");
  png_end_chunk(&p);
}

int img_write_pal(const char *path, int kind, const pal_image *im,
                  char *err, int n)
{
  img_out o;
  if (!im || !im->idx || im->w <= 0 || im->h <= 0 || im->w > 32767 ||
      im->h > 32767) {
    set_err(err, n, "no image to write", path ? path : "?");
    return 0;
  }
  if (!path || (kind != IMG_PCX && kind != IMG_BMP && kind != IMG_PPM &&
                kind != IMG_PNG)) {
    set_err(err, n, "not a palettized image format", path ? path : "?");
    return 0;
  }
  if (!out_begin(&o, path, err, n)) return 0;
  if (kind == IMG_PCX) pcx_body(&o, im);
  else if (kind == IMG_BMP) bmp_body(&o, im);
  else if (kind == IMG_PNG) png_body(&o, im);
  else ppm_body(&o, im);
  return out_end(&o, path, err, n);
}

/* IEEE 754 single of v * 2^e / 65536, round to nearest even, built from
** integers: |v| is normalised to 24 significant bits; values past the
** largest float give FLT_MAX (a PFM with infinities helps nobody), values
** below the smallest normal are rounded at the fixed denormal step 2^-149
** (possibly up to the smallest normal, or down to zero). */
zb_u32 img_float_bits(zb_i32 v, int e)
{
  zb_u32 m, sign, r, half, rest;
  int p, ex, k;
  if (v == 0) return 0;
  sign = v < 0 ? 0x80000000UL : 0;
  m = v < 0 ? (zb_u32)0 - (zb_u32)v : (zb_u32)v;
  m &= 0xFFFFFFFFUL;
  if (e > 400) return sign | 0x7F7FFFFFUL;
  if (e < -400) return sign;
  for (p = 31; !((m >> p) & 1U); p--) {}    /* top bit: 2^p <= m */
  ex = p + e - 16 + 127;                    /* biased exponent   */
  if (ex >= 1) {
    if (p > 23) {                           /* round off p-23 bits */
      k = p - 23;
      half = (zb_u32)1 << (k - 1);
      rest = m & (((zb_u32)1 << k) - 1);
      r = m >> k;
      if (rest > half || (rest == half && (r & 1U))) r++;
      if (r >> 24) { r >>= 1; ex++; }       /* carried to 2^24   */
    } else {
      r = m << (23 - p);
    }
    if (ex >= 255) return sign | 0x7F7FFFFFUL;
    return sign | ((zb_u32)ex << 23) | (r & 0x7FFFFFUL);
  }
  /* Denormal: the result is round(m * 2^(e-16+149)) units of 2^-149. */
  k = -(e + 133);                           /* right shift       */
  if (k <= 0) return sign | (m << -k);      /* here m << -k < 2^23 */
  if (k >= 32) return sign;     /* m <= 2^31: at most half a unit, tie to 0 */
  half = (zb_u32)1 << (k - 1);
  rest = m & (((zb_u32)1 << k) - 1);
  r = m >> k;
  if (rest > half || (rest == half && (r & 1U))) r++;
  return sign | r;                          /* 2^23: smallest normal */
}

int img_write_pfm(const char *path, int w, int h, const fx *rgb,
                  int rad_log2, char *err, int n)
{
  img_out o;
  char hdr[40];
  unsigned long i, x;
  zb_u32 b;
  int y, c;
  if (!rgb || w <= 0 || h <= 0 || w > 32767 || h > 32767 || !path) {
    set_err(err, n, "no image to write", path ? path : "?");
    return 0;
  }
  if (!out_begin(&o, path, err, n)) return 0;
  fmt_str(hdr, (int)sizeof hdr, "PF\n%d %d\n-1.0\n", w, h);
  out_str(&o, hdr);
  for (y = h - 1; y >= 0; y--)
    for (x = 0; x < (unsigned long)w; x++) {
      i = ((unsigned long)y * (unsigned long)w + x) * 3;
      for (c = 0; c < 3; c++) {
        b = img_float_bits(rgb[i + c], rad_log2);
        out_u32(&o, b);
      }
    }
  return out_end(&o, path, err, n);
}
