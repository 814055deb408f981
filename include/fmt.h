/*
** fmt.h -- tiny formatter (the engine has no stdio): fmt_str writes into a
** caller's buffer, always NUL-terminated, truncating at n-1 characters.
** Conversions: %s %c %d %ld %u %lu %x %lx %%, width and '-' and '0' flags,
** and %F: a 16.16 fx printed in decimal with 4 digits (%.Nf: N digits).
*/
#ifndef FMT_H
#define FMT_H

#include <stdarg.h>

int fmt_str(char *buf, int n, const char *f, ...);
int fmt_vstr(char *buf, int n, const char *f, va_list ap);
void fmt_err(const char *f, ...);   /* formatted to plat_err */
void fmt_out(const char *f, ...);   /* formatted to plat_out */

#endif
