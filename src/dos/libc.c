/*
** libc.c -- the few C library functions the engine and gcc's own code
** generation call in ZBEM.COM (there is no libc and no libgcc: a missing
** name fails the link, which is the guard against float and 64-bit
** helpers).  The block moves use REP MOVSD / STOSD with addr32, so that
** they take ESI/EDI/ECX (pointers above 64 KB) and count one DOSBox
** instruction per dword.
*/
#include <stddef.h>

/* 16-bit code (tiny model) needs the prefix; 32-bit code (pm32) must not
** have it (it would select 16-bit SI/DI). */
#ifdef ZB_DOS_PM32
#define A32 ""
#else
#define A32 "addr32 "
#endif

void *memset(void *d, int c, size_t n);
void *memcpy(void *d, const void *s, size_t n);
void *memmove(void *d, const void *s, size_t n);
int memcmp(const void *a, const void *b, size_t n);
size_t strlen(const char *s);
int strcmp(const char *a, const char *b);
int strncmp(const char *a, const char *b, size_t n);
char *strchr(const char *s, int c);
char *strrchr(const char *s, int c);
char *strcpy(char *d, const char *s);

void *memset(void *d, int c, size_t n)
{
  void *r = d;
  unsigned long v = (unsigned char)c;
  size_t q = n >> 2;
  v |= v << 8;
  v |= v << 16;
  __asm__ __volatile__(A32 "rep stosl"
                       : "+D"(d), "+c"(q) : "a"(v) : "memory");
  q = n & 3;
  __asm__ __volatile__(A32 "rep stosb"
                       : "+D"(d), "+c"(q) : "a"(v) : "memory");
  return r;
}

void *memcpy(void *d, const void *s, size_t n)
{
  void *r = d;
  size_t q = n >> 2;
  __asm__ __volatile__(A32 "rep movsl"
                       : "+D"(d), "+S"(s), "+c"(q) : : "memory");
  q = n & 3;
  __asm__ __volatile__(A32 "rep movsb"
                       : "+D"(d), "+S"(s), "+c"(q) : : "memory");
  return r;
}

/* Overlap-safe: forward when the target is below, else backward (STD). */
void *memmove(void *d, const void *s, size_t n)
{
  unsigned char *dp = (unsigned char *)d;
  const unsigned char *sp = (const unsigned char *)s;
  if (dp <= sp || dp >= sp + n) return memcpy(d, s, n);
  dp += n - 1;
  sp += n - 1;
  __asm__ __volatile__("std\n\t" A32 "rep movsb\n\tcld"
                       : "+D"(dp), "+S"(sp), "+c"(n) : : "memory");
  return d;
}

int memcmp(const void *a, const void *b, size_t n)
{
  const unsigned char *p = (const unsigned char *)a;
  const unsigned char *q = (const unsigned char *)b;
  size_t i;
  for (i = 0; i < n; i++)
    if (p[i] != q[i]) return p[i] < q[i] ? -1 : 1;
  return 0;
}

size_t strlen(const char *s)
{
  size_t n = 0;
  while (s[n] != '\0') n++;
  return n;
}

int strcmp(const char *a, const char *b)
{
  const unsigned char *p = (const unsigned char *)a;
  const unsigned char *q = (const unsigned char *)b;
  while (*p != '\0' && *p == *q) { p++; q++; }
  return *p < *q ? -1 : *p > *q;
}

int strncmp(const char *a, const char *b, size_t n)
{
  const unsigned char *p = (const unsigned char *)a;
  const unsigned char *q = (const unsigned char *)b;
  for (; n > 0; n--, p++, q++) {
    if (*p != *q) return *p < *q ? -1 : 1;
    if (*p == '\0') break;
  }
  return 0;
}

char *strchr(const char *s, int c)
{
  for (;; s++) {
    if (*s == (char)c) return (char *)s;
    if (*s == '\0') return NULL;
  }
}

char *strrchr(const char *s, int c)
{
  const char *r = NULL;
  for (;; s++) {
    if (*s == (char)c) r = s;
    if (*s == '\0') return (char *)r;
  }
}

char *strcpy(char *d, const char *s)
{
  size_t i = 0;
  while ((d[i] = s[i]) != '\0') i++;
  return d;
}
