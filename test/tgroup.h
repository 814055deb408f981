/*
** tgroup.h -- the reporter of every C test (C99, test only; the shell
** tests' counterpart is test/tlib.sh).  Every check prints one line,
** "name... ok" or "name... FAILED: why", and counts in npass or nfail;
** t_finish() closes the run with "N passed, N failed" and returns the
** exit status.  Output is flushed line by line, so a test that crashes
** still shows how far it got.
**
** One-check forms:
**   t_check(name, ok, fmt, ...)    why = fmt, ... (shown on failure only)
**   t_report(name, ok, fmt, ...)   the same, and "name... ok (details)"
**   t_expect(name, ok, want, got)  why = "expected WANT got GOT" (doubles)
**   t_skip(name, fmt, ...)         "name... skipped (why)", not counted
** Groups (many checks, one line): g_begin(&g, name), then g_ok(&g, ok,
** fmt, ...) per check or g_fail(&g, fmt, ...), then g_end(&g): the group
** counts its checks, keeps the first failure's message and passes or fails
** as a whole.
**   int main(void) { ...; return t_finish(); }
*/
#ifndef TGROUP_H
#define TGROUP_H

#include <stdarg.h>
#include <stdio.h>

#if defined(__GNUC__) || defined(__clang__)
#define T_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define T_PRINTF(f, a)
#endif

static int npass, nfail;

/* The closing line; the exit status (0: every check passed). */
static inline int t_finish(void)
{
  printf("%d passed, %d failed\n", npass, nfail);
  fflush(stdout);
  return nfail != 0;
}

static inline void t_vline(const char *name, int ok, int details, const char *f,
                           va_list ap)
{
  if (ok) {
    npass++;
    printf("%s... ok", name);
    if (details) {
      printf(" (");
      vprintf(f, ap);
      printf(")");
    }
  } else {
    nfail++;
    printf("%s... FAILED: ", name);
    vprintf(f, ap);
  }
  printf("\n");
  fflush(stdout);
}

/* One check: "name... ok" or "name... FAILED: " and fmt's text. */
static inline void t_check(const char *name, int ok, const char *f, ...) T_PRINTF(3, 4);
static inline void t_check(const char *name, int ok, const char *f, ...)
{
  va_list ap;
  va_start(ap, f);
  t_vline(name, ok, 0, f, ap);
  va_end(ap);
}

/* One check whose details are shown either way: "name... ok (text)". */
static inline void t_report(const char *name, int ok, const char *f, ...) T_PRINTF(3, 4);
static inline void t_report(const char *name, int ok, const char *f, ...)
{
  va_list ap;
  va_start(ap, f);
  t_vline(name, ok, 1, f, ap);
  va_end(ap);
}

/* One check of a number: "name... FAILED: expected WANT got GOT". */
static inline void t_expect(const char *name, int ok, double want, double got)
{
  t_check(name, ok, "expected %.10g got %.10g", want, got);
}

/* A check that could not run here (a tool missing): shown, not counted. */
static inline void t_skip(const char *name, const char *f, ...) T_PRINTF(2, 3);
static inline void t_skip(const char *name, const char *f, ...)
{
  va_list ap;
  printf("%s... skipped (", name);
  va_start(ap, f);
  vprintf(f, ap);
  va_end(ap);
  printf(")\n");
  fflush(stdout);
}

typedef struct grp {
  const char *name;
  long checks, fails;
  char msg[600];
} grp;

static inline void g_begin(grp *g, const char *name)
{
  g->name = name;
  g->checks = g->fails = 0;
  g->msg[0] = 0;
}

static inline void g_vfail(grp *g, const char *f, va_list ap)
{
  if (g->fails++ == 0) vsnprintf(g->msg, sizeof g->msg, f, ap);
}

static inline void g_fail(grp *g, const char *f, ...) T_PRINTF(2, 3);
static inline void g_fail(grp *g, const char *f, ...)
{
  va_list ap;
  va_start(ap, f);
  g_vfail(g, f, ap);
  va_end(ap);
}

/* One check of g: counted; when !ok, a failure with message f. */
static inline void g_ok(grp *g, int ok, const char *f, ...) T_PRINTF(3, 4);
static inline void g_ok(grp *g, int ok, const char *f, ...)
{
  g->checks++;
  if (!ok) {
    va_list ap;
    va_start(ap, f);
    g_vfail(g, f, ap);
    va_end(ap);
  }
}

static inline void g_end(grp *g)
{
  if (g->fails == 0) {
    printf("%s (%ld checks)... ok\n", g->name, g->checks);
    npass++;
  } else {
    printf("%s... FAILED: %s (%ld of %ld checks failed)\n", g->name, g->msg,
           g->fails, g->checks);
    nfail++;
  }
  fflush(stdout);
}

#endif
