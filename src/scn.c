/*
** scn.c -- the scene reader (scn_*): NFF plus zbem's statements, read into
** the canonical box of scn.h.
**
** The text is read twice, by tokens (never by lines; '#' starts a comment):
**   pass 1 checks every statement, counts what must be stored and estimates
**          the largest magnitude of any length (apx: 31-bit mantissa and a
**          binary exponent); from it geo_log2 = the least g such that
**          max * 2^-g <= 32.
**   pass 2 converts every length exactly as round(value * 2^(16 - g)) and
**          stores everything in arrays allocated once with pass 1's counts.
** Then the radiometric scale rad_log2 is chosen (the brightest light, the
** background and the ambient at most 16 internal units) and intensities are
** converted, exactly from their decimal text.
**
** Decimal -> fixed point: a number is digits D and a decimal exponent E;
** round(D * 10^E * 2^k) is computed as a quotient of two small bignums
** (16-bit limbs in zb_u32) with round to nearest, ties to even.  Digits far
** below the last binary place that matters are folded into one sticky
** digit, which keeps the result exact for any length of text (see
** dec_big).  No floating point anywhere.
**
** NFF light mapping: 'l x y z [r g b]' is a point light of radiant
** intensity I = pi * c * D^2, D = |light - at|, c = the colour given or, when
** absent, 1/(2 sqrt(N)) grey for the N 'l' lights of the file (SPD README).
** A Lambertian surface at 'at' facing the light then receives E = pi * c and
** shows radiance albedo * c, the brightness the SPD author intended.
** 'light x y z r g b' gives I in W/sr directly.
*/
#include "scn.h"
#include "plat.h"
#include "fmt.h"

#define SCN_MAX_POLYV  100000L   /* vertices of one polygon                 */
#define SCN_MAX_VERTS  2000000L  /* vertices of a scene                     */
#define SCN_MAX_PRIMS  1000000L  /* primitives of a scene                   */
#define SCN_MAX_MATS   1000000L  /* materials of a scene                    */
#define SCN_MAX_LIGHTS 10000L    /* lights of a scene                       */
#define SCN_MAX_FILE   (64L * 1024L * 1024L)  /* longest scene file, bytes  */
#define SCN_GEO_MIN  (-40)       /* geo_log2 range                          */
#define SCN_GEO_MAX  40
#define SCN_RAD_MIN  (-100)      /* rad_log2 range                          */
#define SCN_RAD_MAX  100
#define SCN_APX_L    60          /* |decimal exponent| the estimates handle */
#define SCN_PI30     3373259426UL /* round(pi * 2^30)                       */

/* ------------------------------------------------------------------ */
/* Bignums: little-endian 16-bit limbs held in zb_u32 (room for carries). */

#define BIG_N 72                 /* limbs: 1152 bits, enough for |k| <= 200 */

typedef struct big {
  zb_u32 d[BIG_N];     /* limbs, d[0] least significant, each < 2^16   */
  int n;               /* limbs in use; d[n-1] != 0 (0: the value 0)   */
} big;

/* ** a = v (any 32-bit value). */
static void big_set(big *a, zb_u32 v)
{
  a->d[0] = v & 0xFFFFU;
  a->d[1] = (v >> 16) & 0xFFFFU;
  a->n = a->d[1] ? 2 : (a->d[0] ? 1 : 0);
}

/* ** a = b, copying only the limbs in use. */
static void big_copy(big *a, const big *b)
{
  int i;
  for (i = 0; i < b->n; i++) a->d[i] = b->d[i];
  a->n = b->n;
}

/* ** a = a * m + c for m, c < 2^16; 0 when the result needs more limbs. */
static int big_muladd(big *a, zb_u32 m, zb_u32 c)
{
  int i;
  for (i = 0; i < a->n; i++) {
    zb_u32 t = a->d[i] * m + c;           /* <= (2^16-1)^2 + 2^16-1 < 2^32 */
    a->d[i] = t & 0xFFFFU;
    c = t >> 16;
  }
  if (c) {
    if (a->n >= BIG_N) return 0;
    a->d[a->n++] = c;
  }
  return 1;
}

/* ** r = a * b (r distinct from a and b); 0 on capacity overflow. */
static int big_mul(big *r, const big *a, const big *b)
{
  int i, j, n = a->n + b->n;
  if (a->n == 0 || b->n == 0) { r->n = 0; return 1; }
  if (n > BIG_N) return 0;
  for (i = 0; i < n; i++) r->d[i] = 0;
  for (i = 0; i < a->n; i++) {
    zb_u32 c = 0;
    for (j = 0; j < b->n; j++) {
      zb_u32 t = r->d[i + j] + a->d[i] * b->d[j] + c;  /* <= 2^32 - 1 */
      r->d[i + j] = t & 0xFFFFU;
      c = t >> 16;
    }
    r->d[i + b->n] = c;
  }
  while (n > 0 && r->d[n - 1] == 0) n--;
  r->n = n;
  return 1;
}

/* ** a = a + b; 0 on capacity overflow. */
static int big_add(big *a, const big *b)
{
  int i, n = a->n > b->n ? a->n : b->n;
  zb_u32 c = 0;
  for (i = 0; i < n; i++) {
    zb_u32 t = (i < a->n ? a->d[i] : 0) + (i < b->n ? b->d[i] : 0) + c;
    a->d[i] = t & 0xFFFFU;
    c = t >> 16;
  }
  a->n = n;
  if (c) {
    if (n >= BIG_N) return 0;
    a->d[a->n++] = c;
  }
  return 1;
}

/* ** a = a * 2^s, s >= 0; 0 on capacity overflow. */
static int big_shl(big *a, long s)
{
  int w, b, i, n;
  if (a->n == 0) return 1;
  if (s > 16L * BIG_N) return 0;
  w = (int)(s / 16); b = (int)(s % 16);
  n = a->n + w + 1;
  if (n > BIG_N) {
    if (n - 1 > BIG_N) return 0;
    if (b != 0 && (a->d[a->n - 1] >> (16 - b)) != 0) return 0;
    n = BIG_N;
  }
  for (i = n - 1; i >= 0; i--) {
    int j = i - w;                         /* source limb */
    zb_u32 hi = (j >= 0 && j < a->n) ? a->d[j] : 0;
    zb_u32 lo = (j - 1 >= 0 && j - 1 < a->n) ? a->d[j - 1] : 0;
    a->d[i] = b ? (((hi << b) | (lo >> (16 - b))) & 0xFFFFU) : hi;
  }
  while (n > 0 && a->d[n - 1] == 0) n--;
  a->n = n;
  return 1;
}

/* ** a = floor(a / 2). */
static void big_shr1(big *a)
{
  int i;
  for (i = 0; i < a->n; i++)
    a->d[i] = (a->d[i] >> 1) | ((i + 1 < a->n ? a->d[i + 1] & 1U : 0) << 15);
  while (a->n > 0 && a->d[a->n - 1] == 0) a->n--;
}

/* ** Sign of a - b. */
static int big_cmp(const big *a, const big *b)
{
  int i;
  if (a->n != b->n) return a->n < b->n ? -1 : 1;
  for (i = a->n - 1; i >= 0; i--)
    if (a->d[i] != b->d[i]) return a->d[i] < b->d[i] ? -1 : 1;
  return 0;
}

/* ** a = a - b, where a >= b. */
static void big_sub(big *a, const big *b)
{
  int i;
  zb_u32 br = 0;
  for (i = 0; i < a->n; i++) {
    zb_u32 s = (i < b->n ? b->d[i] : 0) + br;
    if (a->d[i] >= s) { a->d[i] -= s; br = 0; }
    else { a->d[i] = a->d[i] + 0x10000UL - s; br = 1; }
  }
  while (a->n > 0 && a->d[a->n - 1] == 0) a->n--;
}

/* ** Number of significant bits (0 for 0). */
static long big_bits(const big *a)
{
  long b;
  zb_u32 t;
  if (a->n == 0) return 0;
  b = 16L * (a->n - 1);
  for (t = a->d[a->n - 1]; t; t >>= 1) b++;
  return b;
}

/* ** a = a * 5^e, e >= 0, six factors of 5 (15625 < 2^16) at a time. */
static int big_mul5(big *a, long e)
{
  static const zb_u32 p5[6] = { 1, 5, 25, 125, 625, 3125 };
  for (; e >= 6; e -= 6)
    if (!big_muladd(a, 15625U, 0)) return 0;
  return big_muladd(a, p5[e], 0);
}

/* ** *q = round(N / Q), ties to even; 0 if the quotient is >= 2^32.  N is
** destroyed.  A divisor of one limb takes the short path (digit by digit);
** otherwise binary long division of the 32 quotient bits. */
static int big_div(big *N, const big *Q, zb_u32 *q)
{
  zb_u32 v = 0, rem2;
  int i, up;
  if (Q->n == 1) {
    zb_u32 d = Q->d[0], r = 0;
    for (i = N->n - 1; i >= 0; i--) {
      zb_u32 t = (r << 16) | N->d[i];     /* r < d < 2^16: t < 2^32 */
      zb_u32 ql = t / d;
      r = t % d;
      if (i >= 2 && ql) return 0;
      if (i == 1) v = ql << 16;
      if (i == 0) v |= ql;
    }
    rem2 = 2 * r;
    up = rem2 > d || (rem2 == d && (v & 1U));
  } else {
    big T;
    int c;
    big_copy(&T, Q);
    if (!big_shl(&T, 32)) return 0;
    if (big_cmp(N, &T) >= 0) return 0;
    for (i = 31; i >= 0; i--) {
      big_shr1(&T);
      if (big_cmp(N, &T) >= 0) {
        big_sub(N, &T);
        v |= (zb_u32)1 << i;
      }
    }
    if (!big_shl(N, 1)) return 0;
    c = big_cmp(N, Q);
    up = c > 0 || (c == 0 && (v & 1U));
  }
  if (up) {
    if (v == 0xFFFFFFFFUL) return 0;
    v++;
  }
  *q = v;
  return 1;
}

/* ** *q = round(D * M * 10^e10 * 2^k) (M may be NULL: 1); 0 if >= 2^32 or
** past the bignum capacity.  10^e = 5^e 2^e: the twos join k. */
static int num_core(const big *D, const big *M, long e10, long k, zb_u32 *q)
{
  big N, Q;
  long K = e10 + k;
  if (e10 > 2000 || e10 < -2000 || K > 4000 || K < -4000) return 0;
  if (M) {
    if (!big_mul(&N, D, M)) return 0;
  } else {
    big_copy(&N, D);
  }
  if (N.n == 0) { *q = 0; return 1; }
  big_set(&Q, 1);
  if (e10 > 0 ? !big_mul5(&N, e10) : !big_mul5(&Q, -e10)) return 0;
  if (K > 0 ? !big_shl(&N, K) : !big_shl(&Q, -K)) return 0;
  return big_div(&N, &Q, q);
}

/* ------------------------------------------------------------------ */
/* Decimal numbers. */

typedef struct scn_dec {
  const char *s;       /* the token                                     */
  long n;              /* its length                                    */
  long line;           /* its line                                      */
  long m0, m1;         /* mantissa characters s[m0..m1) (digits, '.')   */
  long ip;             /* digits before the point                       */
  long ex;             /* exponent after 'e', clamped to +-1000000      */
  long L;              /* 10^L <= |value| < 10^(L+1), clamped +-2000000 */
  int neg;             /* leading '-'                                   */
  int zero;            /* every digit is 0                              */
} scn_dec;

static int is_digit(int c) { return c >= '0' && c <= '9'; }

/* ** Parses the N characters at S as a decimal number into d; 0 if they are
** not one ([+-] digits [. digits] [e|E [+-] digits], a digit somewhere in
** the mantissa). */
static int dec_parse(const char *s, long n, scn_dec *d)
{
  long i = 0, nd = 0, j0 = -1;
  int point = 0;
  d->s = s; d->n = n; d->neg = 0; d->ex = 0; d->ip = 0;
  if (i < n && (s[i] == '+' || s[i] == '-')) d->neg = s[i++] == '-';
  d->m0 = i;
  for (; i < n; i++) {
    if (is_digit((unsigned char)s[i])) {
      if (j0 < 0 && s[i] != '0') j0 = nd;
      nd++;
      if (!point) d->ip++;
    } else if (s[i] == '.' && !point) {
      point = 1;
    } else {
      break;
    }
  }
  d->m1 = i;
  if (nd == 0) return 0;
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    int eneg = 0, got = 0;
    i++;
    if (i < n && (s[i] == '+' || s[i] == '-')) eneg = s[i++] == '-';
    for (; i < n && is_digit((unsigned char)s[i]); i++) {
      got = 1;
      if (d->ex < 1000000L) d->ex = d->ex * 10 + (s[i] - '0');
    }
    if (!got) return 0;
    if (d->ex > 1000000L) d->ex = 1000000L;
    if (eneg) d->ex = -d->ex;
  }
  if (i != n) return 0;
  d->zero = j0 < 0;
  d->L = 0;
  if (!d->zero) {
    long ip = d->ip > 1000000L ? 1000000L : d->ip;
    long j = j0 > 1000000L ? 1000000L : j0;
    d->L = ip - 1 - j + d->ex;
  }
  return 1;
}

/* ** Whether the value of d is an integer (no nonzero digit below 10^0). */
static int dec_is_int(const scn_dec *d)
{
  long i, j = 0;
  for (i = d->m0; i < d->m1; i++) {
    if (d->s[i] == '.') continue;
    if (d->s[i] != '0' && d->ip - 1 - j + d->ex < 0) return 0;
    j++;
  }
  return 1;
}

/* ** Digits of d (times 10^esh) as D * 10^*e10: every digit at a position
** >= cut exactly; the digits below, if any is nonzero, become one sticky
** digit 1 at position cut - 1.  Exact for rounding when cut is below
** every place where a rounding boundary can have a nonzero digit. */
static int dec_big(const scn_dec *d, long esh, long cut, big *D, long *e10)
{
  long i, j = 0, pos, last = cut;
  int sticky = 0, started = 0;
  D->n = 0;
  for (i = d->m0; i < d->m1; i++) {
    int c = d->s[i];
    if (c == '.') continue;
    pos = d->ip - 1 - j + d->ex + esh;
    j++;
    if (!started && c == '0') continue;
    started = 1;
    if (pos >= cut) {
      if (!big_muladd(D, 10, (zb_u32)(c - '0'))) return 0;
      last = pos;
    } else if (c != '0') {
      sticky = 1;
      break;
    }
  }
  if (sticky) {
    if (D->n == 0) last = cut;
    if (!big_muladd(D, 10, 1)) return 0;
    last--;
  }
  *e10 = last;
  return 1;
}

/* ** Lower and upper bounds of x log2(10) for |x| <= 2000000 (integers). */
static long lg_lo(long x)
{
  return x >= 0 ? x / 1000 * 3321 + x % 1000 * 3321 / 1000
                : -((-x) / 1000 * 3322 + (-x) % 1000 * 3322 / 1000) - 1;
}
static long lg_hi(long x)
{
  return x >= 0 ? x / 1000 * 3322 + x % 1000 * 3322 / 1000 + 1
                : -((-x) / 1000 * 3321 + (-x) % 1000 * 3321 / 1000);
}

/* ** *q = round(|d| * 10^esh * M * 2^k), M NULL for 1; 0 if >= 2^32.
** Magnitudes far outside the range are decided from the decimal exponent
** alone, which bounds the bignum sizes. */
static int dec_mag(const scn_dec *d, long esh, const big *M, long k,
                   zb_u32 *q)
{
  big D;
  long L, mb, cut, e10;
  if (d->zero || (M && M->n == 0)) { *q = 0; return 1; }
  L = d->L + esh;
  mb = M ? big_bits(M) : 1;
  if (L > 100000L || lg_lo(L) + mb - 1 + k >= 32) return 0;
  if (L < -100000L || lg_hi(L + 1) + mb + k <= -2) { *q = 0; return 1; }
  if (M) cut = -(k + mb + 40);       /* products: 2^-130 relative, see doc */
  else cut = -(k + 2);               /* ties have no digit below -(k+1)  */
  if (cut > -1) cut = -1;
  if (!dec_big(d, esh, cut, &D, &e10)) return 0;
  return num_core(&D, M, e10, k, q);
}

/* ** Signed: *out = round(d * 10^esh * M * 2^k) within +-(2^31 - 1). */
static int dec_conv(const scn_dec *d, long esh, const big *M, long k, fx *out)
{
  zb_u32 q;
  if (!dec_mag(d, esh, M, k, &q) || q > 0x7FFFFFFFUL) return 0;
  *out = d->neg ? -(fx)q : (fx)q;
  return 1;
}

int scn_num(const char *s, long n, int k, fx *out)
{
  scn_dec d;
  if (s == 0 || n <= 0 || !dec_parse(s, n, &d)) return 0;
  return dec_conv(&d, 0, 0, k, out);
}

/* ------------------------------------------------------------------ */
/* Estimates: m * 2^e with m = 0 or 2^30 <= m < 2^31 (truncating). */

typedef struct apx { zb_u32 m; long e; } apx;

static apx apx_make(zb_u32 m, long e)
{
  apx a;
  if (m == 0) { a.m = 0; a.e = 0; return a; }
  while (m >= 0x80000000UL) { m >>= 1; e++; }
  while (m < 0x40000000UL) { m <<= 1; e--; }
  a.m = m; a.e = e;
  return a;
}

static apx apx_add(apx a, apx b)
{
  long s;
  if (a.m == 0) return b;
  if (b.m == 0) return a;
  if (a.e < b.e) { apx t = a; a = b; b = t; }
  s = a.e - b.e;
  return apx_make(a.m + (s >= 31 ? 0 : b.m >> s), a.e);
}

static int apx_less(apx a, apx b)
{
  if (a.m == 0 || b.m == 0) return b.m != 0;
  if (a.e != b.e) return a.e < b.e;
  return a.m < b.m;
}

static apx apx_max(apx a, apx b) { return apx_less(a, b) ? b : a; }

static apx apx_mul(apx a, apx b)
{
  if (a.m == 0 || b.m == 0) return apx_make(0, 0);
  return apx_make((a.m >> 15) * (b.m >> 15), a.e + b.e + 30);
}

/* ** |d| as an estimate; 0 if it is beyond 10^SCN_APX_L. */
static int apx_dec(const scn_dec *d, apx *a)
{
  long k;
  int i;
  zb_u32 q;
  *a = apx_make(0, 0);
  if (d->zero || d->L < -SCN_APX_L) return 1;
  if (d->L > SCN_APX_L) return 0;
  k = 28 - lg_lo(d->L);
  for (i = 0; i < 4; i++, k -= 4)
    if (dec_mag(d, 0, 0, k, &q)) { *a = apx_make(q, -k); return 1; }
  return 0;
}

/* ** The least n with a <= 2^n (a > 0). */
static long apx_log2up(apx a)
{
  return a.m == 0x40000000UL ? a.e + 30 : a.e + 31;
}

/* ------------------------------------------------------------------ */
/* The reader. */

typedef struct scn_lst {    /* a light's intensity text, kept for the end */
  scn_dec c[3];             /* r g b (when has)                          */
  int has;                  /* colour or intensity given                 */
  int nff;                  /* 1: NFF 'l', 0: zbem 'light'               */
} scn_lst;

typedef struct rd {
  scn_scene *s;
  const char *name;         /* file name for messages                    */
  const char *t;            /* text                                      */
  long len;                 /* its length                                */
  long pos, line;           /* scanner position, its line                */
  long tk, tn, tl;          /* lookahead token: start, length (0: end), line */
  long prevline;            /* line of the last token consumed           */
  long kk, kn, kl;          /* keyword of the current statement          */
  char *err; int nerr;      /* message buffer                            */
  int failed;
  int pass;                 /* 1: check, count, measure; 2: store        */
  int g, r;                 /* geo_log2, rad_log2                        */
  apx maxlen;               /* pass 1: largest length                    */
  long nstmt, nmat, nlight, nnff, nprim, nvert;
  int view, hither_given;
  int bg_given, am_given;
  scn_dec bgd[3], amd[3];   /* background and ambient text               */
  scn_lst *ls;              /* pass 2: per light                         */
} rd;

static const char *const scn_kw[] = {
  "v", "b", "l", "f", "c", "s", "p", "pp", "light", "ambient", "exposure",
  "dish", "cap", "effects", "quality", 0
};

static int is_ws(int c)
{
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' ||
         c == '\v';
}

/* ** Finds the next token from pos: skips blanks and '#' comments. */
static void rd_scan(rd *r)
{
  const unsigned char *t = (const unsigned char *)r->t;
  for (;;) {
    while (r->pos < r->len && is_ws(t[r->pos])) {
      if (t[r->pos] == '\n') r->line++;
      r->pos++;
    }
    if (r->pos < r->len && t[r->pos] == '#') {
      while (r->pos < r->len && t[r->pos] != '\n') r->pos++;
      continue;
    }
    break;
  }
  r->tk = r->pos;
  r->tl = r->line;
  while (r->pos < r->len && !is_ws(t[r->pos]) && t[r->pos] != '#') r->pos++;
  r->tn = r->pos - r->tk;
}

static void rd_next(rd *r)
{
  r->prevline = r->tl;
  rd_scan(r);
}

/* ** Whether the lookahead token is the word w. */
static int tok_is(const rd *r, const char *w)
{
  long i;
  for (i = 0; i < r->tn; i++)
    if (w[i] == '\0' || w[i] != r->t[r->tk + i]) return 0;
  return w[i] == '\0';
}

static int tok_kw(const rd *r)
{
  int i;
  for (i = 0; scn_kw[i]; i++)
    if (tok_is(r, scn_kw[i])) return 1;
  return 0;
}

/* ** A token made printable and short for a message. */
static void tok_show(char *b, const char *s, long n)
{
  long i, m;
  if (n < 0) n = 0;
  m = n > 24 ? 24 : n;
  if (n == 0) {
    const char *e = "<eof>";
    for (i = 0; e[i]; i++) b[i] = e[i];
    b[i] = '\0';
    return;
  }
  for (i = 0; i < m; i++) {
    unsigned char c = (unsigned char)s[i];
    b[i] = (c < 32 || c > 126 || c == '\'') ? '?' : (char)c;
  }
  if (m < n) { b[m++] = '.'; b[m++] = '.'; b[m++] = '.'; }
  b[m] = '\0';
}

/* ** Records the first error: "FILE:LINE: msg near 'token'". */
static int rd_fail_at(rd *r, const char *msg, const char *s, long n,
                      long line)
{
  char show[32];
  if (r->failed) return 0;
  r->failed = 1;
  if (n == 0 && r->prevline > 0) line = r->prevline;
  tok_show(show, s, n);
  if (r->err && r->nerr > 0)
    fmt_str(r->err, r->nerr, "%s:%ld: %s near '%s'", r->name, line, msg,
            show);
  return 0;
}

static int rd_fail(rd *r, const char *msg)
{
  return rd_fail_at(r, msg, r->t + r->tk, r->tn, r->tl);
}

static int rd_fail_kw(rd *r, const char *msg)
{
  return rd_fail_at(r, msg, r->t + r->kk, r->kn, r->kl);
}

static int rd_fail_dec(rd *r, const char *msg, const scn_dec *d)
{
  return rd_fail_at(r, msg, d->s, d->n, d->line);
}

/* ** The lookahead must be a number: parse it into d and consume it. */
static int rd_dec(rd *r, scn_dec *d)
{
  if (r->tn == 0 || !dec_parse(r->t + r->tk, r->tn, d))
    return rd_fail(r, "expected a number");
  d->line = r->tl;
  rd_next(r);
  return 1;
}

/* ** A plain number as 16.16. */
static int rd_fx(rd *r, scn_dec *d, fx *v)
{
  if (!rd_dec(r, d)) return 0;
  if (!dec_conv(d, 0, 0, 16, v)) return rd_fail_dec(r, "number out of range", d);
  return 1;
}

/* ** A non-negative plain number as 16.16. */
static int rd_fxpos(rd *r, scn_dec *d, fx *v, const char *msg)
{
  if (!rd_fx(r, d, v)) return 0;
  if (d->neg && !d->zero) return rd_fail_dec(r, msg, d);
  return 1;
}

/* ** An integer in [lo, hi]; msg when outside. */
static int rd_int(rd *r, long lo, long hi, long *v, const char *msg)
{
  scn_dec d;
  fx x;
  if (!rd_dec(r, &d)) return 0;
  if (!dec_is_int(&d) || !dec_conv(&d, 0, 0, 0, &x) || x < lo || x > hi)
    return rd_fail_dec(r, msg, &d);
  *v = x;
  return 1;
}

/* ** A length: pass 1 its magnitude estimate into *a, pass 2 canonical. */
static int rd_len(rd *r, scn_dec *d, fx *v, apx *a)
{
  if (!rd_dec(r, d)) return 0;
  *a = apx_make(0, 0);
  *v = 0;
  if (r->pass == 1) {
    if (!apx_dec(d, a)) return rd_fail_dec(r, "number out of range", d);
  } else if (!dec_conv(d, 0, 0, 16 - r->g, v)) {
    return rd_fail_dec(r, "number out of range", d);
  }
  return 1;
}

/* ** A point: *a = the largest |component| (pass 1). */
static int rd_point(rd *r, v3 *p, apx *a)
{
  scn_dec d;
  apx ax, ay, az;
  if (!rd_len(r, &d, &p->x, &ax) || !rd_len(r, &d, &p->y, &ay) ||
      !rd_len(r, &d, &p->z, &az)) return 0;
  *a = apx_max(ax, apx_max(ay, az));
  return 1;
}

/* ** A direction, normalised: the components are converted exactly at the
** common scale that puts the largest near 2^12 (so tiny and huge vectors
** keep their precision), then v3_unit.  All zero: msg, near the keyword
** or (atnum) near the first component. */
static int rd_dir(rd *r, v3 *u, const char *msg, int atnum)
{
  scn_dec d[3];
  apx a[3], m;
  fx c[3];
  int i;
  for (i = 0; i < 3; i++) {
    if (!rd_dec(r, &d[i])) return 0;
    if (!apx_dec(&d[i], &a[i])) return rd_fail_dec(r, "number out of range", &d[i]);
  }
  m = apx_max(a[0], apx_max(a[1], a[2]));
  if (m.m == 0) return atnum ? rd_fail_dec(r, msg, &d[0]) : rd_fail_kw(r, msg);
  if (r->pass == 2) {
    for (i = 0; i < 3; i++)
      if (!dec_conv(&d[i], 0, 0, -3 - m.e, &c[i]))
        return rd_fail_dec(r, "number out of range", &d[i]);
    *u = v3_unit(v3_make(c[0], c[1], c[2]));
  }
  return 1;
}

static void rd_extent(rd *r, apx a)
{
  r->maxlen = apx_max(r->maxlen, a);
}

/* ** The material for a primitive: the last 'f', or a default white one
** (created once) when the file has none before it. */
static int rd_mat(rd *r)
{
  scn_scene *s = r->s;
  if (r->pass == 1) {
    if (r->nmat == 0) r->nmat = 1;
    return 0;
  }
  if (s->nmats == 0) {
    scn_mat *m = &s->mats[0];
    int i;
    for (i = 0; i < 3; i++) { m->kd[i] = FX_ONE; m->col[i] = FX_ONE; }
    m->ks = 0;
    m->shine = FX_INT(10000);
    m->line = (int)r->kl;
    s->nmats = 1;
  }
  return s->nmats - 1;
}

/* ** Counts one primitive in pass 1; in pass 2 returns a fresh slot. */
static scn_prim *rd_prim(rd *r, int kind)
{
  scn_prim *p;
  if (r->pass == 1) {
    if (++r->nprim > SCN_MAX_PRIMS) { rd_fail_kw(r, "too many primitives"); return 0; }
    rd_mat(r);
    return 0;
  }
  p = &r->s->prims[r->s->nprims++];
  p->kind = kind;
  p->mat = rd_mat(r);
  p->line = (int)r->kl;
  p->a = v3_make(0, 0, 0);
  p->b = p->a;
  p->ra = p->rb = 0;
  p->v0 = p->nv = 0;
  return p;
}

/* ** v: from, at, up, angle, hither, resolution in any order. */
static int st_view(rd *r)
{
  scn_scene *s = r->s;
  int from = 0, at = 0, up = 0;
  scn_dec d;
  apx a;
  v3 p;
  fx x;
  long w, h, vk = r->kk, vn = r->kn, vl = r->kl;
  r->view = 1;
  for (;;) {
    r->kk = r->tk; r->kn = r->tn; r->kl = r->tl;
    if (tok_is(r, "from")) {
      rd_next(r);
      if (!rd_point(r, &p, &a)) return 0;
      rd_extent(r, a);
      s->from = p; from = 1;
    } else if (tok_is(r, "at")) {
      rd_next(r);
      if (!rd_point(r, &p, &a)) return 0;
      rd_extent(r, a);
      s->at = p; at = 1;
    } else if (tok_is(r, "up")) {
      rd_next(r);
      if (!rd_dir(r, &p, "zero-length up vector", 0)) return 0;
      s->up = p; up = 1;
    } else if (tok_is(r, "angle")) {
      rd_next(r);
      if (!rd_fx(r, &d, &x)) return 0;
      if (x <= 0 || x >= FX_INT(180)) return rd_fail_dec(r, "angle out of range", &d);
      s->angle = x;
    } else if (tok_is(r, "hither")) {
      rd_next(r);
      if (!rd_len(r, &d, &x, &a)) return 0;
      if (d.neg && !d.zero) return rd_fail_dec(r, "negative hither", &d);
      rd_extent(r, a);
      s->hither = x;
      r->hither_given = !d.zero;
    } else if (tok_is(r, "resolution")) {
      rd_next(r);
      if (!rd_int(r, 1, ZB_MAX_RES, &w, "resolution out of range") ||
          !rd_int(r, 1, ZB_MAX_RES, &h, "resolution out of range")) return 0;
      s->resx = (int)w; s->resy = (int)h;
    } else {
      break;
    }
  }
  if (!from) return rd_fail(r, "view without 'from'");
  if (!at) return rd_fail(r, "view without 'at'");
  if (!up) s->up = v3_make(0, 0, FX_ONE);
  if (r->pass == 2) {
    v3 dir = v3_sub(s->at, s->from), c;
    if (dir.x == 0 && dir.y == 0 && dir.z == 0)
      return rd_fail_at(r, "'from' equals 'at'", r->t + vk, vn, vl);
    c = v3_cross(v3_unit(dir), s->up);
    if (c.x == 0 && c.y == 0 && c.z == 0)
      return rd_fail_at(r, "'up' parallel to the view direction", r->t + vk, vn, vl);
  }
  return 1;
}

/* ** Three radiometric numbers kept as text until rad_log2 is known. */
static int rd_rad3(rd *r, scn_dec *d)
{
  int i;
  apx a;
  for (i = 0; i < 3; i++) {
    if (!rd_dec(r, &d[i])) return 0;
    if (d[i].neg && !d[i].zero) return rd_fail_dec(r, "negative value", &d[i]);
    if (!apx_dec(&d[i], &a)) return rd_fail_dec(r, "number out of range", &d[i]);
  }
  return 1;
}

/* ** l x y z [r g b] (nff) and light x y z r g b. */
static int st_light(rd *r, int nff)
{
  scn_lst st;
  v3 p;
  apx a;
  if (!rd_point(r, &p, &a)) return 0;
  rd_extent(r, a);
  st.nff = nff;
  st.has = !nff || (r->tn > 0 && dec_parse(r->t + r->tk, r->tn, &st.c[0]));
  if (st.has && !rd_rad3(r, st.c)) return 0;
  if (r->pass == 1) {
    if (++r->nlight > SCN_MAX_LIGHTS) return rd_fail_kw(r, "too many lights");
    if (nff) r->nnff++;
  } else {
    scn_light *l = &r->s->lights[r->s->nlights];
    l->pos = p;
    l->I[0] = l->I[1] = l->I[2] = 0;
    l->line = (int)r->kl;
    r->ls[r->s->nlights++] = st;
  }
  return 1;
}

/* ** kd = Kd * c exactly rounded (the product of two decimals), in [0,1]. */
static int rd_kd(rd *r, const scn_dec *kd, const scn_dec *c, fx *out)
{
  big M;
  long e10;
  fx v;
  if (kd->zero || c->zero) { *out = 0; return 1; }
  if (c->L > SCN_APX_L || c->L < -SCN_APX_L) { *out = c->L > 0 ? FX_ONE : 0; return 1; }
  if (!dec_big(c, 0, c->L - 30, &M, &e10)) return rd_fail_dec(r, "number out of range", c);
  if (!dec_conv(kd, e10, &M, 16, &v) || v > FX_ONE) v = FX_ONE;
  *out = v;
  return 1;
}

/* ** f r g b Kd Ks Shine T ior. */
static int st_mat(rd *r)
{
  scn_dec c[3], kd, ks, sh, t, ior;
  fx col[3], x, kx, shine;
  int i;
  for (i = 0; i < 3; i++)
    if (!rd_fxpos(r, &c[i], &col[i], "negative colour")) return 0;
  if (!rd_fxpos(r, &kd, &x, "negative Kd") || !rd_fxpos(r, &ks, &kx, "negative Ks"))
    return 0;
  if (!rd_dec(r, &sh)) return 0;
  if (sh.neg && !sh.zero) return rd_fail_dec(r, "negative shine", &sh);
  if (!dec_conv(&sh, 0, 0, 16, &shine) || shine > FX_INT(10000))
    shine = FX_INT(10000);
  if (!rd_dec(r, &t) || !rd_dec(r, &ior)) return 0;
  if (r->pass == 1) {
    if (++r->nmat > SCN_MAX_MATS) return rd_fail_kw(r, "too many materials");
  } else {
    scn_mat *m = &r->s->mats[r->s->nmats];
    for (i = 0; i < 3; i++) {
      m->col[i] = col[i];
      if (!rd_kd(r, &kd, &c[i], &m->kd[i])) return 0;
    }
    m->ks = kx > FX_ONE ? FX_ONE : kx;
    m->shine = shine;
    m->line = (int)r->kl;
    r->s->nmats++;
    if (!t.zero && !t.neg) r->s->ntransparent++;
  }
  return 1;
}

/* ** s x y z r. */
static int st_sphere(rd *r)
{
  scn_dec d;
  v3 c;
  fx rad;
  apx a, ar;
  scn_prim *p;
  if (!rd_point(r, &c, &a) || !rd_len(r, &d, &rad, &ar)) return 0;
  if (d.zero) return rd_fail_dec(r, "sphere of radius 0", &d);
  rd_extent(r, apx_add(a, ar));
  p = rd_prim(r, SCN_SPHERE);
  if (p) { p->a = c; p->ra = rad; }
  return !r->failed;
}

/* ** c bx by bz br ax ay az ar. */
static int st_cone(rd *r)
{
  scn_dec d;
  v3 b, t;
  fx rb, rt;
  apx a1, a2, r1, r2;
  scn_prim *p;
  if (!rd_point(r, &b, &a1) || !rd_len(r, &d, &rb, &r1) ||
      !rd_point(r, &t, &a2) || !rd_len(r, &d, &rt, &r2)) return 0;
  rd_extent(r, apx_max(apx_add(a1, r1), apx_add(a2, r2)));
  if (r->pass == 2 && b.x == t.x && b.y == t.y && b.z == t.z)
    return rd_fail_kw(r, "cone of zero length");
  p = rd_prim(r, SCN_CONE);
  if (p) { p->a = b; p->b = t; p->ra = rb; p->rb = rt; }
  return !r->failed;
}

/* ** p n + n points, pp n + n (point, normal). */
static int st_poly(rd *r, int patch)
{
  scn_dec cnt;
  long n, i;
  scn_prim *p;
  apx a;
  v3 pt, nr;
  cnt.s = r->t + r->tk; cnt.n = r->tn; cnt.line = r->tl;
  if (!rd_int(r, 0, 0x7FFFFFFFL, &n, "bad vertex count")) return 0;
  if (n < 3) return rd_fail_dec(r, "polygon needs at least 3 vertices", &cnt);
  if (n > SCN_MAX_POLYV) return rd_fail_dec(r, "too many vertices in a polygon", &cnt);
  if (r->pass == 1) {
    r->nvert += n;
    if (r->nvert > SCN_MAX_VERTS) return rd_fail_dec(r, "too many vertices", &cnt);
  }
  p = rd_prim(r, patch ? SCN_PATCH : SCN_POLY);
  if (r->failed) return 0;
  if (p) { p->v0 = r->s->nverts; p->nv = (int)n; }
  for (i = 0; i < n; i++) {
    if (!rd_point(r, &pt, &a)) return 0;
    rd_extent(r, a);
    nr = v3_make(0, 0, 0);
    if (patch && !rd_dir(r, &nr, "zero-length normal", 1)) return 0;
    if (p) {
      scn_vert *v = &r->s->verts[r->s->nverts++];
      v->p = pt;
      v->n = nr;
    }
  }
  return 1;
}

/* ** dish vx vy vz ax ay az f r, cap vx vy vz ax ay az R r. */
static int st_mirror(rd *r, int cap)
{
  scn_dec df, dr;
  v3 v, ax;
  fx f, rim;
  apx a, af, ar;
  scn_prim *p;
  if (!rd_point(r, &v, &a) ||
      !rd_dir(r, &ax, cap ? "zero-length cap axis" : "zero-length dish axis", 0) ||
      !rd_len(r, &df, &f, &af)) return 0;
  if (cap && df.zero) return rd_fail_dec(r, "cap radius must not be 0", &df);
  if (!cap && (df.zero || df.neg))
    return rd_fail_dec(r, "focal length must be positive", &df);
  if (!rd_len(r, &dr, &rim, &ar)) return 0;
  if (dr.zero || dr.neg) return rd_fail_dec(r, "rim radius must be positive", &dr);
  if (cap && r->pass == 2 && rim > fx_abs(f))
    return rd_fail_dec(r, "rim radius larger than the sphere", &dr);
  rd_extent(r, apx_add(a, apx_add(af, ar)));
  p = rd_prim(r, cap ? SCN_CAP : SCN_DISH);
  if (p) { p->a = v; p->b = ax; p->ra = f; p->rb = rim; }
  return !r->failed;
}

/* ** Whether the n characters at s are the word w. */
static int span_is(const char *s, long n, const char *w)
{
  long i;
  for (i = 0; i < n; i++)
    if (w[i] == '\0' || w[i] != s[i]) return 0;
  return w[i] == '\0';
}

/* ** A quality knob KEY (kn characters) = V (vn characters): 0 ok, 1 unknown
** key, 2 bad value.  Integer knobs have ranges; the others take on/off
** (or 1/0), the palette ramps/median (or 0/1), planar exact/zem (1/0). */
static int q_set(scn_quality *q, const char *k, long kn, const char *v, long vn)
{
  /* the first NUMERIC keys take an integer in [lo, hi]; the others on/off
  ** (palette: ramps/median) */
  enum { NUMERIC = 5, PALETTE = 7, PLANAR = 8 };
  static const char *const names[] = {
    "shadow", "zem", "tess", "filter", "lpstep", "curv", "dither", "palette",
    "planar", 0
  };
  static const long lo[] = { 1, 1, 3, 0, 1 }, hi[] = { 4096, 1024, 1024, 8, 8 };
  int *field[9];
  int i, which = -1, on = -1;
  field[0] = &q->shadow; field[1] = &q->zem; field[2] = &q->tess;
  field[3] = &q->filter; field[4] = &q->lpstep; field[5] = &q->curv;
  field[6] = &q->dither; field[7] = &q->palette; field[8] = &q->planar;
  for (i = 0; names[i]; i++)
    if (span_is(k, kn, names[i])) { which = i; break; }
  if (which < 0) return 1;
  if (which < NUMERIC) {
    scn_dec d;
    fx x;
    if (vn <= 0 || !dec_parse(v, vn, &d) || !dec_is_int(&d) ||
        !dec_conv(&d, 0, 0, 0, &x) || x < lo[which] || x > hi[which]) return 2;
    *field[which] = (int)x;
    return 0;
  }
  if (which == PALETTE) {
    if (span_is(v, vn, "ramps")) on = 0;
    if (span_is(v, vn, "median")) on = 1;
  } else if (which == PLANAR) {
    if (span_is(v, vn, "zem")) on = 0;
    if (span_is(v, vn, "exact")) on = 1;
  } else {
    if (span_is(v, vn, "on")) on = 1;
    if (span_is(v, vn, "off")) on = 0;
  }
  if (span_is(v, vn, "0")) on = 0;
  if (span_is(v, vn, "1")) on = 1;
  if (on < 0) return 2;
  *field[which] = on;
  return 0;
}

/* ** quality key value ...: pairs until the next statement. */
static int st_quality(rd *r)
{
  int got = 0;
  while (r->tn > 0 && !tok_kw(r)) {
    long kk = r->tk, kn = r->tn, kl = r->tl;
    int c;
    rd_next(r);
    if (r->tn == 0) return rd_fail(r, "missing quality value");
    c = q_set(&r->s->q, r->t + kk, kn, r->t + r->tk, r->tn);
    if (c == 1) return rd_fail_at(r, "unknown quality key", r->t + kk, kn, kl);
    if (c == 2) return rd_fail(r, "bad quality value");
    rd_next(r);
    got = 1;
  }
  if (!got) return rd_fail(r, "missing quality key");
  return 1;
}

/* ** One effect word: its bits, or -1. */
static int fx_word(const char *w, long n)
{
  static const char *const names[] = {
    "shadows", "caustics", "reflections", "highlights", "all", "none", 0
  };
  static const int bits[] = {
    SCN_FX_SHADOWS, SCN_FX_CAUSTICS, SCN_FX_REFLECTIONS, SCN_FX_HIGHLIGHTS,
    SCN_FX_ALL, 0
  };
  int i;
  for (i = 0; names[i]; i++)
    if (span_is(w, n, names[i])) return bits[i];
  return -1;
}

/* ** effects word ...: words until the next statement. */
static int st_effects(rd *r)
{
  int got = 0, e = 0;
  while (r->tn > 0 && !tok_kw(r)) {
    int b = fx_word(r->t + r->tk, r->tn);
    if (b < 0) return rd_fail(r, "unknown effect");
    e |= b;
    got = 1;
    rd_next(r);
  }
  if (!got) return rd_fail(r, "missing effect");
  r->s->effects = e;
  r->s->effects_given = 1;
  return 1;
}

/* ** One statement at the lookahead. */
static int rd_stmt(rd *r)
{
  scn_scene *s = r->s;
  scn_dec d;
  fx x;
  r->kk = r->tk; r->kn = r->tn; r->kl = r->tl;
  r->nstmt++;
  if (tok_is(r, "v")) { rd_next(r); return st_view(r); }
  if (tok_is(r, "b")) {
    rd_next(r);
    r->bg_given = 1;
    return rd_rad3(r, r->bgd);
  }
  if (tok_is(r, "ambient")) {
    rd_next(r);
    r->am_given = 1;
    return rd_rad3(r, r->amd);
  }
  if (tok_is(r, "l")) { rd_next(r); return st_light(r, 1); }
  if (tok_is(r, "light")) { rd_next(r); return st_light(r, 0); }
  if (tok_is(r, "f")) { rd_next(r); return st_mat(r); }
  if (tok_is(r, "s")) { rd_next(r); return st_sphere(r); }
  if (tok_is(r, "c")) { rd_next(r); return st_cone(r); }
  if (tok_is(r, "p")) { rd_next(r); return st_poly(r, 0); }
  if (tok_is(r, "pp")) { rd_next(r); return st_poly(r, 1); }
  if (tok_is(r, "dish")) { rd_next(r); return st_mirror(r, 0); }
  if (tok_is(r, "cap")) { rd_next(r); return st_mirror(r, 1); }
  if (tok_is(r, "effects")) { rd_next(r); return st_effects(r); }
  if (tok_is(r, "quality")) { rd_next(r); return st_quality(r); }
  if (tok_is(r, "exposure")) {
    rd_next(r);
    if (!rd_fxpos(r, &d, &x, "negative exposure")) return 0;
    s->exposure = x;
    return 1;
  }
  if (dec_parse(r->t + r->tk, r->tn, &d))
    return rd_fail(r, "number where a statement was expected");
  return rd_fail(r, "unknown statement");
}

/* ** One pass over the whole text. */
static int rd_run(rd *r, int pass)
{
  r->pass = pass;
  r->pos = 0; r->line = 1; r->prevline = 1;
  r->nstmt = 0;
  rd_scan(r);
  while (r->tn > 0 && !r->failed) rd_stmt(r);
  return !r->failed;
}

/* ** Scene defaults (everything not in the file). */
static void scn_defaults(scn_scene *s)
{
  int i;
  s->from = s->at = v3_make(0, 0, 0);
  s->up = v3_make(0, 0, FX_ONE);
  s->angle = FX_INT(45);
  s->hither = 0;
  s->resx = s->resy = 256;
  for (i = 0; i < 3; i++) s->bg[i] = s->ambient[i] = 0;
  s->exposure = FX_ONE;
  s->effects = SCN_FX_ALL;
  s->effects_given = 0;
  s->q.shadow = ZB_DEF_SHADOW;
  s->q.zem = ZB_DEF_ZEM;
  s->q.tess = ZB_DEF_TESS;
  s->q.curv = 1;
  s->q.palette = 1;
  s->q.dither = 1;
  s->q.filter = ZB_DEF_FILTER;
  s->q.lpstep = ZB_DEF_LPSTEP;
  s->q.planar = 1;
  s->geo_log2 = s->rad_log2 = 0;
  s->ntransparent = 0;
  s->nmats = s->nlights = s->nprims = s->nverts = 0;
}

static void scn_init(scn_scene *s)
{
  s->mats = 0; s->lights = 0; s->prims = 0; s->verts = 0;
  s->oom = 0;
  scn_defaults(s);
}

/* ** An array of n elements of size sz (NULL for n = 0 is fine). */
static void *scn_array(long n, unsigned long sz, int *ok)
{
  void *p;
  if (n <= 0) return 0;
  p = plat_alloc((unsigned long)n * sz);
  if (!p) *ok = 0;
  return p;
}

/* ** D2 = |a - b|^2 exactly, in units of 2^-32 (coordinates 16.16). */
static int d2_big(v3 a, v3 b, big *D2)
{
  fx d[3];
  int i;
  d[0] = fx_sub(a.x, b.x); d[1] = fx_sub(a.y, b.y); d[2] = fx_sub(a.z, b.z);
  D2->n = 0;
  for (i = 0; i < 3; i++) {
    big t, u;
    zb_u32 m = d[i] < 0 ? (zb_u32)0 - (zb_u32)d[i] : (zb_u32)d[i];
    big_set(&t, m);
    if (!big_mul(&u, &t, &t) || !big_add(D2, &u)) return 0;
  }
  return 1;
}

/* ** The top 31 bits of a bignum as an estimate. */
static apx apx_big(const big *a)
{
  long b = big_bits(a), i, lo = b > 31 ? b - 31 : 0;
  zb_u32 m = 0;
  for (i = b - 1; i >= lo; i--)
    m = (m << 1) | ((a->d[i / 16] >> (i % 16)) & 1U);
  return apx_make(m, lo);
}

/* ** c30 ~ 2^30 / (2 sqrt(n)): the largest c with c^2 n <= 2^58. */
static zb_u32 grey30(long n)
{
  zb_u32 lo = 0, hi = 0x20000000UL;
  big lim;
  big_set(&lim, 1);
  big_shl(&lim, 58);
  while (lo < hi) {
    zb_u32 mid = lo + (hi - lo + 1) / 2;
    big t, u;
    big_set(&t, mid);
    big_mul(&u, &t, &t);
    big_muladd(&u, (zb_u32)n & 0xFFFFU, 0);   /* n <= SCN_MAX_LIGHTS */
    if (big_cmp(&u, &lim) <= 0) lo = mid; else hi = mid - 1;
  }
  return lo;
}

/* ** After pass 2: hither default, rad_log2 and every radiometric value.
** Internal value = real * 2^(16 - rad_log2) in 16.16, real intensities of
** 'light' at canonical scale being I * 2^(-2 geo_log2). */
static int rd_finish(rd *r)
{
  scn_scene *s = r->s;
  apx mx = apx_make(0, 0), a, pi = apx_make(SCN_PI30, -30);
  zb_u32 g30 = r->nnff > 0 ? grey30(r->nnff) : 0;
  big M, D;
  long i, rr;
  int c;
  if (!r->hither_given) s->hither = FX_ONE / 32;   /* 1/1024 of the box */
  if (s->hither == 0) s->hither = 1;
  for (i = 0; i < s->nlights; i++) {
    scn_lst *l = &r->ls[i];
    for (c = 0; c < 3; c++) {
      if (!l->nff) {
        apx_dec(&l->c[c], &a);
        if (a.m) a.e -= 2L * r->g;
      } else {
        big t;
        if (!d2_big(s->lights[i].pos, s->at, &t)) return 0;
        a = apx_mul(pi, apx_big(&t));
        a.e -= 32;
        if (l->has) { apx b; apx_dec(&l->c[c], &b); a = apx_mul(a, b); }
        else a = apx_mul(a, apx_make(g30, -30));
      }
      mx = apx_max(mx, a);
    }
  }
  for (c = 0; c < 3; c++) {
    if (r->bg_given) { apx_dec(&r->bgd[c], &a); mx = apx_max(mx, a); }
    if (r->am_given) { apx_dec(&r->amd[c], &a); mx = apx_max(mx, a); }
  }
  rr = mx.m ? apx_log2up(mx) - 4 : 0;
  if (rr < SCN_RAD_MIN) rr = SCN_RAD_MIN;
  if (rr > SCN_RAD_MAX) return rd_fail_at(r, "light too bright", "", 0, r->prevline);
  r->r = (int)rr;
  s->rad_log2 = (int)rr;
  for (i = 0; i < s->nlights; i++) {
    scn_lst *l = &r->ls[i];
    scn_light *L = &s->lights[i];
    if (l->nff) {
      big t, p;
      if (!d2_big(L->pos, s->at, &t)) return 0;
      big_set(&p, SCN_PI30);
      if (!big_mul(&M, &t, &p)) return 0;
    }
    for (c = 0; c < 3; c++) {
      int ok;
      if (!l->nff) {
        ok = dec_conv(&l->c[c], 0, 0, 16 - 2L * r->g - rr, &L->I[c]);
      } else if (l->has) {
        ok = dec_conv(&l->c[c], 0, &M, 16 - rr - 62, &L->I[c]);
      } else {
        zb_u32 q;
        big_set(&D, g30);
        ok = num_core(&D, &M, 0, 16 - rr - 92, &q) && q <= 0x7FFFFFFFUL;
        if (ok) L->I[c] = (fx)q;
      }
      if (!ok) {
        const scn_dec *d = l->has ? &l->c[c] : 0;
        if (d) return rd_fail_dec(r, "intensity out of range", d);
        return rd_fail_at(r, "intensity out of range", "l", 1, L->line);
      }
    }
  }
  for (c = 0; c < 3; c++) {
    if (r->bg_given && !dec_conv(&r->bgd[c], 0, 0, 16 - rr, &s->bg[c]))
      return rd_fail_dec(r, "radiance out of range", &r->bgd[c]);
    if (r->am_given && !dec_conv(&r->amd[c], 0, 0, 16 - rr, &s->ambient[c]))
      return rd_fail_dec(r, "irradiance out of range", &r->amd[c]);
  }
  return 1;
}

int scn_parse(scn_scene *s, const char *name, const char *text, long len,
              char *err, int n)
{
  rd r;
  int ok = 1;
  long gl;
  scn_init(s);
  if (err && n > 0) err[0] = '\0';
  r.s = s; r.name = name ? name : "?"; r.t = text ? text : ""; r.len = text ? len : 0;
  if (r.len < 0) r.len = 0;
  r.err = err; r.nerr = n; r.failed = 0;
  r.g = r.r = 0;
  r.maxlen = apx_make(0, 0);
  r.nmat = r.nlight = r.nnff = r.nprim = r.nvert = 0;
  r.view = r.hither_given = r.bg_given = r.am_given = 0;
  r.ls = 0;
  r.kk = r.kn = 0; r.kl = 1;
  if (!rd_run(&r, 1)) return 0;
  if (r.nstmt == 0) return rd_fail(&r, "empty scene");
  if (!r.view) return rd_fail(&r, "missing view ('v')");
  gl = r.maxlen.m ? apx_log2up(r.maxlen) - 5 : 0;
  if (gl > SCN_GEO_MAX) return rd_fail(&r, "scene too large");
  if (gl < SCN_GEO_MIN) gl = SCN_GEO_MIN;
  r.g = (int)gl;
  scn_defaults(s);
  s->geo_log2 = r.g;
  s->mats = (scn_mat *)scn_array(r.nmat, sizeof(scn_mat), &ok);
  s->lights = (scn_light *)scn_array(r.nlight, sizeof(scn_light), &ok);
  s->prims = (scn_prim *)scn_array(r.nprim, sizeof(scn_prim), &ok);
  s->verts = (scn_vert *)scn_array(r.nvert, sizeof(scn_vert), &ok);
  r.ls = (scn_lst *)scn_array(r.nlight, sizeof(scn_lst), &ok);
  if (!ok) {
    s->oom = 1;
    rd_fail_at(&r, "out of memory", "", 0, 1);
  } else {
    r.hither_given = r.bg_given = r.am_given = 0;
    if (rd_run(&r, 2)) rd_finish(&r);
  }
  if (r.ls) plat_free(r.ls);
  return !r.failed;
}

int scn_load(scn_scene *s, const char *path, char *err, int n)
{
  plat_file *f;
  char *buf = 0;
  long cap = 0, len = 0, got;
  int ok;
  scn_init(s);
  if (err && n > 0) err[0] = '\0';
  f = plat_open(path, 0);
  if (!f) {
    if (err && n > 0) fmt_str(err, n, "%s: cannot open file", path);
    return 0;
  }
  for (;;) {
    if (len == cap) {
      long nc = cap ? cap * 2 : 65536L;
      char *nb;
      long i;
      if (cap >= SCN_MAX_FILE) {
        if (err && n > 0) fmt_str(err, n, "%s: file too large", path);
        break;
      }
      nb = (char *)plat_alloc((unsigned long)nc);
      if (!nb) {
        s->oom = 1;
        if (err && n > 0) fmt_str(err, n, "%s: out of memory", path);
        break;
      }
      for (i = 0; i < len; i++) nb[i] = buf[i];
      if (buf) plat_free(buf);
      buf = nb; cap = nc;
    }
    got = plat_read(f, buf + len, cap - len);
    if (got < 0) {
      if (err && n > 0) fmt_str(err, n, "%s: read error", path);
      break;
    }
    if (got == 0) { cap = -1; break; }
    len += got;
  }
  plat_close(f);
  ok = cap == -1 && scn_parse(s, path, buf, len, err, n);
  if (buf) plat_free(buf);
  return ok;
}

void scn_free(scn_scene *s)
{
  if (s->mats) plat_free(s->mats);
  if (s->lights) plat_free(s->lights);
  if (s->prims) plat_free(s->prims);
  if (s->verts) plat_free(s->verts);
  scn_init(s);
}

int scn_set_quality(scn_quality *q, const char *kv, char *err, int n)
{
  long i = 0, j;
  int c;
  char show[32];
  if (err && n > 0) err[0] = '\0';
  while (kv[i] && kv[i] != '=') i++;
  for (j = i; kv[j]; j++) ;
  if (kv[i] != '=') {
    tok_show(show, kv, j);
    if (err && n > 0) fmt_str(err, n, "quality setting '%s' is not KEY=VALUE", show);
    return 0;
  }
  c = q_set(q, kv, i, kv + i + 1, j - i - 1);
  if (c == 1) {
    tok_show(show, kv, i);
    if (err && n > 0) fmt_str(err, n, "unknown quality key '%s'", show);
    return 0;
  }
  if (c == 2) {
    tok_show(show, kv + i + 1, j - i - 1);
    if (err && n > 0) fmt_str(err, n, "bad quality value '%s'", show);
    return 0;
  }
  return 1;
}

int scn_parse_effects(const char *list)
{
  long i = 0, j;
  int e = 0, b;
  if (!list || !list[0]) return -1;
  for (;;) {
    for (j = i; list[j] && list[j] != ','; j++) ;
    b = fx_word(list + i, j - i);
    if (b < 0) return -1;
    e |= b;
    if (!list[j]) break;
    i = j + 1;
  }
  return e;
}
