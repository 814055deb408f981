/*
** plat.h -- the platform layer: the only door of the engine to the outside
** (files, memory, clock, console).  Two implementations: src/plat_std.c
** (hosted: stdio, malloc, clock) and src/dos/plat_dos.c (DOS: INT 21h through
** a low-memory bounce buffer, XMS memory, PIT timer).  Engine files never
** include stdio.h.  Functions return 0 on failure and non-0 on success
** unless said otherwise.
*/
#ifndef PLAT_H
#define PLAT_H

typedef struct plat_file plat_file;

plat_file *plat_open(const char *name, int write);   /* binary; NULL: failed */
long plat_read(plat_file *f, void *buf, long n);     /* bytes read, -1 error */
long plat_write(plat_file *f, const void *buf, long n); /* bytes written     */
int plat_close(plat_file *f);                        /* 0: a write failed    */
int plat_rename(const char *from, const char *to);   /* replaces 'to'        */
int plat_remove(const char *name);

void *plat_alloc(unsigned long n);                   /* NULL: out of memory  */
void plat_free(void *p);
unsigned long plat_peak(void);                       /* peak bytes allocated */
unsigned long plat_inuse(void);                      /* bytes allocated now  */
/* Test hook: make the Nth allocation from now fail (0: never). */
void plat_fail_after(unsigned long n);

unsigned long plat_us(void);      /* monotonic microseconds, wraps          */
void plat_err(const char *s);     /* to the console's error stream          */
void plat_out(const char *s);     /* to standard output                     */
int plat_err_tty(void);           /* error stream is a terminal?            */
/* Shows a w x h image of palette indices on the screen (DOS: VGA mode
** 13h, dac = 256 x (r, g, b) 6-bit); idx NULL: back to text.  0 where
** there is no screen (hosted). */
int plat_show(const unsigned char *idx, int w, int h,
              const unsigned char *dac);

#endif
