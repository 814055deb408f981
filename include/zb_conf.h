/*
** zb_conf.h -- settings of zbem: integer widths and compile-time knobs.
** Every knob is guarded by #ifndef so that -DNAME=value overrides it.
*/
#ifndef ZB_CONF_H
#define ZB_CONF_H

#include <limits.h>

/* zb_i32 / zb_u32: exactly 32-bit two's complement integers, chosen by
** limits.h (C89 has no stdint.h). */
#if INT_MAX == 2147483647 && UINT_MAX == 4294967295U
typedef int zb_i32;
typedef unsigned int zb_u32;
#define ZB_I32_MAX INT_MAX
#define ZB_I32_MIN INT_MIN
#elif LONG_MAX == 2147483647L
typedef long zb_i32;
typedef unsigned long zb_u32;
#define ZB_I32_MAX LONG_MAX
#define ZB_I32_MIN LONG_MIN
#else
#error "zbem needs a 32-bit int or long"
#endif

/* Largest image side accepted (keeps 28.4 edge products below 2^31). */
#ifndef ZB_MAX_RES
#define ZB_MAX_RES 1024
#endif

/* Default quality knobs (the scene's 'quality' statement and -q override). */
#ifndef ZB_DEF_SHADOW
#define ZB_DEF_SHADOW 0      /* shadow-buffer face size, texels; 0: chosen */
#endif                       /* per light from the image (rnd.c)          */
#ifndef ZB_SHADOW_AUTO_MIN
#define ZB_SHADOW_AUTO_MIN 256   /* the chosen size: at least this, ...   */
#endif
#ifndef ZB_SHADOW_AUTO_MAX
#define ZB_SHADOW_AUTO_MAX 768   /* ... at most this (a cube of six faces:
                                    13.5 MB at 4 bytes a texel) */
#endif
#ifndef ZB_DEF_ZEM
#define ZB_DEF_ZEM 64        /* environment-map face size, texels */
#endif
#ifndef ZB_DEF_TESS
#define ZB_DEF_TESS 0        /* segments around a curved primitive; 0: */
#endif                       /* adaptive, by ZB_DEF_TESSERR (tess.h)   */
#ifndef ZB_DEF_TESSERR
#define ZB_DEF_TESSERR 131072L  /* 2 degrees (16.16): the largest angle */
#endif                       /* between neighbouring facet normals of a
                                concave mirror (seg.h)                 */
#ifndef ZB_TESS_MAXTRIS
#define ZB_TESS_MAXTRIS 65536L  /* curved primitives' triangles, about  */
#endif
#ifndef ZB_DEF_RECV
#define ZB_DEF_RECV 1        /* reflected light at the eye's pixels (rcv.h) */
#endif
#ifndef ZB_DEF_FILTER
#define ZB_DEF_FILTER 1      /* reflected-light filter radius, texels */
#endif
#ifndef ZB_DEF_MEM           /* memory budget, bytes (--mem, 'memory') */
#ifdef ZB_DOS
#define ZB_DEF_MEM 0UL       /* ZBEM.COM: the XMS block it found (plat_dos.c) */
#else
#define ZB_DEF_MEM 16777216UL  /* hosted: 16 MB, a 486DLC PC's */
#endif
#endif
#ifndef ZB_DEF_LPSTEP
#define ZB_DEF_LPSTEP 2      /* light pass samples every 2nd shadow texel */
#endif

/* ZB_POSIX: 1 lets the hosted platform layer (src/plat_std.c) use POSIX
** for output files: exclusive creation (open O_CREAT|O_EXCL), stat, a
** rename that replaces, signal handlers that remove temporary files, the
** monotonic clock.  0: C89 stdio only -- the same files, with a portable
** fallback (a temporary name is checked free with fopen before it is
** created, which another program could race; no signal handling).
** Default: 1 on Unix-like systems.  The engine never looks at it. */
#ifndef ZB_POSIX
#if defined(__unix__) || defined(__unix) || (defined(__APPLE__) && defined(__MACH__))
#define ZB_POSIX 1
#else
#define ZB_POSIX 0
#endif
#endif

/* ZB_USE_ASM: 1 lets x86 GCC/clang builds use MUL and DIV inside the fixed
** point core (bit-identical to the portable C, proved by test/test_fix,
** which runs against both builds).  Default: on where available. */
#ifndef ZB_USE_ASM
#if defined(__GNUC__) && (defined(__i386__) || defined(__x86_64__))
#define ZB_USE_ASM 1
#else
#define ZB_USE_ASM 0
#endif
#endif

/* ZB_CHECKS: debug invariants (as Lua's lua_assert or Doom's RANGECHECK).
** ZB_CHECK(c) states what the code relies on -- span bounds, depths q in
** range, list order, step counts -- and costs nothing when ZB_CHECKS is 0
** (the default: c is not even evaluated).  The sanitizer builds (test/
** hard.mk: the ASan + UBSan zbem, the fuzz targets) set ZB_CHECKS=1: a
** false c then calls plat_check_fail, which the hosted platform layer
** (src/plat_std.c) implements as a message "FILE:LINE: check failed: c"
** and abort(), so every fuzzer and sanitizer test sees a broken invariant
** as a crash.  c must have no side effects. */
#ifndef ZB_CHECKS
#define ZB_CHECKS 0
#endif
#if ZB_CHECKS
void plat_check_fail(const char *file, int line, const char *what);
#define ZB_CHECK(c) ((c) ? (void)0 : plat_check_fail(__FILE__, __LINE__, #c))
#else
#define ZB_CHECK(c) ((void)0)
#endif

#endif
