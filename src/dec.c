/*
** dec.c -- exact decimal to binary fixed point (dec_*; see dec.h).
**
** round(D * 10^E * 2^k) = round(D * 5^E * 2^(E+k)): the power of five and
** the power of two go to the numerator or the denominator by their signs,
** and one bignum division (big_div) rounds to nearest, ties to even.
** dec_mag bounds the work from the decimal exponent alone, so no text can
** make the bignums overflow or the time grow with its exponent.
*/
#include "dec.h"

/* ------------------------------------------------------------------ */
/* Bignums: little-endian 16-bit limbs held in zb_u32 (room for carries). */

/* a = v (any 32-bit value). */
void dec_big_set(dec_big *a, zb_u32 v)
{
  a->d[0] = v & 0xFFFFU;
  a->d[1] = (v >> 16) & 0xFFFFU;
  a->n = a->d[1] ? 2 : (a->d[0] ? 1 : 0);
}

/* a = b, copying only the limbs in use. */
static void big_copy(dec_big *a, const dec_big *b)
{
  int i;
  for (i = 0; i < b->n; i++) a->d[i] = b->d[i];
  a->n = b->n;
}

/* a = a * m + c for m, c < 2^16; 0 when the result needs more limbs. */
int dec_big_muladd(dec_big *a, zb_u32 m, zb_u32 c)
{
  int i;
  for (i = 0; i < a->n; i++) {
    zb_u32 t = a->d[i] * m + c;           /* <= (2^16-1)^2 + 2^16-1 < 2^32 */
    a->d[i] = t & 0xFFFFU;
    c = t >> 16;
  }
  if (c) {
    if (a->n >= DEC_BIG_N) return 0;
    a->d[a->n++] = c;
  }
  return 1;
}

/* r = a * b (r distinct from a and b); 0 on capacity overflow. */
int dec_big_mul(dec_big *r, const dec_big *a, const dec_big *b)
{
  int i, j, n = a->n + b->n;
  if (a->n == 0 || b->n == 0) { r->n = 0; return 1; }
  if (n > DEC_BIG_N) return 0;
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

/* a = a + b; 0 on capacity overflow. */
int dec_big_add(dec_big *a, const dec_big *b)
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
    if (n >= DEC_BIG_N) return 0;
    a->d[a->n++] = c;
  }
  return 1;
}

/* a = a * 2^s, s >= 0; 0 on capacity overflow. */
int dec_big_shl(dec_big *a, long s)
{
  int w, b, i, n;
  if (a->n == 0) return 1;
  if (s > 16L * DEC_BIG_N) return 0;
  w = (int)(s / 16); b = (int)(s % 16);
  n = a->n + w + 1;
  if (n > DEC_BIG_N) {
    if (n - 1 > DEC_BIG_N) return 0;
    if (b != 0 && (a->d[a->n - 1] >> (16 - b)) != 0) return 0;
    n = DEC_BIG_N;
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

/* a = floor(a / 2). */
static void big_shr1(dec_big *a)
{
  int i;
  for (i = 0; i < a->n; i++)
    a->d[i] = (a->d[i] >> 1) | ((i + 1 < a->n ? a->d[i + 1] & 1U : 0) << 15);
  while (a->n > 0 && a->d[a->n - 1] == 0) a->n--;
}

/* Sign of a - b. */
int dec_big_cmp(const dec_big *a, const dec_big *b)
{
  int i;
  if (a->n != b->n) return a->n < b->n ? -1 : 1;
  for (i = a->n - 1; i >= 0; i--)
    if (a->d[i] != b->d[i]) return a->d[i] < b->d[i] ? -1 : 1;
  return 0;
}

/* a = a - b, where a >= b. */
static void big_sub(dec_big *a, const dec_big *b)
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

/* Number of significant bits (0 for 0). */
static long big_bits(const dec_big *a)
{
  long b;
  zb_u32 t;
  if (a->n == 0) return 0;
  b = 16L * (a->n - 1);
  for (t = a->d[a->n - 1]; t; t >>= 1) b++;
  return b;
}

/* a = a * 5^e, e >= 0, six factors of 5 (15625 < 2^16) at a time. */
static int big_mul5(dec_big *a, long e)
{
  static const zb_u32 p5[6] = { 1, 5, 25, 125, 625, 3125 };
  for (; e >= 6; e -= 6)
    if (!dec_big_muladd(a, 15625U, 0)) return 0;
  return dec_big_muladd(a, p5[e], 0);
}

/* *q = round(N / Q), ties to even; 0 if the quotient is >= 2^32.  N is
** destroyed.  A divisor of one limb takes the short path (digit by digit);
** otherwise binary long division of the 32 quotient bits. */
static int big_div(dec_big *N, const dec_big *Q, zb_u32 *q)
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
    dec_big T;
    int c;
    big_copy(&T, Q);
    if (!dec_big_shl(&T, 32)) return 0;
    if (dec_big_cmp(N, &T) >= 0) return 0;
    for (i = 31; i >= 0; i--) {
      big_shr1(&T);
      if (dec_big_cmp(N, &T) >= 0) {
        big_sub(N, &T);
        v |= (zb_u32)1 << i;
      }
    }
    if (!dec_big_shl(N, 1)) return 0;
    c = dec_big_cmp(N, Q);
    up = c > 0 || (c == 0 && (v & 1U));
  }
  if (up) {
    if (v == 0xFFFFFFFFUL) return 0;
    v++;
  }
  *q = v;
  return 1;
}

/* *q = round(D * M * 10^e10 * 2^k) (M may be NULL: 1); 0 if >= 2^32 or
** past the bignum capacity.  10^e = 5^e 2^e: the twos join k. */
int dec_core(const dec_big *D, const dec_big *M, long e10, long k, zb_u32 *q)
{
  dec_big N, Q;
  long K = e10 + k;
  if (e10 > 2000 || e10 < -2000 || K > 4000 || K < -4000) return 0;
  if (M) {
    if (!dec_big_mul(&N, D, M)) return 0;
  } else {
    big_copy(&N, D);
  }
  if (N.n == 0) { *q = 0; return 1; }
  dec_big_set(&Q, 1);
  if (e10 > 0 ? !big_mul5(&N, e10) : !big_mul5(&Q, -e10)) return 0;
  if (K > 0 ? !dec_big_shl(&N, K) : !dec_big_shl(&Q, -K)) return 0;
  return big_div(&N, &Q, q);
}

/* ------------------------------------------------------------------ */
/* Decimal numbers. */

static int is_digit(int c) { return c >= '0' && c <= '9'; }

/* Parses the N characters at S as a decimal number into d; 0 if they are
** not one ([+-] digits [. digits] [e|E [+-] digits], a digit somewhere in
** the mantissa). */
int dec_parse(const char *s, long n, dec_num *d)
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

/* Whether a and b have the same value (digits compared, not text). */
int dec_eq(const dec_num *a, const dec_num *b)
{
  long i = a->m0, j = b->m0;
  if (a->zero || b->zero) return a->zero && b->zero;
  if (a->neg != b->neg || a->L != b->L) return 0;
  while (a->s[i] == '.' || a->s[i] == '0') i++;   /* to the first nonzero */
  while (b->s[j] == '.' || b->s[j] == '0') j++;   /* digits (both have one) */
  for (; i < a->m1 || j < b->m1; i++, j++) {
    int ca, cb;
    while (i < a->m1 && a->s[i] == '.') i++;
    while (j < b->m1 && b->s[j] == '.') j++;
    ca = i < a->m1 ? a->s[i] : '0';
    cb = j < b->m1 ? b->s[j] : '0';
    if (ca != cb) return 0;
  }
  return 1;
}

/* Whether the value of d is an integer (no nonzero digit below 10^0). */
int dec_is_int(const dec_num *d)
{
  long i, j = 0;
  for (i = d->m0; i < d->m1; i++) {
    if (d->s[i] == '.') continue;
    if (d->s[i] != '0' && d->ip - 1 - j + d->ex < 0) return 0;
    j++;
  }
  return 1;
}

/* Digits of d (times 10^esh) as D * 10^*e10: every digit at a position
** >= cut exactly; the digits below, if any is nonzero, become one sticky
** digit 1 at position cut - 1.  Exact for rounding when cut is below
** every place where a rounding boundary can have a nonzero digit. */
int dec_digits(const dec_num *d, long esh, long cut, dec_big *D, long *e10)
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
      if (!dec_big_muladd(D, 10, (zb_u32)(c - '0'))) return 0;
      last = pos;
    } else if (c != '0') {
      sticky = 1;
      break;
    }
  }
  if (sticky) {
    if (D->n == 0) last = cut;
    if (!dec_big_muladd(D, 10, 1)) return 0;
    last--;
  }
  *e10 = last;
  return 1;
}

/* Lower and upper bounds of x log2(10) for |x| <= 2000000 (integers). */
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

/* *q = round(|d| * 10^esh * M * 2^k), M NULL for 1; 0 if >= 2^32.
** Magnitudes far outside the range are decided from the decimal exponent
** alone, which bounds the bignum sizes. */
static int dec_mag(const dec_num *d, long esh, const dec_big *M, long k,
                   zb_u32 *q)
{
  dec_big D;
  long L, mb, cut, e10;
  if (d->zero || (M && M->n == 0)) { *q = 0; return 1; }
  L = d->L + esh;
  mb = M ? big_bits(M) : 1;
  if (L > 100000L || lg_lo(L) + mb - 1 + k >= 32) return 0;
  if (L < -100000L || lg_hi(L + 1) + mb + k <= -2) { *q = 0; return 1; }
  if (M) cut = -(k + mb + 40);       /* products: 2^-130 relative, see doc */
  else cut = -(k + 2);               /* ties have no digit below -(k+1)  */
  if (cut > -1) cut = -1;
  if (!dec_digits(d, esh, cut, &D, &e10)) return 0;
  return dec_core(&D, M, e10, k, q);
}

/* Signed: *out = round(d * 10^esh * M * 2^k) within +-(2^31 - 1). */
int dec_conv(const dec_num *d, long esh, const dec_big *M, long k, fx *out)
{
  zb_u32 q;
  if (!dec_mag(d, esh, M, k, &q) || q > 0x7FFFFFFFUL) return 0;
  *out = d->neg ? -(fx)q : (fx)q;
  return 1;
}

int dec_fx(const char *s, long n, int k, fx *out)
{
  dec_num d;
  if (s == 0 || n <= 0 || !dec_parse(s, n, &d)) return 0;
  return dec_conv(&d, 0, 0, k, out);
}

/* ------------------------------------------------------------------ */
/* Estimates: m * 2^e with m = 0 or 2^30 <= m < 2^31 (truncating). */

dec_est dec_est_make(zb_u32 m, long e)
{
  dec_est a;
  if (m == 0) { a.m = 0; a.e = 0; return a; }
  while (m >= 0x80000000UL) { m >>= 1; e++; }
  while (m < 0x40000000UL) { m <<= 1; e--; }
  a.m = m; a.e = e;
  return a;
}

dec_est dec_est_add(dec_est a, dec_est b)
{
  long s;
  if (a.m == 0) return b;
  if (b.m == 0) return a;
  if (a.e < b.e) { dec_est t = a; a = b; b = t; }
  s = a.e - b.e;
  return dec_est_make(a.m + (s >= 31 ? 0 : b.m >> s), a.e);
}

int dec_est_less(dec_est a, dec_est b)
{
  if (a.m == 0 || b.m == 0) return b.m != 0;
  if (a.e != b.e) return a.e < b.e;
  return a.m < b.m;
}

dec_est dec_est_max(dec_est a, dec_est b) { return dec_est_less(a, b) ? b : a; }

dec_est dec_est_mul(dec_est a, dec_est b)
{
  if (a.m == 0 || b.m == 0) return dec_est_make(0, 0);
  return dec_est_make((a.m >> 15) * (b.m >> 15), a.e + b.e + 30);
}

/* |d| as an estimate; 0 if it is beyond 10^DEC_EST_L. */
int dec_estimate(const dec_num *d, dec_est *a)
{
  long k;
  int i;
  zb_u32 q;
  *a = dec_est_make(0, 0);
  if (d->zero || d->L < -DEC_EST_L) return 1;
  if (d->L > DEC_EST_L) return 0;
  k = 28 - lg_lo(d->L);
  for (i = 0; i < 4; i++, k -= 4)
    if (dec_mag(d, 0, 0, k, &q)) { *a = dec_est_make(q, -k); return 1; }
  return 0;
}

/* The least n with a <= 2^n (a > 0). */
long dec_est_log2up(dec_est a)
{
  return a.m == 0x40000000UL ? a.e + 30 : a.e + 31;
}

/* The top 31 bits of a bignum as an estimate. */
dec_est dec_est_big(const dec_big *a)
{
  long b = big_bits(a), i, lo = b > 31 ? b - 31 : 0;
  zb_u32 m = 0;
  for (i = b - 1; i >= lo; i--)
    m = (m << 1) | ((a->d[i / 16] >> (i % 16)) & 1U);
  return dec_est_make(m, lo);
}

/* s = d[0]^2 + ... + d[n-1]^2 exactly; 0 on capacity overflow. */
int dec_big_sumsq(dec_big *s, const fx *d, int n)
{
  int i;
  s->n = 0;
  for (i = 0; i < n; i++) {
    dec_big t, u;
    zb_u32 m = d[i] < 0 ? (zb_u32)0 - (zb_u32)d[i] : (zb_u32)d[i];
    dec_big_set(&t, m);
    if (!dec_big_mul(&u, &t, &t) || !dec_big_add(s, &u)) return 0;
  }
  return 1;
}

/* The largest c <= 2^(e/2) with c^2 n <= 2^e (bisection on exact
** products). */
zb_u32 dec_rsqrt(long n, int e)
{
  zb_u32 lo = 0, hi = (zb_u32)1 << (e / 2);
  dec_big lim;
  dec_big_set(&lim, 1);
  dec_big_shl(&lim, e);
  while (lo < hi) {
    zb_u32 mid = lo + (hi - lo + 1) / 2;
    dec_big t, u;
    dec_big_set(&t, mid);
    dec_big_mul(&u, &t, &t);
    dec_big_muladd(&u, (zb_u32)n & 0xFFFFU, 0);
    if (dec_big_cmp(&u, &lim) <= 0) lo = mid; else hi = mid - 1;
  }
  return lo;
}

int dec_size(const char *s, long n, unsigned long *out)
{
  unsigned long v = 0, lim = 0xFFFFFFFFUL;
  int sh = 0;
  long i;
  if (n > 0) {
    char c = s[n - 1];
    sh = c == 'k' || c == 'K' ? 10 : c == 'm' || c == 'M' ? 20 :
         c == 'g' || c == 'G' ? 30 : 0;
    if (sh) n--;
  }
  if (n <= 0) return 0;
  lim >>= sh;
  for (i = 0; i < n; i++) {
    if (s[i] < '0' || s[i] > '9') return 0;
    v = v * 10 + (unsigned long)(s[i] - '0');
    if (v > lim) return 0;                 /* 4 GB or more */
  }
  if (v == 0 || (sh && v == lim + 1)) return 0;
  *out = v << sh;
  return 1;
}
