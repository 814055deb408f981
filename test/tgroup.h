/*
** tgroup.h -- the check groups of test_fix, test_fmt and test_scn (C99,
** test only):
** a group counts its checks, keeps the first failure's message and prints
** one "name... ok" or "name... FAILED: ..." line; npass and nfail count
** groups for the closing "N passed, N failed" line.
*/
#ifndef TGROUP_H
#define TGROUP_H

#include <stdarg.h>
#include <stdio.h>

static int npass, nfail;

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

static inline void g_fail(grp *g, const char *f, ...)
{
  va_list ap;
  va_start(ap, f);
  g_vfail(g, f, ap);
  va_end(ap);
}

/* ** One check of g: counted; when !ok, a failure with message f. */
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
}

#endif
