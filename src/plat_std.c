/*
** plat_std.c -- the hosted platform layer (plat.h): files through stdio,
** memory through malloc with a size header so that plat_inuse/plat_peak are
** exact, a monotonic clock, console output.  The only engine-side file that
** includes stdio.h, stdlib.h or time.h.  Its file-scope counters are the
** platform's own state (the allocator's books), not engine state.
*/
#if !defined(_POSIX_C_SOURCE) && (defined(__unix__) || defined(__unix) || \
    (defined(__APPLE__) && defined(__MACH__)))
#define _POSIX_C_SOURCE 200112L
#endif

#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#if defined(_POSIX_C_SOURCE)
#include <unistd.h>
#define PLAT_POSIX 1
#endif

#include "plat.h"
#include "zb_conf.h"

/* Clock: CLOCK_MONOTONIC when POSIX says it exists, else clock(). */
#if defined(PLAT_POSIX) && defined(_POSIX_TIMERS) && defined(CLOCK_MONOTONIC)
#if _POSIX_TIMERS > 0
#define PLAT_MONO 1
#endif
#endif

struct plat_file {
  FILE *fp;           /* the stdio stream                        */
  int write;          /* opened for writing                      */
  int failed;         /* a write came back short                 */
};

/* Allocation header: the block's size, padded to 16 bytes so that the
** pointer handed out keeps malloc's alignment on every common ABI. */
#define PLAT_HDR 16

static unsigned long plat_n_inuse = 0;   /* bytes handed out, not freed */
static unsigned long plat_n_peak = 0;    /* high-water mark of the above */
static unsigned long plat_n_fail = 0;    /* allocations left before a forced failure; 0: off */

/* ** Opens a file in binary mode for reading or (write != 0) writing. */
plat_file *plat_open(const char *name, int write)
{
  plat_file *f;
  FILE *fp = fopen(name, write ? "wb" : "rb");
  if (fp == NULL) return NULL;
  f = (plat_file *)malloc(sizeof *f);     /* not counted: not engine memory */
  if (f == NULL) { fclose(fp); return NULL; }
  f->fp = fp;
  f->write = write;
  f->failed = 0;
  return f;
}

/* ** Reads up to n bytes; returns the count (less at end of file), -1 on a
** read error before anything was read. */
long plat_read(plat_file *f, void *buf, long n)
{
  size_t got;
  if (f == NULL || n < 0) return -1;
  if (n == 0) return 0;
  got = fread(buf, 1, (size_t)n, f->fp);
  if (got == 0 && ferror(f->fp)) return -1;
  return (long)got;
}

/* ** Writes n bytes; returns the count written (short: the disk failed). */
long plat_write(plat_file *f, const void *buf, long n)
{
  size_t put;
  if (f == NULL || n < 0) return -1;
  if (n == 0) return 0;
  put = fwrite(buf, 1, (size_t)n, f->fp);
  if (put != (size_t)n) f->failed = 1;
  return (long)put;
}

/* ** Closes the file; 0 when any write (or the final flush) failed. */
int plat_close(plat_file *f)
{
  int ok;
  if (f == NULL) return 0;
  ok = !f->failed;
  if (f->write && ferror(f->fp)) ok = 0;
  if (fclose(f->fp) != 0) ok = 0;
  free(f);
  return ok;
}

/* ** Renames 'from' to 'to', replacing 'to' (C's rename may refuse to
** replace on some systems: then remove 'to' and try again). */
int plat_rename(const char *from, const char *to)
{
  if (rename(from, to) == 0) return 1;
  remove(to);
  return rename(from, to) == 0;
}

int plat_remove(const char *name)
{
  return remove(name) == 0;
}

/* ** malloc with a size header in front; counts bytes in use and the peak.
** plat_fail_after's countdown makes a chosen allocation return NULL. */
void *plat_alloc(unsigned long n)
{
  unsigned char *p;
  if (plat_n_fail != 0) {
    plat_n_fail--;
    if (plat_n_fail == 0) return NULL;
  }
  if (n > (unsigned long)((size_t)-1) - PLAT_HDR) return NULL;
  p = (unsigned char *)malloc((size_t)n + PLAT_HDR);
  if (p == NULL) return NULL;
  *(unsigned long *)(void *)p = n;
  plat_n_inuse += n;
  if (plat_n_inuse > plat_n_peak) plat_n_peak = plat_n_inuse;
  return p + PLAT_HDR;
}

void plat_free(void *p)
{
  unsigned char *q;
  if (p == NULL) return;
  q = (unsigned char *)p - PLAT_HDR;
  plat_n_inuse -= *(unsigned long *)(void *)q;
  free(q);
}

unsigned long plat_peak(void)
{
  return plat_n_peak;
}

unsigned long plat_inuse(void)
{
  return plat_n_inuse;
}

/* ** Test hook: the nth allocation from now returns NULL (n = 1: the next
** one); once, then allocation works again.  0 turns the hook off. */
void plat_fail_after(unsigned long n)
{
  plat_n_fail = n;
}

/* ** Monotonic microseconds, wrapping modulo 2^32 or 2^64 (unsigned). */
unsigned long plat_us(void)
{
#ifdef PLAT_MONO
  struct timespec ts;
  if (clock_gettime(CLOCK_MONOTONIC, &ts) == 0)
    return (unsigned long)ts.tv_sec * 1000000UL
         + (unsigned long)ts.tv_nsec / 1000UL;
#endif
  {
    /* clock() ticks to microseconds without floating point and without
    ** a product that could wrap early (CLOCKS_PER_SEC is 10^6 on POSIX). */
    unsigned long t = (unsigned long)clock();
    unsigned long per = (unsigned long)CLOCKS_PER_SEC;
    if (per >= 1000000UL) return t / (per / 1000000UL);
    return (t / per) * 1000000UL + (t % per) * (1000000UL / per);
  }
}

void plat_err(const char *s)
{
  fputs(s, stderr);
  fflush(stderr);
}

void plat_out(const char *s)
{
  fputs(s, stdout);
}

int plat_show(const unsigned char *idx, int w, int h,
              const unsigned char *dac)
{
  (void)idx; (void)w; (void)h; (void)dac;
  return 0;                         /* no screen of its own: write a file */
}

int plat_err_tty(void)
{
#ifdef PLAT_POSIX
  return isatty(2);
#else
  return 0;
#endif
}

#if ZB_CHECKS
/* ** A broken invariant (ZB_CHECK, zb_conf.h; on only in the sanitizer
** builds): say where, then abort, which every sanitizer test and fuzzer
** reports as a crash. */
void plat_check_fail(const char *file, int line, const char *what)
{
  fprintf(stderr, "%s:%d: check failed: %s\n", file, line, what);
  fflush(stderr);
  abort();
}
#endif
