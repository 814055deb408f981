/*
** tgroup.h -- the check groups of test_fix and test_fmt (C99, test only):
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

static void g_begin(grp *g, const char *name)
{
  g->name = name;
  g->checks = g->fails = 0;
  g->msg[0] = 0;
}

static void g_fail(grp *g, const char *f, ...)
{
  if (g->fails++ == 0) {
    va_list ap;
    va_start(ap, f);
    vsnprintf(g->msg, sizeof g->msg, f, ap);
    va_end(ap);
  }
}

static void g_end(grp *g)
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
