/*
** plat_std.c -- the hosted platform layer (plat.h): files through stdio,
** memory through malloc with a size header so that plat_inuse/plat_peak are
** exact, a monotonic clock, console output.  The only engine-side file that
** includes stdio.h, stdlib.h or time.h.  Its file-scope counters and the
** list of pending output files are the platform's own state (the
** allocator's and the file system's books), not engine state.
**
** Output files (plat_create .. plat_commit): with ZB_POSIX (zb_conf.h)
** open(O_CREAT|O_EXCL), rename(2) that replaces atomically, stat, and
** SIGINT/SIGTERM/SIGHUP handlers that unlink the pending temporaries and
** die of the signal; without, C89 stdio (see zb_conf.h).
*/
#if !defined(_POSIX_C_SOURCE) && (defined(__unix__) || defined(__unix) || \
    (defined(__APPLE__) && defined(__MACH__)))
#define _POSIX_C_SOURCE 200112L
#endif

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "zb_conf.h"

#if ZB_POSIX
#include <fcntl.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/stat.h>
#include <unistd.h>
#define PLAT_POSIX 1
#else
#define PLAT_POSIX 0
#endif

#include "plat.h"
#include "zb_conf.h"

/* errno.h where it can be included: gcc -m32 on some Debian set-ups has
** an errno.h whose asm/errno.h is missing; there plat_why is told by
** looking at the folder instead (why_probe). */
#if defined(__linux__) && defined(__has_include)
#if __has_include(<asm/errno.h>)
#define PLAT_ERRNO 1
#endif
#elif !defined(__linux__)
#define PLAT_ERRNO 1
#endif
#ifdef PLAT_ERRNO
#include <errno.h>
#endif

/* Clock: CLOCK_MONOTONIC when POSIX says it exists, else clock(). */
#if PLAT_POSIX && defined(_POSIX_TIMERS) && defined(CLOCK_MONOTONIC)
#if _POSIX_TIMERS > 0
#define PLAT_MONO 1
#endif
#endif

/* A pending output file (plat_create): its temporary and its target. */
typedef struct plat_pend {
  struct plat_pend *next;
  char *tmp, *target;       /* in the same malloc block as the node      */
  plat_file *file;          /* still open, else NULL                     */
  int failed;               /* a write or the close failed               */
} plat_pend;

struct plat_file {
  FILE *fp;           /* the stdio stream                        */
  int write;          /* opened for writing                      */
  int failed;         /* a write came back short                 */
  plat_pend *pend;    /* plat_create's file: its pending entry   */
};

/* Allocation header: the block's size, padded to 16 bytes so that the
** pointer handed out keeps malloc's alignment on every common ABI. */
#define PLAT_HDR 16

static unsigned long plat_n_inuse = 0;   /* bytes handed out, not freed */
static unsigned long plat_n_peak = 0;    /* high-water mark of the above */
static unsigned long plat_n_limit = 0;   /* plat_budget's, 0: none */
static int plat_n_hit = 0;               /* an allocation was over it */
static unsigned long plat_n_fail = 0;    /* allocations left before a forced failure; 0: off */

/* Opens a file in binary mode for reading or (write != 0) writing. */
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
  f->pend = NULL;
  return f;
}

/* Reads up to n bytes; returns the count (less at end of file), -1 on a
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

/* Writes n bytes; returns the count written (short: the disk failed). */
long plat_write(plat_file *f, const void *buf, long n)
{
  size_t put;
  if (f == NULL || n < 0) return -1;
  if (n == 0) return 0;
  put = fwrite(buf, 1, (size_t)n, f->fp);
  if (put != (size_t)n) f->failed = 1;
  return (long)put;
}

/* Closes the file; 0 when any write (or the final flush) failed. */
int plat_close(plat_file *f)
{
  int ok;
  if (f == NULL) return 0;
  ok = !f->failed;
  if (f->write && ferror(f->fp)) ok = 0;
  if (fclose(f->fp) != 0) ok = 0;
  if (f->pend != NULL) {
    f->pend->file = NULL;
    if (!ok) f->pend->failed = 1;
  }
  free(f);
  return ok;
}

int plat_remove(const char *name)
{
  return remove(name) == 0;
}

/* ---- output files: unique temporaries, renamed in place at the end ---- */

static plat_pend *pend_head = NULL;          /* in the order created     */
static plat_pend **pend_tail = &pend_head;
static int pend_bad = 0;         /* a plat_create failed since the last
                                    commit or discard                   */
static unsigned long pend_seq = 0;           /* temporary-name counter   */

/* A name in the folder of target (its text up to the last separator)
** that nobody uses now: the target's own name (its first 40 characters:
** the temporary's name stays short), the process id (hosted C89: a
** clock value) and a counter: "paper.pcx.zb4711-3.tmp".  malloc'ed with
** room for extra bytes in front (a node), NULL: out of memory. */
static char *tmp_name(const char *target, size_t extra, char **block)
{
  size_t n = strlen(target), d = n, b;
  unsigned long tag;
  char *t;
  while (d > 0 && target[d - 1] != '/'
#if !PLAT_POSIX
         && target[d - 1] != '\\' && target[d - 1] != ':'
#endif
         ) d--;
  b = n - d > 40 ? 40 : n - d;
#if PLAT_POSIX
  tag = (unsigned long)getpid();
#else
  tag = (unsigned long)time(NULL) ^ (unsigned long)clock();
#endif
  *block = (char *)malloc(extra + d + b + 64);
  if (*block == NULL) return NULL;
  t = *block + extra;
  memcpy(t, target, d + b);
  sprintf(t + d + b, ".zb%lu-%lu.tmp", tag & 0xFFFFFFFFUL, ++pend_seq);
  return t;
}

static char plat_reason[128];      /* plat_why: the last failure's reason */

/* The reason creating name failed, from errno, else from its folder. */
static void why_set(const char *name)
{
#ifdef PLAT_ERRNO
  (void)name;
  strncpy(plat_reason, strerror(errno), sizeof plat_reason - 1);
#elif PLAT_POSIX
  char dir[512];
  size_t d = strlen(name);
  struct stat st;
  while (d > 0 && name[d - 1] != '/') d--;
  if (d >= sizeof dir) d = 0;
  memcpy(dir, name, d);
  strcpy(dir + d, ".");
  if (stat(dir, &st) != 0) strcpy(plat_reason, "No such file or directory");
  else if (!S_ISDIR(st.st_mode)) strcpy(plat_reason, "Not a directory");
  else if (access(dir, W_OK) != 0) strcpy(plat_reason, "Permission denied");
  else plat_reason[0] = '\0';
#else
  (void)name;
  plat_reason[0] = '\0';
#endif
}

const char *plat_why(void)
{
  return plat_reason;
}

/* Creates the file name exclusively; NULL with *exists set when the
** name was taken. */
static FILE *create_new(const char *name, int *exists)
{
#if PLAT_POSIX
  FILE *fp;
  struct stat st;              /* (no errno.h: gcc -m32 lacks asm/errno.h
                                  on some Debian set-ups) */
  int fd = open(name, O_WRONLY | O_CREAT | O_EXCL, 0666);
  if (fd < 0) why_set(name);
  *exists = fd < 0 && lstat(name, &st) == 0;
  if (fd < 0) return NULL;
  fp = fdopen(fd, "wb");
  if (fp == NULL) { close(fd); remove(name); }
  return fp;
#else
  FILE *fp = fopen(name, "rb");
  *exists = fp != NULL;
  if (fp != NULL) { fclose(fp); return NULL; }
  fp = fopen(name, "wb");
  if (fp == NULL) why_set(name);
  return fp;
#endif
}

/* A new file under a fresh temporary name for target (100 names tried);
** the name in *tmp, its malloc'ed block (extra bytes first) in *block. */
static FILE *create_tmp(const char *target, size_t extra, char **block,
                        char **tmp)
{
  int tries, exists = 0;
  plat_reason[0] = '\0';
  for (tries = 0; tries < 100; tries++) {
    FILE *fp;
    *tmp = tmp_name(target, extra, block);
    if (*tmp == NULL) return NULL;
    fp = create_new(*tmp, &exists);
    if (fp != NULL) return fp;
    free(*block);
    if (!exists) break;
  }
  *block = *tmp = NULL;
  return NULL;
}

#if PLAT_POSIX
static sigset_t sig_set;          /* the signals that remove temporaries */

/* SIGINT, SIGTERM, SIGHUP: unlink every pending temporary (the list is
** only changed with these signals blocked), then die of the signal. */
static void on_signal(int sig)
{
  struct sigaction sa;
  const plat_pend *p;
  for (p = pend_head; p != NULL; p = p->next) unlink(p->tmp);
  sa.sa_handler = SIG_DFL;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(sig, &sa, NULL);
  raise(sig);                  /* delivered when the handler returns */
}

static void sig_block(sigset_t *old)
{
  sigprocmask(SIG_BLOCK, &sig_set, old);
}

static void sig_restore(const sigset_t *old)
{
  sigprocmask(SIG_SETMASK, old, NULL);
}
#define SIG_SAVE sigset_t sig_old;
#define SIG_BLOCK_ALL sig_block(&sig_old)
#define SIG_RESTORE sig_restore(&sig_old)
#else
#define SIG_SAVE
#define SIG_BLOCK_ALL ((void)0)
#define SIG_RESTORE ((void)0)
#endif

static void pend_atexit(void)
{
  plat_discard();
}

/* Once: removal at exit, and (POSIX) the signal handlers -- not for a
** signal the program was started with ignored -- and SIGXFSZ ignored, so
** that a file over the size limit fails its write instead of killing. */
static void pend_init(void)
{
  static int done = 0;
#if PLAT_POSIX
  static const int sigs[3] = { SIGINT, SIGTERM, SIGHUP };
  struct sigaction sa, old;
  int i;
#endif
  if (done) return;
  done = 1;
  atexit(pend_atexit);
#if PLAT_POSIX
  sigemptyset(&sig_set);
  for (i = 0; i < 3; i++) sigaddset(&sig_set, sigs[i]);
  sa.sa_handler = on_signal;
  sa.sa_mask = sig_set;
  sa.sa_flags = 0;
  for (i = 0; i < 3; i++)
    if (sigaction(sigs[i], NULL, &old) == 0 && old.sa_handler != SIG_IGN)
      sigaction(sigs[i], &sa, NULL);
#ifdef SIGXFSZ
  signal(SIGXFSZ, SIG_IGN);
#endif
#endif
}

plat_file *plat_create(const char *target)
{
  plat_pend *p;
  plat_file *f = NULL;
  char *block, *tmp;
  FILE *fp;
  SIG_SAVE
  pend_init();
  SIG_BLOCK_ALL;
  fp = create_tmp(target, sizeof(plat_pend) + strlen(target) + 1, &block,
                  &tmp);
  if (fp != NULL) f = (plat_file *)malloc(sizeof *f);
  if (f == NULL) {
    if (fp != NULL) { fclose(fp); remove(tmp); free(block); }
    pend_bad = 1;
    SIG_RESTORE;
    return NULL;
  }
  p = (plat_pend *)(void *)block;
  p->target = block + sizeof *p;
  strcpy(p->target, target);
  p->tmp = tmp;
  p->file = f;
  p->failed = 0;
  p->next = NULL;
  f->fp = fp; f->write = 1; f->failed = 0; f->pend = p;
  *pend_tail = p;
  pend_tail = &p->next;
  SIG_RESTORE;
  return f;
}

/* Takes every pending file off the list: renamed onto its target while
** ok stays 1, else removed. */
static int pend_finish(int ok, char *bad, int n)
{
  plat_pend *p;
  SIG_SAVE
  SIG_BLOCK_ALL;
  if (bad != NULL && n > 0) bad[0] = '\0';
  while ((p = pend_head) != NULL) {
    if (p->file != NULL) p->file->pend = NULL;      /* still open: no */
    if (ok && !plat_rename(p->tmp, p->target)) {
      ok = 0;
      if (bad != NULL && n > 0) {
        strncpy(bad, p->target, (size_t)n - 1);
        bad[n - 1] = '\0';
      }
    }
    if (!ok) remove(p->tmp);
    pend_head = p->next;
    free(p);
  }
  pend_tail = &pend_head;
  pend_bad = 0;
  SIG_RESTORE;
  return ok;
}

int plat_commit(char *bad, int n)
{
  const plat_pend *p;
  int ok = !pend_bad;
  for (p = pend_head; p != NULL; p = p->next)
    if (p->failed || p->file != NULL) ok = 0;
  return pend_finish(ok, bad, n);
}

void plat_discard(void)
{
  pend_finish(0, NULL, 0);
}

int plat_kind(const char *path)
{
#if PLAT_POSIX
  struct stat st;
  if (stat(path, &st) != 0) return PLAT_NONE;
  return S_ISDIR(st.st_mode) ? PLAT_DIR : PLAT_FILE;
#else
  /* (C has no folders: one that fopen opens -- glibc does -- fails its
  ** first read, which no file does) */
  FILE *fp = fopen(path, "rb");
  int k = PLAT_FILE;
  if (fp == NULL) return PLAT_NONE;
  if (getc(fp) == EOF && ferror(fp)) k = PLAT_DIR;
  fclose(fp);
  return k;
#endif
}

int plat_can_create(const char *path)
{
  char *block, *tmp;
  FILE *fp;
  SIG_SAVE
  SIG_BLOCK_ALL;
  fp = create_tmp(path, 0, &block, &tmp);
  if (fp != NULL) {
    fclose(fp);
    remove(tmp);
    free(block);
  }
  SIG_RESTORE;
  return fp != NULL;
}

#if PLAT_POSIX
/* rename(2) failed: if 'from' is on another file system than the folder
** of 'to' (EXDEV; only when 'from' is in another folder), a copy into a
** new temporary in that folder, renamed onto 'to', then 'from' removed. */
static int rename_copy(const char *from, const char *to)
{
  char buf[4096], *block, *tmp;
  struct stat a, b;
  FILE *in, *out;
  size_t k;
  int ok;
  if (stat(from, &a) != 0 || !S_ISREG(a.st_mode) || plat_kind(to) == PLAT_DIR)
    return 0;
  out = create_tmp(to, 0, &block, &tmp);
  if (out == NULL) return 0;
  ok = fstat(fileno(out), &b) == 0 && a.st_dev != b.st_dev;
  in = ok ? fopen(from, "rb") : NULL;
  if (in == NULL) ok = 0;
  while (ok && (k = fread(buf, 1, sizeof buf, in)) > 0)
    if (fwrite(buf, 1, k, out) != k) ok = 0;
  if (in != NULL) { if (ferror(in)) ok = 0; fclose(in); }
  if (fclose(out) != 0) ok = 0;
  if (ok && rename(tmp, to) != 0) ok = 0;
  if (!ok) remove(tmp); else remove(from);
  free(block);
  return ok;
}

int plat_rename(const char *from, const char *to)
{
  return rename(from, to) == 0 || rename_copy(from, to);
}
#else
/* C's rename need not replace: then 'to' goes to a backup name first
** and comes back if 'from' cannot take its place. */
int plat_rename(const char *from, const char *to)
{
  char *block, *bak;
  FILE *fp;
  int ok;
  if (rename(from, to) == 0) return 1;
  if (plat_kind(to) != PLAT_FILE) return 0;
  fp = create_tmp(to, 0, &block, &bak);       /* a name free for the backup */
  if (fp == NULL) return 0;
  fclose(fp);
  remove(bak);
  ok = rename(to, bak) == 0;
  if (ok && rename(from, to) != 0) {
    rename(bak, to);
    ok = 0;
  }
  if (ok) remove(bak);
  free(block);
  return ok;
}
#endif
/* malloc with a size header in front; counts bytes in use and the peak.
** plat_fail_after's countdown makes a chosen allocation return NULL. */
void *plat_alloc(unsigned long n)
{
  unsigned char *p;
  if (plat_n_fail != 0) {
    plat_n_fail--;
    if (plat_n_fail == 0) return NULL;
  }
  if (n > (unsigned long)((size_t)-1) - PLAT_HDR) return NULL;
  if (plat_n_limit != 0 && n > plat_n_limit - plat_n_inuse) {
    plat_n_hit = 1;
    return NULL;
  }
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

unsigned long plat_memory(void)
{
  return 0;                   /* malloc's: not fixed */
}

void plat_budget(unsigned long limit)
{
  plat_n_limit = limit != 0 && limit < plat_n_inuse ? plat_n_inuse : limit;
  plat_n_hit = 0;
  plat_n_peak = plat_n_inuse;
}

int plat_budget_hit(void)
{
  return plat_n_hit;
}

/* Test hook: the nth allocation from now returns NULL (n = 1: the next
** one); once, then allocation works again.  0 turns the hook off. */
void plat_fail_after(unsigned long n)
{
  plat_n_fail = n;
}

/* Monotonic microseconds, wrapping modulo 2^32 or 2^64 (unsigned). */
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
#if PLAT_POSIX
  return isatty(2);
#else
  return 0;
#endif
}

const char *plat_env(const char *name)
{
  return getenv(name);
}

void plat_progress(const char *s)
{
  if (plat_err_tty()) plat_err(s);
}

#if ZB_CHECKS
/* A broken invariant (ZB_CHECK, zb_conf.h; on only in the sanitizer
** builds): say where, then abort, which every sanitizer test and fuzzer
** reports as a crash. */
void plat_check_fail(const char *file, int line, const char *what)
{
  fprintf(stderr, "%s:%d: check failed: %s\n", file, line, what);
  fflush(stderr);
  abort();
}
#endif
