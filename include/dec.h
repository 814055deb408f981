/*
** dec.h -- exact decimal to binary fixed point (dec_* in dec.c), with the
** small bignums and magnitude estimates it is built on.
**
** A decimal number is digits D and a decimal exponent E; round(D * 10^E *
** 2^k) is computed as a quotient of two bignums (16-bit limbs in zb_u32)
** with round to nearest, ties to even.  Digits far below the last binary
** place that matters are folded into one sticky digit, which keeps the
** result exact for any length of text (dec_digits).  No floating point.
*/
#ifndef DEC_H
#define DEC_H

#include "fx.h"

#define DEC_BIG_N 72     /* limbs: 1152 bits, enough for |k| <= 200       */
#define DEC_EST_L 60     /* |decimal exponent| dec_estimate handles       */

typedef struct dec_big {
  zb_u32 d[DEC_BIG_N]; /* limbs, d[0] least significant, each < 2^16     */
  int n;               /* limbs in use; d[n-1] != 0 (0: the value 0)     */
} dec_big;

typedef struct dec_num {    /* a parsed decimal token                     */
  const char *s;       /* the token                                     */
  long n;              /* its length                                    */
  long line;           /* its line (set by the reader, for messages)    */
  long m0, m1;         /* mantissa characters s[m0..m1) (digits, '.')   */
  long ip;             /* digits before the point                       */
  long ex;             /* exponent after 'e', clamped to +-1000000      */
  long L;              /* 10^L <= |value| < 10^(L+1), clamped +-2000000 */
  int neg;             /* leading '-'                                   */
  int zero;            /* every digit is 0                              */
} dec_num;

/* An estimate m * 2^e with m = 0 or 2^30 <= m < 2^31 (truncating). */
typedef struct dec_est { zb_u32 m; long e; } dec_est;

/* Decimal number S (N characters: [+-]digits[.digits][e[+-]digits]) times
** 2^K, rounded to the nearest integer, ties to even, into *OUT (K = 16
** gives 16.16).  0 if S is not a number or the result is not within
** +-(2^31 - 1).  Exact for any number of digits. */
int dec_fx(const char *s, long n, int k, fx *out);

/* A memory size: the N characters at S are decimal digits, then
** optionally K, M or G (either case: times 2^10, 2^20, 2^30) -- "16M",
** "512k", "16777216" -- into *OUT bytes.  0 if S is not such a size, is
** 0, or is 4 GB or more (*OUT is then untouched). */
int dec_size(const char *s, long n, unsigned long *out);

/* Parses the N characters at S into d; 0 if they are not a number
** ([+-] digits [. digits] [e|E [+-] digits], a digit in the mantissa). */
int dec_parse(const char *s, long n, dec_num *d);
/* Whether a and b have the same value. */
int dec_eq(const dec_num *a, const dec_num *b);
/* Whether the value of d is an integer. */
int dec_is_int(const dec_num *d);
/* Signed: *out = round(d * 10^esh * M * 2^k) within +-(2^31 - 1); M NULL
** for 1.  0 when out of range. */
int dec_conv(const dec_num *d, long esh, const dec_big *M, long k, fx *out);
/* Digits of d (times 10^esh) as D * 10^*e10: every digit at a position
** >= cut exactly, the digits below folded into one sticky digit. */
int dec_digits(const dec_num *d, long esh, long cut, dec_big *D, long *e10);
/* *q = round(D * M * 10^e10 * 2^k) (M may be NULL: 1); 0 if >= 2^32 or
** past the bignum capacity. */
int dec_core(const dec_big *D, const dec_big *M, long e10, long k, zb_u32 *q);

/* Bignums: 0 on capacity overflow where an int is returned. */
void dec_big_set(dec_big *a, zb_u32 v);                 /* a = v          */
int dec_big_muladd(dec_big *a, zb_u32 m, zb_u32 c);     /* a = a m + c, m, c < 2^16 */
int dec_big_mul(dec_big *r, const dec_big *a, const dec_big *b); /* r = a b, r distinct */
int dec_big_add(dec_big *a, const dec_big *b);          /* a = a + b      */
int dec_big_shl(dec_big *a, long s);                    /* a = a 2^s, s >= 0 */
int dec_big_cmp(const dec_big *a, const dec_big *b);    /* sign of a - b  */
/* s = d[0]^2 + ... + d[n-1]^2 exactly. */
int dec_big_sumsq(dec_big *s, const fx *d, int n);
/* The largest c <= 2^(e/2) with c^2 n <= 2^e; e even, 0 <= e <= 62,
** 1 <= n < 2^16. */
zb_u32 dec_rsqrt(long n, int e);

/* Estimates. */
dec_est dec_est_make(zb_u32 m, long e);                 /* m * 2^e        */
dec_est dec_est_add(dec_est a, dec_est b);
dec_est dec_est_max(dec_est a, dec_est b);
int dec_est_less(dec_est a, dec_est b);                 /* a < b          */
dec_est dec_est_mul(dec_est a, dec_est b);
/* |d| as an estimate; 0 if it is beyond 10^DEC_EST_L (*a = 0 below
** 10^-DEC_EST_L). */
int dec_estimate(const dec_num *d, dec_est *a);
/* The least n with a <= 2^n (a > 0). */
long dec_est_log2up(dec_est a);
/* The top 31 bits of a bignum. */
dec_est dec_est_big(const dec_big *a);

#endif
