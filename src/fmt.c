/*
** fmt.c -- tiny formatter (fmt.h) for an engine without stdio.
** Conversions: %s %c %d %i %u %x %X (l for long), %%, and %F: a 16.16 fx
** in decimal, 4 digits by default, %.NF for N (0..20), correctly rounded
** (ties to even, like a C library's printf of the exact value).  %f is
** taken as %F.  Flags '-' (left-align) and '0' (zero pad); width and
** precision may be '*'.  Precision on %s limits the characters taken, on
** integers gives the minimum digit count.  Unknown conversions are copied.
** fmt_str/fmt_vstr return the length the whole output would have had (like
** C99 snprintf): a result >= n means it was truncated.
*/
#include "fmt.h"
#include "fx.h"
#include "plat.h"

#define FMT_LINE 1024        /* fmt_err/fmt_out: longest line, with NUL */
#define FMT_MAXFRAC 20       /* most %F fraction digits                 */
#define FMT_MAXPREC 24       /* most integer digits (fits tmp below)    */

/* Output sink: the buffer, its size, and how much has been produced. */
typedef struct fmt_sink {
  char *buf;          /* destination, may be NULL when n <= 0         */
  int n;              /* size of buf including the NUL                */
  int len;            /* characters produced so far (even if dropped) */
} fmt_sink;

/* Parsed conversion spec. */
typedef struct fmt_spec {
  int left;           /* '-' flag                                      */
  int zero;           /* '0' flag                                      */
  int width;          /* minimum field width                           */
  int prec;           /* precision, -1 when none given                 */
} fmt_spec;

static void put(fmt_sink *k, char c)
{
  if (k->len < k->n - 1) k->buf[k->len] = c;
  k->len++;
}

static void pad(fmt_sink *k, char c, int count)
{
  while (count-- > 0) put(k, c);
}

/* One field: sign (may be empty), then digits, padded to the width. Zero
** padding goes between the sign and the digits, as printf does. */
static void field(fmt_sink *k, const fmt_spec *sp, const char *sign,
                  const char *s, int slen)
{
  int sl = 0, fill, i;
  while (sign[sl] != '\0') sl++;
  fill = sp->width - sl - slen;
  if (!sp->left && !sp->zero) pad(k, ' ', fill);
  for (i = 0; i < sl; i++) put(k, sign[i]);
  if (!sp->left && sp->zero) pad(k, '0', fill);
  for (i = 0; i < slen; i++) put(k, s[i]);
  if (sp->left) pad(k, ' ', fill);
}

/* Digits of an unsigned long in base 10 or 16, at least prec of them,
** written backwards from the end of tmp; returns the start. */
static char *udigits(char *end, unsigned long v, unsigned base, int upper,
                     int prec)
{
  const char *dig = upper ? "0123456789ABCDEF" : "0123456789abcdef";
  char *p = end;
  int nd = 0;
  while (v != 0 || nd < prec) {
    *--p = dig[v % base];
    v /= base;
    nd++;
  }
  return p;
}

/* %F: a 16.16 value to [-]int.frac with nd fraction digits, rounded to
** nearest with ties to even.  The fraction is exact in 16 decimal digits:
** each step multiplies the remaining fraction (< 2^16) by 10.  Returns the
** length written into out (which must hold 6 + 1 + FMT_MAXFRAC chars). */
static int fxdigits(char *out, unsigned long m, int nd)
{
  unsigned long ip = (m >> 16) & 0xFFFFUL, fr = m & 0xFFFFUL;
  char fd[FMT_MAXFRAC];
  char tmp[8];
  char *p;
  int i, len = 0, up, last;
  for (i = 0; i < nd; i++) {
    fr *= 10;
    fd[i] = (char)('0' + (fr >> 16));
    fr &= 0xFFFFUL;
  }
  last = nd > 0 ? fd[nd - 1] - '0' : (int)(ip & 1UL);
  up = fr > 0x8000UL || (fr == 0x8000UL && (last & 1));
  for (i = nd - 1; up && i >= 0; i--) {
    if (fd[i] == '9') fd[i] = '0';
    else { fd[i]++; up = 0; }
  }
  if (up) ip++;
  p = udigits(tmp + sizeof tmp, ip, 10, 0, 1);
  while (p < tmp + sizeof tmp) out[len++] = *p++;
  if (nd > 0) {
    out[len++] = '.';
    for (i = 0; i < nd; i++) out[len++] = fd[i];
  }
  return len;
}

/* Flags, width, precision and 'l' of a conversion, f just after its
** '%'.  A '*' width or precision is only noted (*wstar, *pstar; the
** caller takes them from the arguments, in that order).  Returns f at the
** conversion letter. */
static const char *spec_parse(const char *f, fmt_spec *sp, int *wstar, int *pstar,
                              int *lng)
{
  sp->left = sp->zero = sp->width = 0;
  sp->prec = -1;
  *wstar = *pstar = *lng = 0;
  for (;; f++) {
    if (*f == '-') sp->left = 1;
    else if (*f == '0') sp->zero = 1;
    else break;
  }
  if (*f == '*') { *wstar = 1; f++; }
  else while (*f >= '0' && *f <= '9') {
    if (sp->width < 10000) sp->width = sp->width * 10 + (*f - '0');
    f++;
  }
  if (*f == '.') {
    f++;
    sp->prec = 0;
    if (*f == '*') { *pstar = 1; f++; }
    else while (*f >= '0' && *f <= '9') {
      if (sp->prec < 10000) sp->prec = sp->prec * 10 + (*f - '0');
      f++;
    }
  }
  if (*f == 'l') { *lng = 1; f++; }
  return f;
}

static void conv_s(fmt_sink *k, fmt_spec *sp, const char *s)
{
  int sl = 0;
  if (s == 0) s = "(null)";
  while (s[sl] != '\0' && (sp->prec < 0 || sl < sp->prec)) sl++;
  sp->zero = 0;
  field(k, sp, "", s, sl);
}

/* %d (neg: v is minus the magnitude m), %u, %x and %X (upper), at least
** ipr digits. */
static void conv_int(fmt_sink *k, fmt_spec *sp, int neg, unsigned long m,
                     unsigned base, int upper, int ipr)
{
  char tmp[32];
  char *end = tmp + sizeof tmp, *p;
  if (sp->prec >= 0) sp->zero = 0;
  p = udigits(end, m, base, upper, ipr);
  field(k, sp, neg ? "-" : "", p, (int)(end - p));
}

static void conv_fx(fmt_sink *k, const fmt_spec *sp, fx v)
{
  char tmp[32];
  unsigned long m = v < 0 ? 0UL - (unsigned long)v : (unsigned long)v;
  int nd = sp->prec < 0 ? 4 : sp->prec > FMT_MAXFRAC ? FMT_MAXFRAC : sp->prec;
  int len = fxdigits(tmp, m & 0xFFFFFFFFUL, nd);
  field(k, sp, v < 0 ? "-" : "", tmp, len);
}

/* Formats f with the arguments ap into buf (n bytes, always NUL-ended
** when n > 0).  Returns the untruncated length. */
int fmt_vstr(char *buf, int n, const char *f, va_list ap)
{
  fmt_sink k;
  k.buf = buf;
  k.n = n > 0 && buf != 0 ? n : 0;
  k.len = 0;
  while (*f != '\0') {
    fmt_spec sp;
    int lng, ipr, wstar, pstar;
    char c;
    const char *start = f;
    if (*f != '%') { put(&k, *f++); continue; }
    f = spec_parse(f + 1, &sp, &wstar, &pstar, &lng);
    if (wstar) {
      sp.width = va_arg(ap, int);
      if (sp.width < 0) {
        sp.left = 1;
        sp.width = sp.width < -10000 ? 10000 : -sp.width;
      }
    }
    if (pstar) sp.prec = va_arg(ap, int);
    ipr = sp.prec < 0 ? 1 : sp.prec > FMT_MAXPREC ? FMT_MAXPREC : sp.prec;
    switch (*f) {
    case 's':
      conv_s(&k, &sp, va_arg(ap, const char *));
      break;
    case 'c':
      c = (char)va_arg(ap, int);
      sp.zero = 0;
      field(&k, &sp, "", &c, 1);
      break;
    case 'd': case 'i': {
      long v = lng ? va_arg(ap, long) : (long)va_arg(ap, int);
      conv_int(&k, &sp, v < 0, v < 0 ? 0UL - (unsigned long)v : (unsigned long)v, 10U, 0,
               ipr);
      break;
    }
    case 'u': case 'x': case 'X':
      conv_int(&k, &sp, 0, lng ? va_arg(ap, unsigned long)
                               : (unsigned long)va_arg(ap, unsigned int),
               *f == 'u' ? 10U : 16U, *f == 'X', ipr);
      break;
    case 'F': case 'f':
      conv_fx(&k, &sp, va_arg(ap, fx));
      break;
    case '%':
      put(&k, '%');
      break;
    default:                      /* unknown or truncated: copy as is */
      while (start < f) put(&k, *start++);
      if (*f == '\0') continue;
      put(&k, *f);
      break;
    }
    f++;
  }
  if (k.n > 0) k.buf[k.len < k.n ? k.len : k.n - 1] = '\0';
  return k.len;
}

int fmt_str(char *buf, int n, const char *f, ...)
{
  va_list ap;
  int r;
  va_start(ap, f);
  r = fmt_vstr(buf, n, f, ap);
  va_end(ap);
  return r;
}

/* A formatted line (truncated at FMT_LINE - 1) to a console stream. */
static void fmt_line(void (*sink)(const char *), const char *f, va_list ap)
{
  char line[FMT_LINE];
  fmt_vstr(line, (int)sizeof line, f, ap);
  sink(line);
}

void fmt_err(const char *f, ...)
{
  va_list ap;
  va_start(ap, f);
  fmt_line(plat_err, f, ap);
  va_end(ap);
}

void fmt_out(const char *f, ...)
{
  va_list ap;
  va_start(ap, f);
  fmt_line(plat_out, f, ap);
  va_end(ap);
}
