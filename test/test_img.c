/*
** test_img.c -- image writers (img.c) and palettes (pal.c).
** Every file is parsed back here independently of img.c (header fields,
** PCX RLE, BMP row order and padding, PNG chunks, CRCs and stored
** deflate blocks, PFM floats against C's own float conversion); palettes are checked against values computed here in
** double precision.  C99 + POSIX (mkdtemp, mkdir).
*/
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <float.h>
#include <stdint.h>
#include <sys/stat.h>
#include <sys/resource.h>
#include <signal.h>
#include <unistd.h>
#include "img.h"
#include "plat.h"
#include "tgroup.h"

static char dir[256];

static uint32_t rng = 12345u;
static uint32_t rnd(void)
{
  rng ^= rng << 13; rng ^= rng >> 17; rng ^= rng << 5;
  return rng;
}

static unsigned char *slurp(const char *path, long *n)
{
  FILE *f = fopen(path, "rb");
  if (!f) { *n = -1; return NULL; }
  fseek(f, 0, SEEK_END);
  *n = ftell(f);
  fseek(f, 0, SEEK_SET);
  unsigned char *b = malloc(*n ? *n : 1);
  if (fread(b, 1, *n, f) != (size_t)*n) *n = -1;
  fclose(f);
  return b;
}

static int exists(const char *p)
{
  struct stat st;
  return stat(p, &st) == 0;
}

/* The writers make pending files (plat_create); these put them in place
** the way main does: plat_commit after a good write, else plat_discard. */
static int put_pal(const char *path, int kind, const pal_image *im,
                   char *err, int n)
{
  if (!img_write_pal(path, kind, im, err, n)) { plat_discard(); return 0; }
  return plat_commit(err, n);
}

static int put_pfm(const char *path, int w, int h, const fx *rgb, int e,
                   char *err, int n)
{
  if (!img_write_pfm(path, w, h, rgb, e, err, n)) { plat_discard(); return 0; }
  return plat_commit(err, n);
}

static unsigned u16(const unsigned char *b) { return b[0] | (b[1] << 8); }
static uint32_t u32(const unsigned char *b)
{
  return b[0] | (b[1] << 8) | ((uint32_t)b[2] << 16) | ((uint32_t)b[3] << 24);
}
static unsigned exp6(unsigned d) { return (d << 2) | (d >> 4); }

/* ---------------------------------------------------------------- test image */

enum { W = 7, H = 5 };

/* A red "F" on blue, plus indices >= 0xC0 (which PCX must escape) and a
** run; no symmetry.  Palette: 0 blue, 1 red, others a hash. */
static void make_image(pal_image *im)
{
  static const char *rows[H] = {
    "RRRRRbb",
    "Rbbbbbx",
    "RRRbbyy",
    "Rbbbbbz",
    "Rbbbbbb" };
  im->w = W; im->h = H;
  im->idx = malloc(W * H);
  for (int y = 0; y < H; y++)
    for (int x = 0; x < W; x++) {
      char c = rows[y][x];
      im->idx[y * W + x] = c == 'R' ? 1 : c == 'b' ? 0 : c == 'x' ? 0xC0 :
                           c == 'y' ? 0xFF : 0x37;
    }
  for (int i = 0; i < 256; i++) {
    im->dac[i][0] = (i * 7) & 63;
    im->dac[i][1] = (i * 13 + 5) & 63;
    im->dac[i][2] = (i * 29 + 11) & 63;
  }
  im->dac[0][0] = 0; im->dac[0][1] = 0; im->dac[0][2] = 63;
  im->dac[1][0] = 63; im->dac[1][1] = 0; im->dac[1][2] = 0;
  im->ncolors = 256;
}

/* Decodes PCX RLE line by line; 0 if a run crosses a line or data ends. */
static int pcx_decode(const unsigned char *b, long n, long *pos, int bpl,
                      int h, unsigned char *out)
{
  long p = *pos;
  for (int y = 0; y < h; y++) {
    int x = 0;
    while (x < bpl) {
      if (p >= n) return 0;
      unsigned v = b[p++], run = 1;
      if (v >= 0xC0) {
        run = v & 0x3F;
        if (p >= n || run == 0) return 0;
        v = b[p++];
      }
      if (x + (int)run > bpl) return 0;
      while (run--) out[y * bpl + x++] = (unsigned char)v;
    }
  }
  *pos = p;
  return 1;
}

/* ---------------------------------------------------------------- PNG */
/* Read back here without img.c's code: CRC-32 bit by bit, Adler-32 by
** its definition, the zlib stream inflated by hand (stored blocks only:
** any other block type fails), then the rows and palette compared with
** the image and with the PCX of the same image decoded. */

static uint32_t be32(const unsigned char *b)
{
  return ((uint32_t)b[0] << 24) | ((uint32_t)b[1] << 16) | ((uint32_t)b[2] << 8) | b[3];
}

static uint32_t crc32_bits(const unsigned char *b, long n)
{
  uint32_t c = 0xFFFFFFFFu;
  for (long i = 0; i < n; i++) {
    c ^= b[i];
    for (int k = 0; k < 8; k++) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xFFFFFFFFu;
}

/* The PNG at path decoded: *w, *h, pal (768 bytes), idx (malloc'ed); the
** first thing wrong into why (NULL: it is a valid stored-block PNG). */
static const char *png_read(const char *path, int *w, int *h, unsigned char *pal,
                            unsigned char **idx, int *nblocks)
{
  static const unsigned char sig[8] = { 137, 80, 78, 71, 13, 10, 26, 10 };
  long n, p = 8, zn = 0;
  unsigned char *b = slurp(path, &n), *z = NULL;
  const char *why = NULL;
  int seen = 0;                           /* 1 IHDR, 2 PLTE, 4 IDAT, 8 IEND */
  *idx = NULL; *nblocks = 0;
  if (!b || n < 8 || memcmp(b, sig, 8)) { free(b); return "no PNG signature"; }
  while (!why && p + 12 <= n && !(seen & 8)) {
    uint32_t len = be32(b + p);
    const unsigned char *t = b + p + 4, *d = t + 4;
    if (p + 12 + (long)len > n) { why = "chunk runs past the end"; break; }
    if (crc32_bits(t, 4 + (long)len) != be32(d + len)) { why = "bad chunk CRC"; break; }
    if (!memcmp(t, "IHDR", 4)) {
      if (len != 13 || seen) why = "bad IHDR";
      else if (d[8] != 8 || d[9] != 3 || d[10] || d[11] || d[12]) why = "IHDR not 8-bit palette, deflate, no interlace";
      *w = (int)be32(d); *h = (int)be32(d + 4); seen |= 1;
    } else if (!memcmp(t, "PLTE", 4)) {
      if (len != 768 || !(seen & 1)) why = "PLTE not 256 colours after IHDR";
      else memcpy(pal, d, 768);
      seen |= 2;
    } else if (!memcmp(t, "IDAT", 4)) {
      if (!(seen & 2)) why = "IDAT before PLTE";
      z = realloc(z, zn + len + 1); memcpy(z + zn, d, len); zn += len; seen |= 4;
    } else if (!memcmp(t, "IEND", 4)) {
      if (len) why = "IEND not empty";
      seen |= 8;
    } else if (!(t[0] & 32)) why = "unknown critical chunk";
    p += 12 + (long)len;
  }
  if (!why && seen != 15) why = "a chunk is missing";
  if (!why && p != n) why = "bytes after IEND";
  if (!why) {                             /* zlib: header, stored blocks, Adler */
    long q = 2, rn = 0, want = (long)(*w + 1) * *h;
    unsigned char *raw = malloc(want + 1);
    int final = 0;
    if (zn < 6 || (z[0] & 15) != 8 || ((z[0] << 8) | z[1]) % 31 || (z[1] & 32)) why = "bad zlib header";
    while (!why && !final) {
      if (q + 5 > zn) { why = "zlib data ends in a block header"; break; }
      final = z[q] & 1;
      if ((z[q] >> 1) & 3) { why = "not a stored block"; break; }
      unsigned len = z[q + 1] | (z[q + 2] << 8), nlen = z[q + 3] | (z[q + 4] << 8);
      if ((len ^ 0xFFFFu) != nlen) { why = "stored block NLEN != ~LEN"; break; }
      q += 5;
      if (q + (long)len > zn || rn + (long)len > want) { why = "stored block too long"; break; }
      memcpy(raw + rn, z + q, len); q += len; rn += len; ++*nblocks;
    }
    if (!why && rn != want) why = "wrong amount of pixel data";
    if (!why) {
      uint32_t s1 = 1, s2 = 0;
      for (long i = 0; i < rn; i++) { s1 = (s1 + raw[i]) % 65521; s2 = (s2 + s1) % 65521; }
      if (q + 4 != zn) why = "zlib stream length";
      else if (be32(z + q) != ((s2 << 16) | s1)) why = "bad Adler-32";
    }
    if (!why) {
      *idx = malloc((size_t)*w * *h + 1);
      for (int y = 0; y < *h && !why; y++) {
        if (raw[(long)y * (*w + 1)] != 0) why = "a row's filter is not 0";
        memcpy(*idx + (long)y * *w, raw + (long)y * (*w + 1) + 1, *w);
      }
    }
    free(raw);
  }
  free(b); free(z);
  return why;
}

/* im as PNG and PCX: both decode to im's pixels and palette. */
static void test_png(const char *name, const pal_image *im)
{
  char path[300], pcx[300], err[200], tn[120];
  unsigned char pal[768], *idx = NULL;
  int w = 0, h = 0, nb = 0, bad = 0;
  snprintf(path, sizeof path, "%s/%s.png", dir, name);
  snprintf(pcx, sizeof pcx, "%s/%s.pcx", dir, name);
  int ok = put_pal(path, IMG_PNG, im, err, sizeof err) && put_pal(pcx, IMG_PCX, im, err, sizeof err);
  snprintf(tn, sizeof tn, "png %s (%dx%d) written", name, im->w, im->h);
  t_check(tn, ok, "%s", err);
  if (!ok) return;
  const char *why = png_read(path, &w, &h, pal, &idx, &nb);
  snprintf(tn, sizeof tn, "png %s: signature, chunk CRCs, stored blocks, Adler-32 (%d blocks)", name, nb);
  t_check(tn, !why, "%s", why);
  if (why) { free(idx); return; }
  for (int i = 0; i < 256; i++)
    for (int c = 0; c < 3; c++) bad += pal[i * 3 + c] != exp6(im->dac[i][c]);
  snprintf(tn, sizeof tn, "png %s: size and palette", name);
  t_check(tn, w == im->w && h == im->h && bad == 0, "%dx%d, %d palette bytes wrong", w, h, bad);
  long n, pos = 128;
  unsigned char *b = slurp(pcx, &n);
  int bpl = im->w + (im->w & 1);
  unsigned char *px = malloc((size_t)bpl * im->h);
  bad = !b || !pcx_decode(b, n, &pos, bpl, im->h, px);
  for (int y = 0; y < im->h && !bad; y++)
    for (int x = 0; x < im->w; x++)
      bad += idx[y * im->w + x] != im->idx[y * im->w + x] || idx[y * im->w + x] != px[y * bpl + x];
  snprintf(tn, sizeof tn, "png %s: pixels equal the image's and its PCX's", name);
  t_check(tn, bad == 0, "%d pixels differ", bad);
  free(b); free(px); free(idx);
}

static void test_pcx_image(const char *name, const pal_image *im)
{
  char path[300], err[200], tn[100];
  snprintf(path, sizeof path, "%s/%s.pcx", dir, name);
  int ok = put_pal(path, IMG_PCX, im, err, sizeof err);
  snprintf(tn, sizeof tn, "pcx %s written", name);
  t_check(tn, ok, "1 got 0 (%s)", err);
  long n;
  unsigned char *b = slurp(path, &n);
  snprintf(tn, sizeof tn, "pcx %s header", name);
  int bpl = im->w + (im->w & 1);
  int hok = n >= 128 + 769 && b[0] == 10 && b[1] == 5 && b[2] == 1 && b[3] == 8 &&
            u16(b + 4) == 0 && u16(b + 6) == 0 && u16(b + 8) == (unsigned)im->w - 1 &&
            u16(b + 10) == (unsigned)im->h - 1 && b[65] == 1 &&
            u16(b + 66) == (unsigned)bpl && bpl % 2 == 0 && u16(b + 68) == 1;
  t_check(tn, hok, "ZSoft 5/RLE/8bpp/%dx%d/1 plane/bpl %d, got %ld bytes, "
        "ver %d enc %d bpp %d xmax %u ymax %u planes %d bpl %u", im->w, im->h, bpl,
        n, n > 3 ? b[1] : -1, n > 3 ? b[2] : -1, n > 3 ? b[3] : -1,
        n > 11 ? u16(b + 8) : 0, n > 11 ? u16(b + 10) : 0, n > 65 ? b[65] : -1,
        n > 67 ? u16(b + 66) : 0);
  if (!hok) { free(b); return; }
  int zero = 1;
  for (int i = 74; i < 128; i++) zero &= b[i] == 0;
  snprintf(tn, sizeof tn, "pcx %s filler zero", name);
  t_check(tn, zero, "bytes 74..127 zero");
  unsigned char *dec = calloc(bpl, im->h);
  long pos = 128;
  int dok = pcx_decode(b, n, &pos, bpl, im->h, dec);
  int bad = -1;
  if (dok)
    for (int y = 0; y < im->h && bad < 0; y++)
      for (int x = 0; x < bpl; x++) {
        unsigned want = x < im->w ? im->idx[y * im->w + x] : 0;
        if (dec[y * bpl + x] != want) { bad = y * bpl + x; break; }
      }
  snprintf(tn, sizeof tn, "pcx %s rle pixels", name);
  t_check(tn, dok && bad < 0, "decoded rows equal to idx (pad 0), first bad at %d, "
        "decode %s", bad, dok ? "ok" : "FAILED");
  snprintf(tn, sizeof tn, "pcx %s palette", name);
  int pok = dok && pos + 769 == n && b[pos] == 0x0C;
  for (int i = 0; pok && i < 256; i++)
    for (int c = 0; c < 3; c++)
      if (b[pos + 1 + 3 * i + c] != exp6(im->dac[i][c])) pok = 0;
  t_check(tn, pok, "0x0C + 768 expanded bytes ending the file at %ld, got end %ld "
        "marker 0x%02x", dok ? pos + 769 : -1L, n, dok && pos < n ? b[pos] : 0);
  free(dec);
  free(b);
}

static void test_bmp(const pal_image *im)
{
  char path[300], err[200];
  snprintf(path, sizeof path, "%s/t.bmp", dir);
  t_check("bmp written", put_pal(path, IMG_BMP, im, err, sizeof err), "1 (%s)", err);
  long n;
  unsigned char *b = slurp(path, &n);
  int row = (im->w + 3) / 4 * 4;
  long want = 14 + 40 + 1024 + (long)row * im->h;
  int hok = n == want && b[0] == 'B' && b[1] == 'M' && u32(b + 2) == (uint32_t)want &&
            u32(b + 6) == 0 && u32(b + 10) == 1078 && u32(b + 14) == 40 &&
            u32(b + 18) == (uint32_t)im->w && u32(b + 22) == (uint32_t)im->h &&
            u16(b + 26) == 1 && u16(b + 28) == 8 && u32(b + 30) == 0 &&
            u32(b + 34) == (uint32_t)(row * im->h) &&
            (u32(b + 46) == 256 || u32(b + 46) == 0);
  t_check("bmp header", hok, "size %ld, BM, offset 1078, 40, %dx%d, 1 plane, 8 bit, "
        "BI_RGB, got size %ld", want, im->w, im->h, n);
  if (!hok) { free(b); return; }
  int pok = 1;
  for (int i = 0; i < 256; i++) {
    const unsigned char *e = b + 54 + 4 * i;
    if (e[0] != exp6(im->dac[i][2]) || e[1] != exp6(im->dac[i][1]) ||
        e[2] != exp6(im->dac[i][0]) || e[3] != 0) pok = 0;
  }
  t_check("bmp palette BGRX", pok, "expanded 6-bit entries in B,G,R,0 order");
  int bad = -1;
  for (int r = 0; r < im->h && bad < 0; r++)
    for (int x = 0; x < row; x++) {
      int y = im->h - 1 - r;                  /* bottom-up */
      unsigned wantv = x < im->w ? im->idx[y * im->w + x] : 0;
      if (b[1078 + r * row + x] != wantv) { bad = r * row + x; break; }
    }
  t_check("bmp rows bottom-up, padded", bad < 0, "file row r = image row h-1-r, "
        "first bad byte %d", bad);
  free(b);
}

static void test_ppm(const pal_image *im)
{
  char path[300], err[200], hdr[64];
  snprintf(path, sizeof path, "%s/t.ppm", dir);
  t_check("ppm written", put_pal(path, IMG_PPM, im, err, sizeof err), "1 (%s)", err);
  long n;
  unsigned char *b = slurp(path, &n);
  int hl = snprintf(hdr, sizeof hdr, "P6\n%d %d\n255\n", im->w, im->h);
  int ok = n == hl + 3L * im->w * im->h && memcmp(b, hdr, hl) == 0;
  for (int i = 0; ok && i < im->w * im->h; i++)
    for (int c = 0; c < 3; c++)
      if (b[hl + 3 * i + c] != exp6(im->dac[im->idx[i]][c])) ok = 0;
  t_check("ppm header and colours", ok, "P6 %dx%d with expanded palette colours, "
        "got %ld bytes", im->w, im->h, n);
  free(b);
}

static void test_pfm(void)
{
  fx rgb[W * H * 3];
  for (int i = 0; i < W * H * 3; i++) {
    uint32_t r = rnd();
    rgb[i] = (fx)(int32_t)(i % 4 == 0 ? r : (r & 0xFFFFF)) - (i % 5 == 0 ? 0 : 0x8000);
  }
  rgb[0] = 0; rgb[1] = FX_ONE; rgb[2] = -FX_ONE;
  rgb[3 * (W * (H - 1)) + 0] = 12345;       /* bottom-left: first in file */
  int exps[3] = { 0, -5, 7 };
  for (int k = 0; k < 3; k++) {
    char path[300], err[200], hdr[64], tn[64];
    int e = exps[k];
    snprintf(path, sizeof path, "%s/t%d.pfm", dir, k);
    snprintf(tn, sizeof tn, "pfm written (rad_log2 %d)", e);
    t_check(tn, put_pfm(path, W, H, rgb, e, err, sizeof err), "1 (%s)", err);
    long n;
    unsigned char *b = slurp(path, &n);
    int hl = snprintf(hdr, sizeof hdr, "PF\n%d %d\n-1.0\n", W, H);
    snprintf(tn, sizeof tn, "pfm header and size (rad_log2 %d)", e);
    int hok = n == hl + 12L * W * H && memcmp(b, hdr, hl) == 0;
    t_check(tn, hok, "\"PF\\n7 5\\n-1.0\\n\" + %d bytes, got %ld", 12 * W * H, n);
    if (!hok) { free(b); continue; }
    int bad = -1; float gotf = 0, wantf = 0;
    for (int r = 0; r < H && bad < 0; r++)
      for (int x = 0; x < W * 3; x++) {
        int y = H - 1 - r;                    /* rows bottom to top */
        uint32_t bits = u32(b + hl + 4 * (r * W * 3 + x));
        memcpy(&gotf, &bits, 4);
        wantf = (float)ldexp((double)rgb[y * W * 3 + x], e - 16);
        if (memcmp(&gotf, &wantf, 4) != 0) { bad = r * W * 3 + x; break; }
      }
    snprintf(tn, sizeof tn, "pfm floats little-endian, bottom-up (rad_log2 %d)", e);
    t_check(tn, bad < 0, "%.9g got %.9g at float %d", wantf, gotf, bad);
    free(b);
  }
}

/* ------------------------------------------------------------- floats */

static uint32_t c_bits(int32_t v, int e)
{
  double d = ldexp((double)v, e - 16);      /* exact: |v| < 2^31 */
  float f = (float)d;
  uint32_t u;
  if (isinf(f)) f = v < 0 ? -FLT_MAX : FLT_MAX;
  memcpy(&u, &f, 4);
  return u;
}

static void test_float_bits(void)
{
  static const struct { int32_t v; int e; } edge[] = {
    { 0, 0 }, { 1, 0 }, { -1, 0 }, { 65536, 0 }, { -65536, 0 },
    { INT32_MAX, 0 }, { INT32_MIN, 0 }, { 0x7FFFFF80, 0 }, { 0x7FFFFFC0, 0 },
    { 0x01FFFFFF, 0 }, { 0x01000001, 0 }, { 0x01000003, 0 }, { 0x00FFFFFF, 0 },
    { 1, -133 }, { 1, -134 }, { 3, -134 }, { 2, -134 }, { 5, -135 }, { 7, -135 },
    { 1, -135 }, { 1, -200 }, { INT32_MAX, -164 }, { INT32_MIN, -165 },
    { 0x00FFFFFF, -133 - 24 + 23 }, { 0x00FFFFFF, -134 }, { 0x7FFFFFFF, -157 },
    { 0x00800000, -133 - 23 }, { 0x00FFFFFF, -133 - 23 }, { 3, -150 },
    { 0x7FFFFFFF, 112 }, { 0x7FFFFF7F, 113 }, { 0x7FFFFF80, 113 }, { 1, 143 },
    { 1, 144 }, { -1, 144 }, { 0x00FFFFFF, 120 }, { INT32_MIN, 113 },
    { 1, 1000 }, { -3, 100000 }, { 1, -1000 }, { -5, -100000 }, { 0, 1000 },
  };
  int bad = 0;
  for (size_t i = 0; i < sizeof edge / sizeof edge[0]; i++) {
    uint32_t want, got = img_float_bits(edge[i].v, edge[i].e);
    int e = edge[i].e;
    if (e > 300) want = edge[i].v == 0 ? 0 : edge[i].v < 0 ? 0xFF7FFFFFu : 0x7F7FFFFFu;
    else if (e < -300) want = edge[i].v < 0 ? 0x80000000u : 0;
    else want = c_bits(edge[i].v, e);
    if (edge[i].v == 0) want = 0;
    if (got != want) {
      if (bad++ < 5)
        printf("  float edge v=%ld e=%d: expected 0x%08lx got 0x%08lx\n",
               (long)edge[i].v, e, (unsigned long)want, (unsigned long)got);
    }
  }
  t_check("img_float_bits edge cases (denormals, ties, FLT_MAX clamp)", bad == 0,
        "%d mismatches", bad);
  printf("  random seed %lu\n", (unsigned long)rng);
  bad = 0;
  long nrand = 2000000;
  for (long i = 0; i < nrand; i++) {
    uint32_t r = rnd();
    int sh = rnd() % 32;
    int32_t v = (int32_t)(r >> sh);
    if (rnd() & 1) v = -v;
    int e = (int)(rnd() % 401) - 200;
    if (v == 0) continue;
    uint32_t want = c_bits(v, e), got = img_float_bits(v, e);
    if (got != want && bad++ < 5)
      printf("  float v=%ld e=%d: expected 0x%08lx got 0x%08lx\n", (long)v, e,
             (unsigned long)want, (unsigned long)got);
  }
  t_check("img_float_bits vs C float conversion, 2e6 random", bad == 0,
        "%d mismatches", bad);
}

/* ----------------------------------------------------------- failures */

static void test_kind(void)
{
  static const struct { const char *p; int k; } t[] = {
    { "a.pcx", IMG_PCX }, { "A.PCX", IMG_PCX }, { "dir/x.Bmp", IMG_BMP },
    { "x.ppm", IMG_PPM }, { "x.PNG", IMG_PNG }, { "x.png.pcx", IMG_PCX }, { "x.PfM", IMG_PFM }, { "x.pcxx", IMG_UNKNOWN },
    { "x.pc", IMG_UNKNOWN }, { "x", IMG_UNKNOWN }, { "x.", IMG_UNKNOWN },
    { "d.pfm/x", IMG_UNKNOWN }, { "d.pfm\\x", IMG_UNKNOWN }, { "a.b.bmp", IMG_BMP },
    { ".pcx", IMG_PCX }, { "", IMG_UNKNOWN } };
  int bad = 0;
  for (size_t i = 0; i < sizeof t / sizeof t[0]; i++)
    if (img_kind(t[i].p) != t[i].k) {
      bad++;
      printf("  img_kind(\"%s\"): expected %d got %d\n", t[i].p, t[i].k,
             img_kind(t[i].p));
    }
  t_check("img_kind by extension, case-insensitive", bad == 0, "%d wrong", bad);
}

static void write_file(const char *p, const char *s)
{
  FILE *f = fopen(p, "wb");
  fputs(s, f);
  fclose(f);
}

static int same_file(const char *p, const char *s)
{
  long n;
  unsigned char *b = slurp(p, &n);
  int ok = b && n == (long)strlen(s) && memcmp(b, s, n) == 0;
  free(b);
  return ok;
}

static int dir_count(const char *d)
{
  char cmd[400];
  snprintf(cmd, sizeof cmd, "ls -A '%s' | wc -l", d);
  FILE *f = popen(cmd, "r");
  int n = -1;
  if (f) { if (fscanf(f, "%d", &n) != 1) n = -1; pclose(f); }
  return n;
}

static void test_failures(const pal_image *im)
{
  char d[300], p[400], q[400], err[200];
  static const char old[] = "old contents";
  fx rgb[3 * W * H] = { 0 };
  snprintf(d, sizeof d, "%s/fail", dir);
  mkdir(d, 0755);

  /* 1. Missing directory: nothing created, a message. */
  snprintf(p, sizeof p, "%s/nodir/x.pcx", d);
  err[0] = 0;
  int r = put_pal(p, IMG_PCX, im, err, sizeof err);
  t_check("write into a missing directory fails with a message",
        r == 0 && err[0] != 0 && strstr(err, "nodir/x.pcx") != NULL,
        "0 and a message naming the file, got %d \"%s\"", r, err);

  /* 2. Files and symlinks at the old fixed temporary names (keep.~pc,
  **    keep.pc~) are none of the writer's business: left as they were. */
  snprintf(p, sizeof p, "%s/keep.pcx", d);
  write_file(p, old);
  snprintf(q, sizeof q, "%s/keep.pc~", d);
  write_file(q, "mine");
  snprintf(q, sizeof q, "%s/victim", d);
  write_file(q, "victim");
  snprintf(q, sizeof q, "%s/keep.~pc", d);
  if (symlink("victim", q) != 0) perror("symlink");
  r = put_pal(p, IMG_PCX, im, err, sizeof err);
  snprintf(q, sizeof q, "%s/keep.pc~", d);
  int mine = same_file(q, "mine");
  snprintf(q, sizeof q, "%s/victim", d);
  t_check("pcx: keep.pc~ and a symlink keep.~pc untouched, target replaced",
        r == 1 && mine && same_file(q, "victim") && !same_file(p, old),
        "1, both kept; got %d, keep.pc~ %s", r, mine ? "kept" : "changed");
  snprintf(q, sizeof q, "%s/keep.~pc", d); unlink(q);
  snprintf(q, sizeof q, "%s/keep.pc~", d); unlink(q);
  snprintf(q, sizeof q, "%s/victim", d); unlink(q);

  /* 3. Rename fails (the target is a non-empty directory): temp removed,
  **    directory untouched. */
  snprintf(p, sizeof p, "%s/isdir.bmp", d);
  mkdir(p, 0755);
  snprintf(q, sizeof q, "%s/isdir.bmp/inside", d);
  write_file(q, old);
  int before = dir_count(d);
  r = put_pal(p, IMG_BMP, im, err, sizeof err);
  t_check("bmp: rename fails -> 0, temp removed, target kept",
        r == 0 && dir_count(d) == before && same_file(q, old) && err[0],
        "0 and %d entries, got %d and %d entries", before, r, dir_count(d));

  /* 4. One output of two fails its write (over the file-size limit:
  **    SIGXFSZ is ignored, the write fails): plat_commit puts neither in
  **    place and removes both temporaries. */
  snprintf(p, sizeof p, "%s/keep.ppm", d);
  snprintf(q, sizeof q, "%s/keep.pfm", d);
  write_file(p, old);
  write_file(q, old);
  before = dir_count(d);
  int r1 = img_write_pfm(q, W, H, rgb, 0, err, sizeof err), r2;
  struct rlimit rl0, rl;
  getrlimit(RLIMIT_FSIZE, &rl0);
  signal(SIGXFSZ, SIG_IGN);      /* (plat_std does so too, with ZB_POSIX) */
  rl = rl0; rl.rlim_cur = 100;
  setrlimit(RLIMIT_FSIZE, &rl);
  r2 = img_write_pal(p, IMG_PPM, im, err, sizeof err);
  setrlimit(RLIMIT_FSIZE, &rl0);
  r = plat_commit(err, sizeof err);
  t_check("a write over the size limit fails; the commit then writes nothing",
        r1 == 1 && r2 == 0 && r == 0 && same_file(p, old) && same_file(q, old)
        && dir_count(d) == before,
        "1 0 0, old bytes, %d entries; got %d %d %d, %d entries", before, r1,
        r2, r, dir_count(d));

  /* 5. Success replaces an existing file and leaves no temp file. */
  snprintf(p, sizeof p, "%s/keep.pcx", d);
  before = dir_count(d);
  r = put_pal(p, IMG_PCX, im, err, sizeof err);
  long n;
  unsigned char *b = slurp(p, &n);
  t_check("pcx: success replaces the target, no temp left",
        r == 1 && n > 128 && b[0] == 10 && dir_count(d) == before,
        "1, a PCX, %d entries; got %d, %ld bytes, %d entries", before, r, n,
        dir_count(d));
  free(b);

  /* 6. Bad arguments. */
  pal_image empty = *im;
  empty.idx = NULL;
  r = put_pal(p, IMG_PCX, &empty, err, sizeof err);
  t_check("no pixels -> 0, target kept", r == 0 && n > 128 && exists(p), "0, got %d", r);
  r = put_pal(p, IMG_PFM, im, err, sizeof err);
  t_check("img_write_pal with IMG_PFM -> 0", r == 0, "0, got %d", r);
}

/* ------------------------------------------------------------ palettes */

static double srgb(double x)
{
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  return x <= 0.0031308 ? 12.92 * x : 1.055 * pow(x, 1 / 2.4) - 0.055;
}

static int dac6(int c8) { return (int)floor(c8 * 63.0 / 255.0 + 0.5); }

static void test_curve(void)
{
  int bad = 0;
  for (int c = 0; c < 256; c++)
    if (pal_curve8(pal_uncurve8(c)) != c) {
      if (bad++ < 3) printf("  c=%d: uncurve %ld curve %d\n", c,
                            (long)pal_uncurve8(c), pal_curve8(pal_uncurve8(c)));
    }
  t_check("pal_curve8(pal_uncurve8(c)) == c for all c", bad == 0, "%d bad", bad);
  int mono = 1, far = 0, off = 0, prev = 0;
  for (long v = 0; v <= 65536; v++) {
    int c = pal_curve8((fx)v);
    if (c < prev) mono = 0;
    prev = c;
    double ex = 255.0 * srgb(v / 65536.0);
    int r = (int)floor(ex + 0.5);
    if (c != r) off++;
    if (fabs(c - ex) > 0.5 + 0.08) far++;
  }
  t_check("pal_curve8 monotonic", mono, "non-decreasing");
  t_check("pal_curve8 within 0.58 of 255*sRGB(v) for all v", far == 0, "%d beyond", far);
  t_check("pal_curve8 == round(255*sRGB(v)) for > 99.5% of v", off < 65537 / 200,
        "< 327 misrounded, got %d", off);
  int ubad = 0;
  for (int c = 1; c < 256; c++) {
    double y = c / 255.0;
    double lin = y <= 0.04045 ? y / 12.92 : pow((y + 0.055) / 1.055, 2.4);
    if (pal_uncurve8(c) <= pal_uncurve8(c - 1) || fabs(pal_uncurve8(c) - lin * 65536) > 40)
      ubad++;
  }
  t_check("pal_uncurve8 increasing and near sRGB^-1(c/255)", ubad == 0, "%d bad", ubad);
  t_check("pal_curve8 clips", pal_curve8(-5) == 0 && pal_curve8(FX_ONE * 3) == 255 &&
        pal_curve8(FX_MAX) == 255 && pal_curve8(FX_MIN) == 0, "0 and 255");
}

/* An input of exact displayed colours: radiance = pal_uncurve8(c), shown
** through exposure 2 and rad_log2 -1 (exact: x * 2^17 / 2^17). */
static fx *rgb_of(const unsigned char *c8, int np)
{
  fx *rgb = malloc(sizeof(fx) * 3 * np);
  for (int i = 0; i < 3 * np; i++) rgb[i] = pal_uncurve8(c8[i]);
  return rgb;
}

static pal_input input_of(int w, int h, const fx *rgb)
{
  pal_input in;
  memset(&in, 0, sizeof in);
  in.w = w; in.h = h; in.rgb = rgb;
  in.exposure = 2 * FX_ONE; in.rad_log2 = -1;
  return in;
}

static void test_median_exact(void)
{
  enum { MW = 23, MH = 11, NC = 200 };
  static unsigned char cols[NC][3], c8[MW * MH * 3];
  static int used[32768];
  int n = 0;
  while (n < NC) {                     /* distinct 5-bit bins, any offset */
    int b = rnd() % 32768;
    if (used[b]) continue;
    used[b] = 1;
    cols[n][0] = ((b >> 10) << 3) | (rnd() & 7);
    cols[n][1] = (((b >> 5) & 31) << 3) | (rnd() & 7);
    cols[n][2] = ((b & 31) << 3) | (rnd() & 7);
    n++;
  }
  int which[MW * MH];
  for (int i = 0; i < MW * MH; i++) {
    which[i] = i < NC ? i : (int)(rnd() % NC);
    memcpy(c8 + 3 * i, cols[which[i]], 3);
  }
  fx *rgb = rgb_of(c8, MW * MH);
  pal_input in = input_of(MW, MH, rgb);
  pal_image out;
  int r = pal_make(&in, PAL_MEDIAN, 0, &out);
  t_check("median: made", r == 1, "1, got %d", r);
  if (!r) { free(rgb); return; }
  t_check("median: one entry per distinct colour", out.ncolors == NC, "%d got %d",
        NC, out.ncolors);
  int bad = 0, clash = 0;
  int idx_of[NC];
  for (int k = 0; k < NC; k++) idx_of[k] = -1;
  for (int i = 0; i < MW * MH; i++) {
    const unsigned char *d = out.dac[out.idx[i]];
    for (int c = 0; c < 3; c++) if (d[c] != dac6(c8[3 * i + c])) bad++;
    if (idx_of[which[i]] < 0) idx_of[which[i]] = out.idx[i];
    else if (idx_of[which[i]] != out.idx[i]) clash++;
  }
  t_check("median: <= 256 colours reproduced exactly (6-bit DAC)", bad == 0 && clash == 0,
        "0 wrong channels, got %d (and %d index clashes)", bad, clash);
  pal_free(&out);

  /* Dithering: same image, colours far apart (>= 64 in some channel):
  ** every pixel must keep its colour. */
  for (int i = 0; i < MW * MH; i++)
    for (int c = 0; c < 3; c++) {
      int k = (i * 7 + c * 3 + i / 5) % 4;
      c8[3 * i + c] = (unsigned char)(20 + 64 * ((k + (i % 3) * c) % 4));
    }
  free(rgb);
  rgb = rgb_of(c8, MW * MH);
  in.rgb = rgb;
  pal_image o0, o1;
  int r0 = pal_make(&in, PAL_MEDIAN, 0, &o0), r1 = pal_make(&in, PAL_MEDIAN, 1, &o1);
  int same = r0 && r1 && memcmp(o0.idx, o1.idx, MW * MH) == 0;
  bad = 0;
  for (int i = 0; r1 && i < MW * MH; i++)
    for (int c = 0; c < 3; c++)
      if (o1.dac[o1.idx[i]][c] != dac6(c8[3 * i + c])) bad++;
  t_check("dither: isolated exact palette colours are left alone", same && bad == 0,
        "no change, got %d wrong channels (same %d)", bad, same);
  if (r0) pal_free(&o0);
  if (r1) pal_free(&o1);
  free(rgb);
}

/* Grey 4x4 blocks of slowly rising value: without dithering each block is
** flat and off by up to half the palette spacing; with dithering the block
** average must come closer to the true value. */
static void test_dither_gradient(void)
{
  enum { NB = 48, GW = NB * 4, GH = 8 };
  static unsigned char c8[GW * GH * 3];
  for (int y = 0; y < GH; y++)
    for (int x = 0; x < GW; x++)
      for (int c = 0; c < 3; c++)
        c8[3 * (y * GW + x) + c] = (unsigned char)(20 + 4 * (x / 4) + (y / 4) * 2);
  fx *rgb = rgb_of(c8, GW * GH);
  pal_input in = input_of(GW, GH, rgb);
  pal_image o0, o1;
  int r0 = pal_make(&in, PAL_MEDIAN, 0, &o0), r1 = pal_make(&in, PAL_MEDIAN, 1, &o1);
  double e0 = 0, e1 = 0;
  int flat = 1, changed = 0, far = 0;
  for (int by = 0; r0 && r1 && by < GH / 4; by++)
    for (int bx = 0; bx < NB; bx++) {
      double s0 = 0, s1 = 0, t = 20 + 4 * bx + by * 2;
      for (int y = by * 4; y < by * 4 + 4; y++)
        for (int x = bx * 4; x < bx * 4 + 4; x++) {
          int i = y * GW + x;
          double v0 = exp6(o0.dac[o0.idx[i]][1]), v1 = exp6(o1.dac[o1.idx[i]][1]);
          s0 += v0; s1 += v1;
          if (o0.idx[i] != o0.idx[by * 4 * GW + bx * 4]) flat = 0;
          if (o0.idx[i] != o1.idx[i]) changed++;
          if (fabs(v1 - t) > 16) far++;
        }
      e0 += fabs(s0 / 16 - t);
      e1 += fabs(s1 / 16 - t);
    }
  e0 /= NB * GH / 4; e1 /= NB * GH / 4;
  printf("  gradient block error: plain %.3f, dithered %.3f (8-bit codes)\n", e0, e1);
  t_check("dither: off gives flat blocks", r0 && r1 && flat, "flat");
  t_check("dither: on changes some pixels, none by more than 16 codes",
        changed > 0 && far == 0, "changes and 0 far, got %d changed %d far", changed, far);
  t_check("dither: block means closer to the truth", e1 < 0.75 * e0,
        "dithered < 0.75 * %.3f, got %.3f", e0, e1);
  if (r0) pal_free(&o0);
  if (r1) pal_free(&o1);
  free(rgb);
}

/* Many colours (uniform random): 256 boxes must spread over the cube;
** for a median cut the mean error is about a quarter of a box side
** (32768 / 256 = 128 bins a box, side ~5 bins = 40 codes: ~10 codes). */
static void test_median_many(void)
{
  enum { MW = 64, MH = 64 };
  static unsigned char c8[MW * MH * 3];
  for (int i = 0; i < MW * MH * 3; i++) c8[i] = (unsigned char)(rnd() & 255);
  fx *rgb = rgb_of(c8, MW * MH);
  pal_input in = input_of(MW, MH, rgb);
  pal_image o;
  int r = pal_make(&in, PAL_MEDIAN, 0, &o);
  double e = 0;
  for (int i = 0; r && i < MW * MH; i++)
    for (int c = 0; c < 3; c++) e += fabs((double)exp6(o.dac[o.idx[i]][c]) - c8[3 * i + c]);
  e /= MW * MH * 3;
  printf("  random colours: mean error %.2f codes per channel\n", e);
  t_check("median: 4096 random colours -> 256 entries, mean error < 12 codes",
        r && o.ncolors == 256 && e < 12, "256 and < 12, got %d and %.2f",
        r ? o.ncolors : -1, e);
  if (r) pal_free(&o);
  free(rgb);
}

static void test_ramps(void)
{
  enum { RW = 9, RH = 7, NM = 4 };
  static const fx mc[NM][3] = {
    { 52429, 6554, 6554 }, { 13107, 45875, 19661 }, { 0, 0, 0 }, { 6554, 13107, 58982 } };
  short mat[RW * RH];
  fx rgb[RW * RH * 3];
  double lev[RW * RH];
  for (int i = 0; i < RW * RH; i++) {
    int m = (i * 5 + i / RW) % 4;
    mat[i] = m == 2 ? -1 : m;              /* material 2 unused */
    double mx = 0;
    if (m != 2) for (int c = 0; c < 3; c++) if (mc[m][c] > mx) mx = mc[m][c];
    lev[i] = (i % 11) / 10.0 * (m == 2 ? 1 : 65536.0 / mx);  /* up to full */
    for (int c = 0; c < 3; c++)
      rgb[3 * i + c] = m == 2 ? 0 : (fx)floor(mc[m][c] * lev[i] / 2); /* rad_log2 1 */
  }
  pal_input in;
  memset(&in, 0, sizeof in);
  in.w = RW; in.h = RH; in.rgb = rgb; in.mat = mat; in.matcol = mc; in.nmats = NM;
  in.bgcol[0] = 100; in.bgcol[1] = 3000; in.bgcol[2] = 9000;
  in.exposure = FX_ONE; in.rad_log2 = 1;
  pal_image out;
  int r = pal_make(&in, PAL_RAMPS, 0, &out);
  t_check("ramps: made", r == 1, "1 got %d", r);
  if (!r) return;
  int R = 3, L = 255 / R > PAL_RAMP_MAX ? PAL_RAMP_MAX : 255 / R;
  int rank[NM] = { 0, 1, -1, 2 };
  int bad = 0, far = 0;
  double worst = 0;
  for (int i = 0; i < RW * RH; i++) {
    int m = mat[i], k = out.idx[i];
    if (m < 0) { if (k != 0) bad++; continue; }
    if (k < 1 + rank[m] * L || k >= 1 + (rank[m] + 1) * L) bad++;
    for (int c = 0; c < 3; c++) {
      double want = 255 * srgb(rgb[3 * i + c] * 2 / 65536.0);
      double d = fabs(exp6(out.dac[k][c]) - want);
      if (d > worst) worst = d;
      if (d > 6) far++;
    }
  }
  t_check("ramps: background 0, material pixels inside their own ramp", bad == 0,
        "0 outside, got %d", bad);
  t_check("ramps: level shows the pixel's colour within 6 codes", far == 0,
        "0 beyond, got %d (worst %.2f)", far, worst);
  int bgok = 1;
  for (int c = 0; c < 3; c++)
    bgok &= out.dac[0][c] == dac6((int)floor(255 * srgb(in.bgcol[c] * 2 / 65536.0) + 0.5));
  t_check("ramps: entry 0 is the background colour", bgok, "dac6 of curve(bg)");
  t_check("ramps: ncolors", out.ncolors == 1 + R * L, "%d got %d", 1 + R * L, out.ncolors);
  int mono = 1;
  for (int rr = 0; rr < R; rr++)
    for (int k = 1; k < L; k++)
      for (int c = 0; c < 3; c++)
        if (out.dac[1 + rr * L + k][c] < out.dac[rr * L + k][c]) mono = 0;
  t_check("ramps: each ramp brightens monotonically", mono, "non-decreasing");
  pal_free(&out);

  /* More materials than ramps: material m used by m+1 pixels; the 15 most
  ** used get ramps in index order, the others the nearest colour's. */
  enum { NM2 = 20, NP2 = NM2 * (NM2 + 1) / 2 };
  static fx mc2[NM2][3];
  short mat2[NP2];
  fx rgb2[NP2 * 3];
  for (int m = 0; m < NM2; m++)
    for (int c = 0; c < 3; c++)
      mc2[m][c] = (fx)((m * (c + 3) * 7919 + c * 20000) % 60000 + 5000);
  for (int m = 0, i = 0; m < NM2; m++)
    for (int j = 0; j <= m; j++, i++) {
      mat2[i] = (short)m;
      for (int c = 0; c < 3; c++) rgb2[3 * i + c] = mc2[m][c] * (j % 3) / 4;
    }
  in.w = NP2; in.h = 1; in.rgb = rgb2; in.mat = mat2; in.matcol = (const fx (*)[3])mc2;
  in.nmats = NM2;
  r = pal_make(&in, PAL_RAMPS, 0, &out);
  t_check("ramps shared: made", r == 1, "1 got %d", r);
  if (!r) return;
  int R2 = PAL_MAX_RAMPS, L2 = 255 / R2 > PAL_RAMP_MAX ? PAL_RAMP_MAX : 255 / R2;
  int first = NM2 - R2;                      /* reps: materials first.. */
  bad = 0;
  for (int i = 0; i < NP2; i++) {
    int m = mat2[i], want = m - first;
    if (m < first) {
      double bd = 1e30;
      for (int q = first; q < NM2; q++) {
        double d = 0;
        for (int c = 0; c < 3; c++) d += pow((mc2[m][c] - mc2[q][c]) / 65536.0, 2);
        if (d < bd) { bd = d; want = q - first; }
      }
    }
    int k = out.idx[i];
    if (k < 1 + want * L2 || k >= 1 + (want + 1) * L2) bad++;
  }
  t_check("ramps shared: 15 ramps, others share the nearest", bad == 0 &&
        out.ncolors == 1 + R2 * L2, "0 outside and %d colours, got %d and %d",
        1 + R2 * L2, bad, out.ncolors);
  pal_free(&out);
}

static void test_oom(void)
{
  unsigned char c8[30 * 3];
  for (int i = 0; i < 90; i++) c8[i] = (unsigned char)(i * 37);
  fx *rgb = rgb_of(c8, 30);
  pal_input in = input_of(6, 5, rgb);
  short mat[30];
  static const fx mc[2][3] = { { 30000, 20000, 10000 }, { 10000, 60000, 5000 } };
  for (int i = 0; i < 30; i++) mat[i] = (short)(i % 3 - 1);
  int bad = 0, fails = 0;
  for (int mode = 0; mode < 2; mode++)
    for (unsigned long k = 1; k < 10; k++) {
      pal_image o;
      in.mat = mode == PAL_RAMPS ? mat : NULL;
      in.matcol = mc; in.nmats = 2;
      unsigned long before = plat_inuse();
      plat_fail_after(k);
      int r = pal_make(&in, mode, 1, &o);
      plat_fail_after(0);
      if (!r) { fails++; if (o.idx || plat_inuse() != before) bad++; }
      else { pal_free(&o); if (plat_inuse() != before) bad++; }
    }
  t_check("pal_make: out of memory at each allocation -> 0, nothing leaked",
        bad == 0 && fails >= 4, "0 leaks and >= 4 failures, got %d and %d", bad, fails);
  free(rgb);
}

static void test_grey(void)
{
  pal_image g;
  memset(&g, 0, sizeof g);
  pal_grey(&g);
  int ok = g.ncolors == 256;
  for (int i = 0; i < 256; i++)
    for (int c = 0; c < 3; c++) ok &= g.dac[i][c] == i / 4;
  t_check("pal_grey: dac = i/4, 256 colours", ok, "grey");
}

int main(void)
{
  snprintf(dir, sizeof dir, "/tmp/zbem_img_XXXXXX");
  if (!mkdtemp(dir)) { t_check("temp dir", 0, "mkdtemp %s", dir); return t_finish(); }
  pal_image im;
  make_image(&im);
  test_pcx_image("t", &im);
  {                                      /* runs longer than 63, even width */
    pal_image big = im;
    big.w = 150; big.h = 3;
    big.idx = malloc(450);
    for (int i = 0; i < 450; i++) big.idx[i] = i < 150 ? 0xC5 : i < 300 ? (i / 7) & 0xFF : 9;
    test_pcx_image("long", &big);
    free(big.idx);
  }
  test_png("t", &im);
  {                       /* more than one stored block: 300 x 250 + rows */
    pal_image big = im;
    big.w = 300; big.h = 250;
    big.idx = malloc(300 * 250);
    for (int i = 0; i < 300 * 250; i++) big.idx[i] = (unsigned char)(rnd() >> 7);
    test_png("big", &big);
    big.w = 1; big.h = 1;
    test_png("one", &big);
    free(big.idx);
  }
  test_bmp(&im);
  test_ppm(&im);
  test_pfm();
  test_float_bits();
  test_kind();
  test_failures(&im);
  test_curve();
  test_median_exact();
  test_dither_gradient();
  test_median_many();
  test_ramps();
  test_oom();
  test_grey();
  free(im.idx);
  t_check("no engine memory left allocated", plat_inuse() == 0, "0 bytes, got %lu",
        plat_inuse());
  char cmd[300];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
  if (system(cmd) != 0) printf("  (could not remove %s)\n", dir);
  return t_finish();
}
