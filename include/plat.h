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
/* Renames 'from' to 'to', replacing a file 'to' (never a folder) without
** ever removing it first: where the system's rename cannot replace, 'to'
** is renamed to a unique backup name, 'from' to 'to', the backup removed
** (put back if the second rename failed). */
int plat_rename(const char *from, const char *to);
int plat_remove(const char *name);

/* Output files (the run's images, --raw, --dump).  plat_create makes a
** new file exclusively (hosted POSIX: open O_CREAT|O_EXCL, so never
** through a symlink; DOS: INT 21h AH=5Bh) under a unique temporary name
** in target's own folder and keeps the pair pending.  plat_commit puts
** every pending file in place (plat_rename, in the order created) only
** if every one of them was created and written whole (plat_close said
** so), else removes them all and returns 0; a rename that fails (the
** target became a folder meanwhile) stops it, the rest are removed,
** those renamed before it stay, and its target's name goes into bad
** (n bytes; "" when a file failed before).  plat_discard removes every pending
** file.  Pending files are removed at exit, and on the hosted POSIX
** build when SIGINT, SIGTERM or SIGHUP ends the program (SIGXFSZ is
** ignored there: the write fails instead). */
plat_file *plat_create(const char *target);          /* NULL: failed         */
int plat_commit(char *bad, int n);
void plat_discard(void);
enum { PLAT_NONE, PLAT_FILE, PLAT_DIR };
int plat_kind(const char *path);     /* what is there: PLAT_NONE/FILE/DIR    */
/* 1 when a new file can be made in path's folder (one is created there
** exclusively and removed at once). */
int plat_can_create(const char *path);
/* The system's reason the last plat_create or plat_can_create failed
** ("No such file or directory"; hosted: strerror, DOS: its error code's
** meaning), "" when not known. */
const char *plat_why(void);

void *plat_alloc(unsigned long n);                   /* NULL: out of memory  */
void plat_free(void *p);
unsigned long plat_peak(void);                       /* peak bytes allocated */
unsigned long plat_inuse(void);                      /* bytes allocated now  */
/* The bytes the system offers plat_alloc: DOS, the arena (the XMS block it
** found), ZBEM.COM's default budget; 0 when not fixed (hosted: malloc). */
unsigned long plat_memory(void);
/* The memory budget (issue 16): plat_alloc refuses an allocation that
** would take the bytes in use above limit (0: no limit but the system's;
** DOS: the arena, the XMS block it found, is one anyway) and notes it;
** plat_budget_hit says whether one was refused for the budget (or the
** arena) since the last plat_budget, which also restarts the peak at the
** bytes in use. */
void plat_budget(unsigned long limit);
int plat_budget_hit(void);
/* Test hook: make the Nth allocation from now fail (0: never). */
void plat_fail_after(unsigned long n);

unsigned long plat_us(void);      /* monotonic microseconds, wraps          */
void plat_err(const char *s);     /* to the console's error stream          */
void plat_out(const char *s);     /* to standard output                     */
int plat_err_tty(void);           /* error stream is a terminal?            */
/* A progress line, to the screen only: nothing unless the error stream
** is a terminal, and never copied into a file (DOS: not into a
** redirected standard output, where plat_err copies its messages). */
void plat_progress(const char *s);
/* The environment's value of name (hosted: getenv), 0 if unset or where
** there is none (DOS). */
const char *plat_env(const char *name);
/* Shows a w x h image of palette indices on the screen (DOS: VGA mode
** 13h, dac = 256 x (r, g, b) 6-bit); idx NULL: back to text.  0 where
** there is no screen (hosted). */
int plat_show(const unsigned char *idx, int w, int h,
              const unsigned char *dac);

#endif
