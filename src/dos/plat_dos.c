/*
** plat_dos.c -- the DOS platform layer (plat.h) of ZBEM.COM, 386 or later,
** no FPU.  Two builds share it (src/dos/dos.mk): pm32, the default, 32-bit
** code in protected mode under the small extender of crt0_pm.S (which
** drops to real mode for every DOS, BIOS and XMS call: ZB_DOS_PM32), and
** tiny, gcc -m16 code in one 64 KB real-mode segment (crt0.S; the engine
** is too large for it).
**
**   files    INT 21h handle calls.  DOS only sees 16-bit offsets in our
**            segment, so every transfer goes through a buffer in the .COM
**            segment (each open file has one; names use a shared one).
**   memory   one XMS block (the largest free, allocated, locked, its
**            linear address turned into a DS-relative 32-bit pointer:
**            linear - DS*16), carved by a first-fit free list with 16-byte
**            size headers.  Without XMS: conventional memory above the
**            .COM's 64 KB.  Reached with 32-bit offsets: flat 4 GB
**            segments in pm32; in tiny, unreal mode, which real hardware
**            needs for them (crt0.S: dos_unreal).
**   clock    PIT channel 0 reprogrammed to mode 2 (rate unchanged, 18.2 Hz
**            interrupts, monotonic count), latched and joined with the BIOS
**            tick count at 0040:006C; restored to mode 3 on exit.
**   console  INT 21h writes to handles 1 and 2, '\n' sent as CR LF.  When
**            standard output is redirected to a file, error text goes there
**            too (DOS shells cannot redirect handle 2).
**   display  plat_show: VGA mode 13h, DAC and a centred blit.
** plat_dos_start (called by crt0.S) parses the PSP command tail into
** argc/argv, sets everything up, calls main and undoes it all.  The
** file-scope variables are the platform's own books (one program, one
** machine), not engine state.
*/
#include <stddef.h>
#include "plat.h"

/* ---- machine helpers (crt0.S) ---- */

typedef struct dos_regs {
  unsigned long eax, ebx, ecx, edx, esi, edi, es, flags, ds;
} dos_regs;

void dos_int10(dos_regs *r);
void dos_int21(dos_regs *r);
void dos_int2f(dos_regs *r);
void dos_xms(dos_regs *r);
int dos_unreal(void);
void dos_iret(void);
void dos_exit(int rc);
extern unsigned short dos_xms_entry[2];
extern unsigned long dos_base;          /* linear address of pointer 0  */
extern unsigned long dos_psp;           /* linear address of the PSP    */
extern volatile unsigned long dos_pm_ticks; /* IRQ0s in protected mode */
extern char dos_heap0[];                /* end of the program's memory  */

int main(int argc, char **argv);
int plat_dos_start(void);
void plat_dos_fatal(int vec, unsigned long w1, unsigned long w2);
int plat_show(const unsigned char *idx, int w, int h,
              const unsigned char *dac);

void *memset(void *d, int c, size_t n);
void *memcpy(void *d, const void *s, size_t n);

#define CARRY 1UL

static void outb(unsigned port, unsigned v)
{
  __asm__ __volatile__("outb %b0, %w1" : : "a"(v), "Nd"(port));
}

static unsigned inb(unsigned port)
{
  unsigned char v;
  __asm__ __volatile__("inb %w1, %b0" : "=a"(v) : "Nd"(port));
  return v;
}

/* BIOS tick count (18.2 Hz) at linear 0x46C, through FS = 0. */
static unsigned long bios_ticks(void)
{
  unsigned long t;
  __asm__ __volatile__("movl %%fs:0x46c, %0" : "=r"(t));
  return t;
}

/* The C pointer to a linear address (PSP fields, video memory, XMS):
** linear - base, wrapping below the base; laundered through asm so that
** gcc does not treat a small constant as a null-pointer offset. */
static void *lin_ptr(unsigned long lin)
{
  void *p;
  unsigned long off = lin - dos_base;
  __asm__("" : "=r"(p) : "0"(off));
  return p;
}

static unsigned long ptr_lin(const void *p)
{
  return (unsigned long)p + dos_base;
}

static void regs_clear(dos_regs *r)
{
  memset(r, 0, sizeof *r);
  r->es = r->ds = dos_base >> 4;
}

/* DS:DX for DOS: a buffer below 1 MB (statics and the stack are). */
static void regs_buf(dos_regs *r, const void *p)
{
  unsigned long l = ptr_lin(p);
  r->ds = l >> 4;
  r->edx = l & 15;
}

/* INT 21h; returns 0 when DOS sets the carry flag (error). */
static int int21(dos_regs *r)
{
  dos_int21(r);
  return (r->flags & CARRY) == 0;
}

/* ---- files ---- */

#define PLAT_NFILES 4
#define PLAT_FBUF 1024

struct plat_file {
  int used;                       /* slot taken                        */
  int write;                      /* opened for writing                */
  int failed;                     /* a write came back short           */
  int eof;                        /* reads reached the end             */
  unsigned handle;                /* DOS file handle                   */
  unsigned pos, len;              /* read: next byte, bytes in buf;
                                     write: bytes waiting in buf       */
  struct plat_pend *pend;         /* plat_create's file: its entry     */
  unsigned char buf[PLAT_FBUF];   /* in our segment: DOS can reach it  */
};

static plat_file plat_files[PLAT_NFILES];

#define PEND_NAME 80                  /* = the name bounce buffers' size */

typedef struct plat_pend {            /* a pending output (plat_create) */
  struct plat_pend *next;
  plat_file *file;                    /* still open, else NULL          */
  int failed;                         /* a write or the close failed    */
  char tmp[PEND_NAME], target[PEND_NAME];
} plat_pend;

static char plat_name[2][PEND_NAME];  /* file names for DOS (bounce)    */

/* Copies a C string into a name bounce buffer; 0 if it is too long. */
static int name_copy(int k, const char *s)
{
  int i;
  for (i = 0; s[i] != '\0'; i++)
    if (i >= (int)sizeof plat_name[k] - 1) return 0;
  memcpy(plat_name[k], s, (size_t)i + 1);
  return 1;
}

/* A free file slot for an open DOS handle. */
static plat_file *file_slot(unsigned handle, int write)
{
  plat_file *f = NULL;
  int i;
  for (i = 0; i < PLAT_NFILES; i++)
    if (!plat_files[i].used) { f = &plat_files[i]; break; }
  if (f == NULL) return NULL;
  f->used = 1;
  f->write = write != 0;
  f->failed = 0;
  f->eof = 0;
  f->handle = handle;
  f->pos = f->len = 0;
  f->pend = NULL;
  return f;
}

/* INT 21h on a name: ax, the name in DS:DX; 0: DOS said no (its error
** code in *code when code is not NULL). */
static int name_call(unsigned long ax, unsigned long cx, const char *name,
                     unsigned long *ret, unsigned long *code)
{
  dos_regs r;
  if (!name_copy(0, name)) { if (code) *code = 0; return 0; }
  regs_clear(&r);
  r.eax = ax;
  r.ecx = cx;
  regs_buf(&r, plat_name[0]);
  if (!int21(&r)) { if (code) *code = r.eax & 0xFFFF; return 0; }
  if (ret) *ret = r.eax & 0xFFFF;
  if (code) *code = r.ecx & 0xFFFF;     /* (4300h: the attributes) */
  return 1;
}

static void handle_close(unsigned handle)
{
  dos_regs r;
  regs_clear(&r);
  r.eax = 0x3E00;
  r.ebx = handle;
  int21(&r);
}

plat_file *plat_open(const char *name, int write)
{
  unsigned long h;
  plat_file *f;
  if (!name_call(write ? 0x3C00UL : 0x3D00UL, 0, name, &h, NULL)) return NULL;
  f = file_slot((unsigned)h, write);             /* create / open to read */
  if (f == NULL) handle_close((unsigned)h);
  return f;
}

/* Sends the write buffer to DOS; marks the file failed when short. */
static void file_flush(plat_file *f)
{
  dos_regs r;
  if (f->len == 0) return;
  regs_clear(&r);
  r.eax = 0x4000;
  r.ebx = f->handle;
  r.ecx = f->len;
  regs_buf(&r, f->buf);
  if (!int21(&r) || (r.eax & 0xFFFF) != f->len) f->failed = 1;
  f->len = 0;
}

long plat_read(plat_file *f, void *buf, long n)
{
  unsigned char *d = (unsigned char *)buf;
  long got = 0;
  dos_regs r;
  if (f == NULL || f->write || n < 0) return -1;
  while (got < n) {
    unsigned k;
    if (f->pos == f->len) {
      if (f->eof) break;
      regs_clear(&r);
      r.eax = 0x3F00;
      r.ebx = f->handle;
      r.ecx = PLAT_FBUF;
      regs_buf(&r, f->buf);
      if (!int21(&r)) return got ? got : -1;
      f->pos = 0;
      f->len = (unsigned)(r.eax & 0xFFFF);
      if (f->len == 0) { f->eof = 1; break; }
    }
    k = f->len - f->pos;
    if ((long)k > n - got) k = (unsigned)(n - got);
    memcpy(d + got, f->buf + f->pos, k);
    f->pos += k;
    got += k;
  }
  return got;
}

long plat_write(plat_file *f, const void *buf, long n)
{
  const unsigned char *s = (const unsigned char *)buf;
  long put = 0;
  if (f == NULL || !f->write || n < 0) return -1;
  while (put < n) {
    unsigned k = PLAT_FBUF - f->len;
    if ((long)k > n - put) k = (unsigned)(n - put);
    memcpy(f->buf + f->len, s + put, k);
    f->len += k;
    put += k;
    if (f->len == PLAT_FBUF) file_flush(f);
    if (f->failed) return put - (long)k;
  }
  return put;
}

int plat_close(plat_file *f)
{
  dos_regs r;
  int ok;
  if (f == NULL || !f->used) return 0;
  if (f->write) file_flush(f);
  ok = !f->failed;
  regs_clear(&r);
  r.eax = 0x3E00;
  r.ebx = f->handle;
  if (!int21(&r)) ok = 0;
  f->used = 0;
  if (f->pend != NULL) {
    f->pend->file = NULL;
    if (!ok) f->pend->failed = 1;
    f->pend = NULL;
  }
  return ok;
}

int plat_remove(const char *name)
{
  return name_call(0x4100UL, 0, name, NULL, NULL);
}

int plat_kind(const char *path)
{
  unsigned long attr;
  if (!name_call(0x4300UL, 0, path, NULL, &attr)) return PLAT_NONE;
  return (attr & 0x10) ? PLAT_DIR : PLAT_FILE;
}

/* DOS rename (56h): fails when 'to' exists. */
static int dos_rename(const char *from, const char *to)
{
  dos_regs r;
  if (!name_copy(0, from) || !name_copy(1, to)) return 0;
  regs_clear(&r);
  r.eax = 0x5600;
  regs_buf(&r, plat_name[0]);
  r.es = ptr_lin(plat_name[1]) >> 4;
  r.edi = ptr_lin(plat_name[1]) & 15;
  return int21(&r);
}

/* ---- output files: unique temporaries, renamed in place at the end ---- */

static plat_pend *pend_head = NULL;   /* in the order created           */
static plat_pend **pend_tail = &pend_head;
static int pend_bad = 0;              /* a plat_create failed since the
                                         last commit or discard         */
static unsigned long pend_seq = 0;    /* name counter, seeded by ticks  */

static void *mem_take(unsigned long n);

/* A name in the folder of path (its text up to the last \ / or :):
** ZBxxxxxx.ext, 8.3, xxxxxx a hex counter.  0 if it would not fit. */
static int unique_name(const char *path, const char *ext, char *out)
{
  static const char hex[] = "0123456789ABCDEF";
  int n = 0, d = 0, i;
  unsigned long v;
  while (path[n] != '\0') {
    if (path[n] == '\\' || path[n] == '/' || path[n] == ':') d = n + 1;
    n++;
  }
  if (d + 13 > PEND_NAME) return 0;
  if (pend_seq == 0) pend_seq = (bios_ticks() * 2654435761UL) >> 8;
  v = ++pend_seq & 0xFFFFFFUL;
  memcpy(out, path, (size_t)d);
  out[d] = 'Z'; out[d + 1] = 'B';
  for (i = 0; i < 6; i++) out[d + 2 + i] = hex[(v >> (20 - 4 * i)) & 15];
  out[d + 8] = '.';
  memcpy(out + d + 9, ext, 4);
  return 1;
}

static unsigned long create_code = 0;  /* DOS error of the last failure */

const char *plat_why(void)
{
  switch (create_code) {
  case 0x02: return "file not found";
  case 0x03: return "path not found";
  case 0x04: return "too many open files";
  case 0x05: return "access denied";
  case 0x13: return "disk write-protected";
  case 0x50: return "file exists";
  default: return "";
  }
}

/* Creates a new file under a fresh name for path (INT 21h 5Bh: fails
** when the name exists; then the next name, 100 tried); its handle. */
static int create_new(const char *path, char *name, unsigned long *h)
{
  int tries;
  unsigned long code;
  create_code = 0;
  for (tries = 0; tries < 100; tries++) {
    if (!unique_name(path, "$$$", name)) return 0;
    if (name_call(0x5B00UL, 0, name, h, &code)) return 1;
    create_code = code;
    if (code != 0x50) return 0;                  /* 50h: file exists */
  }
  return 0;
}

plat_file *plat_create(const char *target)
{
  plat_pend *p = NULL;
  plat_file *f = NULL;
  unsigned long h;
  int n = 0;
  while (target[n] != '\0') n++;
  if (n < PEND_NAME) p = (plat_pend *)mem_take(sizeof *p);
  if (p != NULL && create_new(target, p->tmp, &h)) {
    f = file_slot((unsigned)h, 1);
    if (f == NULL) { handle_close((unsigned)h); plat_remove(p->tmp); }
  }
  if (f == NULL) {
    plat_free(p);
    pend_bad = 1;
    return NULL;
  }
  memcpy(p->target, target, (size_t)n + 1);
  p->file = f;
  p->failed = 0;
  p->next = NULL;
  f->pend = p;
  *pend_tail = p;
  pend_tail = &p->next;
  return f;
}

/* Renames from onto to.  An existing to is first renamed to a backup
** name ZBxxxxxx.BAK in its folder and back again should from fail to take
** its place; the backup is removed at the end.  Between the two renames
** (two directory writes) to's old file exists only as the backup. */
int plat_rename(const char *from, const char *to)
{
  char bak[PEND_NAME];
  int k = plat_kind(to), tries;
  if (k == PLAT_DIR) return 0;
  if (k == PLAT_NONE) return dos_rename(from, to);
  for (tries = 0; tries < 100; tries++) {
    if (!unique_name(to, "BAK", bak)) return 0;
    if (plat_kind(bak) == PLAT_NONE) break;
  }
  if (tries == 100 || !dos_rename(to, bak)) return 0;
  if (!dos_rename(from, to)) {
    dos_rename(bak, to);
    return 0;
  }
  plat_remove(bak);
  return 1;
}

/* Takes every pending file off the list: renamed onto its target while
** ok stays 1, else (closed first: DOS must not delete an open file)
** removed. */
static int pend_finish(int ok, char *bad, int n)
{
  plat_pend *p;
  int i;
  if (bad != NULL && n > 0) bad[0] = '\0';
  while ((p = pend_head) != NULL) {
    if (p->file != NULL) { plat_close(p->file); ok = 0; }
    if (ok && !plat_rename(p->tmp, p->target)) {
      ok = 0;
      for (i = 0; i < n - 1 && p->target[i] != '\0'; i++) bad[i] = p->target[i];
      if (bad != NULL && n > 0) bad[i] = '\0';
    }
    if (!ok) plat_remove(p->tmp);
    pend_head = p->next;
    plat_free(p);
  }
  pend_tail = &pend_head;
  pend_bad = 0;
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

int plat_can_create(const char *path)
{
  char name[PEND_NAME];
  unsigned long h;
  if (!create_new(path, name, &h)) return 0;
  handle_close((unsigned)h);
  plat_remove(name);
  return 1;
}

/* ---- memory ---- */

/* Block header, 16 bytes so that every pointer handed out is 16-aligned.
** size: whole block with header; req: bytes asked for (books, like
** plat_std.c); next: free list link (address order); magic: in use. */
typedef struct mem_blk {
  unsigned long size, req;
  struct mem_blk *next;
  unsigned long magic;
} mem_blk;

#define MEM_HDR 16UL
#define MEM_MAGIC 0x5A42454DUL
#define MEM_FREE 0x46524545UL

static mem_blk *mem_list = NULL;      /* free blocks, address order       */
static unsigned long mem_total = 0;   /* bytes of the arena               */
static unsigned long mem_n_inuse = 0, mem_n_peak = 0, mem_n_fail = 0;
static unsigned mem_xms = 0;          /* XMS handle, 0: none              */
static unsigned long mem_n_limit = 0; /* plat_budget's, 0: the arena's     */
static int mem_n_hit = 0;             /* an allocation did not fit          */

/* First fit; splits the block when the rest can hold a header and 16
** bytes.  Off the books (req 0): plat_alloc keeps them, and the
** platform's own blocks (pending files) stay out of them. */
static void *mem_take(unsigned long n)
{
  mem_blk *b, **pb;
  unsigned long need;
  if (n > mem_total) return NULL;
  need = MEM_HDR + ((n + 15UL) & ~15UL);
  if (n == 0) need += 16;
  for (pb = &mem_list; (b = *pb) != NULL; pb = &b->next) {
    if (b->size < need) continue;
    if (b->size - need >= 2 * MEM_HDR) {
      mem_blk *t = (mem_blk *)(void *)((unsigned char *)b + need);
      t->size = b->size - need;
      t->next = b->next;
      t->magic = MEM_FREE;
      b->size = need;
      *pb = t;
    } else {
      *pb = b->next;
    }
    b->req = 0;
    b->magic = MEM_MAGIC;
    b->next = NULL;
    return (unsigned char *)b + MEM_HDR;
  }
  return NULL;
}

/* mem_take on the books; the plat_fail_after countdown fails a chosen
** allocation. */
void *plat_alloc(unsigned long n)
{
  unsigned char *p;
  if (mem_n_fail != 0) {
    mem_n_fail--;
    if (mem_n_fail == 0) return NULL;
  }
  if (mem_n_limit != 0 && n > mem_n_limit - mem_n_inuse) p = NULL;
  else p = (unsigned char *)mem_take(n);
  if (p == NULL) { mem_n_hit = 1; return NULL; }  /* budget or arena: both */
  ((mem_blk *)(void *)(p - MEM_HDR))->req = n;
  mem_n_inuse += n;
  if (mem_n_inuse > mem_n_peak) mem_n_peak = mem_n_inuse;
  return p;
}

/* Returns the block to the address-ordered list and merges it with
** free neighbours.  A pointer without the magic is ignored. */
void plat_free(void *p)
{
  mem_blk *b, *prev = NULL, *cur;
  if (p == NULL) return;
  b = (mem_blk *)(void *)((unsigned char *)p - MEM_HDR);
  if (b->magic != MEM_MAGIC) {
    plat_err("plat_free: bad pointer\n");
    return;
  }
  b->magic = MEM_FREE;
  mem_n_inuse -= b->req;
  for (cur = mem_list; cur != NULL && cur < b; cur = cur->next) prev = cur;
  b->next = cur;
  if (cur != NULL && (unsigned char *)b + b->size == (unsigned char *)cur) {
    b->size += cur->size;
    b->next = cur->next;
  }
  if (prev == NULL) {
    mem_list = b;
  } else if ((unsigned char *)prev + prev->size == (unsigned char *)b) {
    prev->size += b->size;
    prev->next = b->next;
  } else {
    prev->next = b;
  }
}

unsigned long plat_peak(void) { return mem_n_peak; }
unsigned long plat_inuse(void) { return mem_n_inuse; }
unsigned long plat_memory(void) { return mem_total; }
void plat_fail_after(unsigned long n) { mem_n_fail = n; }
void plat_budget(unsigned long limit)
{
  mem_n_limit = limit != 0 && limit < mem_n_inuse ? mem_n_inuse : limit;
  mem_n_hit = 0;
  mem_n_peak = mem_n_inuse;
}
int plat_budget_hit(void) { return mem_n_hit; }

/* The arena: the largest free XMS block (locked, A20 on), else the
** conventional memory between our segment's end and the top of memory
** (PSP word 2).  Returns bytes available, 0: none. */
static unsigned long mem_init(void)
{
  dos_regs r;
  unsigned long lin = 0, size = 0;
  regs_clear(&r);
  r.eax = 0x4300;
  dos_int2f(&r);
  if ((r.eax & 0xFF) == 0x80) {
    regs_clear(&r);
    r.eax = 0x4310;
    dos_int2f(&r);
    dos_xms_entry[0] = (unsigned short)(r.ebx & 0xFFFF);
    dos_xms_entry[1] = (unsigned short)(r.es & 0xFFFF);
    regs_clear(&r);
    r.eax = 0x0500;                         /* local enable A20 */
    dos_xms(&r);
    regs_clear(&r);
    r.eax = 0x0800;                         /* largest free block, KB */
    dos_xms(&r);
    size = r.eax & 0xFFFF;
    if (size > 0) {
      unsigned long kb = size;
      regs_clear(&r);
      r.eax = 0x0900;
      r.edx = kb;
      dos_xms(&r);
      if ((r.eax & 0xFFFF) == 1) {
        mem_xms = (unsigned)(r.edx & 0xFFFF);
        regs_clear(&r);
        r.eax = 0x0C00;
        r.edx = mem_xms;
        dos_xms(&r);
        if ((r.eax & 0xFFFF) == 1) {
          lin = ((r.edx & 0xFFFF) << 16) | (r.ebx & 0xFFFF);
          size = kb * 1024UL;
        } else {
          regs_clear(&r);
          r.eax = 0x0A00;
          r.edx = mem_xms;
          dos_xms(&r);
          mem_xms = 0;
        }
      }
    }
  }
  if (mem_xms == 0) {                       /* conventional memory */
    unsigned long top = *(const unsigned short *)lin_ptr(dos_psp + 2) * 16UL;
    lin = ptr_lin(dos_heap0);
    size = top > lin ? top - lin : 0;
  }
  if (size < 4 * MEM_HDR) return 0;
  lin = (lin + 15UL) & ~15UL;
  size = (size - 16UL) & ~15UL;
  mem_list = (mem_blk *)lin_ptr(lin);
  mem_list->size = size;
  mem_list->next = NULL;
  mem_list->magic = MEM_FREE;
  mem_total = size;
  return size;
}

static void mem_fini(void)
{
  dos_regs r;
  if (mem_xms == 0) return;
  regs_clear(&r);
  r.eax = 0x0D00;
  r.edx = mem_xms;
  dos_xms(&r);
  regs_clear(&r);
  r.eax = 0x0A00;
  r.edx = mem_xms;
  dos_xms(&r);
  regs_clear(&r);
  r.eax = 0x0600;                           /* local disable A20 */
  dos_xms(&r);
  mem_xms = 0;
}

/* ---- clock ---- */

static unsigned long clk_t0 = 0;      /* BIOS ticks at start              */
static unsigned long clk_last = 0;    /* last value returned              */

/* All timer ticks: the BIOS count (real mode) plus those taken in
** protected mode (pm32 build; 0 in the tiny build). */
static unsigned long clk_ticks(void)
{
  return bios_ticks() + dos_pm_ticks;
}

static void clk_init(void)
{
  __asm__ __volatile__("cli");
  outb(0x43, 0x34);                   /* channel 0, lo/hi, mode 2, binary */
  outb(0x40, 0);
  outb(0x40, 0);                      /* 65536: the BIOS rate, 18.2 Hz    */
  __asm__ __volatile__("sti");
  clk_t0 = clk_ticks();
}

/* PIT back to mode 3; the ticks counted in protected mode are given
** to the BIOS count so that the DOS clock does not lose the run. */
static void clk_fini(void)
{
  unsigned long t;
  __asm__ __volatile__("cli");
  t = bios_ticks() + dos_pm_ticks;
  __asm__ __volatile__("movl %0, %%fs:0x46c" : : "r"(t) : "memory");
  dos_pm_ticks = 0;
  outb(0x43, 0x36);                   /* back to mode 3, as the BIOS set it */
  outb(0x40, 0);
  outb(0x40, 0);
  __asm__ __volatile__("sti");
}

/* Microseconds since start: ticks * 65536 + PIT counts elapsed, at
** 1193182 Hz (54925.493 us per tick, 0.838096 us per count), computed in
** 32 bits.  The tick count is read before and after the latch so that a
** tick in between is not mixed in; non-decreasing by construction. */
unsigned long plat_us(void)
{
  unsigned long t1, t2, dt, sub, us;
  do {
    t1 = clk_ticks();
    outb(0x43, 0x00);
    sub = inb(0x40);
    sub |= (unsigned long)inb(0x40) << 8;
    t2 = clk_ticks();
  } while (t1 != t2);
  sub = (65536UL - sub) & 0xFFFFUL;
  dt = t1 - clk_t0;
  us = dt * 54925UL + dt * 493UL / 1000UL + sub * 8381UL / 10000UL;
  if (us < clk_last && clk_last - us < 100000UL) us = clk_last;
  clk_last = us;
  return us;
}

/* ---- console ---- */

static int con_both = 0;              /* stdout is a file: errors there too */

/* Device information word of a handle (IOCTL 4400h), -1 on error. */
static long con_info(unsigned handle)
{
  dos_regs r;
  regs_clear(&r);
  r.eax = 0x4400;
  r.ebx = handle;
  if (!int21(&r)) return -1;
  return (long)(r.edx & 0xFFFF);
}

/* Writes a string to a DOS handle through a bounce buffer, '\n' as
** CR LF. */
static void con_write(unsigned handle, const char *s)
{
  char buf[130];
  dos_regs r;
  while (*s != '\0') {
    unsigned n = 0;
    while (*s != '\0' && n < 128) {
      if (*s == '\n') buf[n++] = '\r';
      buf[n++] = *s++;
    }
    regs_clear(&r);
    r.eax = 0x4000;
    r.ebx = handle;
    r.ecx = n;
    regs_buf(&r, buf);
    int21(&r);
  }
}

void plat_out(const char *s)
{
  con_write(1, s);
}

void plat_err(const char *s)
{
  con_write(2, s);
  if (con_both) con_write(1, s);
}

int plat_err_tty(void)
{
  long i = con_info(2);
  return i >= 0 && (i & 0x80) != 0 && (i & 0x03) != 0;
}

/* To the console only: never into the file that standard output was
** redirected to (plat_err copies its messages there: con_both). */
void plat_progress(const char *s)
{
  if (plat_err_tty()) con_write(2, s);
}

/* The environment is not read on DOS (the progress delay stays 1 s). */
const char *plat_env(const char *name)
{
  (void)name;
  return 0;
}

/* ---- display ---- */

static int vga_on = 0;                /* mode 13h set by plat_show */

static void vga_mode(unsigned m)
{
  dos_regs r;
  regs_clear(&r);
  r.eax = m;
  dos_int10(&r);
}

/* Shows a w x h image of palette indices in VGA mode 13h (320x200,
** centred, cropped when larger), with dac: 256 x (r, g, b), 6-bit.  The
** first call sets the mode; idx == NULL returns to text mode. */
int plat_show(const unsigned char *idx, int w, int h,
              const unsigned char *dac)
{
  unsigned char *scr = (unsigned char *)lin_ptr(0xA0000UL);
  int x0, y0, sx, sy, cw, ch, y, i;
  if (idx == NULL) {
    if (vga_on) vga_mode(0x0003);
    vga_on = 0;
    return 1;
  }
  if (w <= 0 || h <= 0 || dac == NULL) return 0;
  if (!vga_on) { vga_mode(0x0013); vga_on = 1; }
  outb(0x3C8, 0);
  for (i = 0; i < 768; i++) outb(0x3C9, dac[i] & 63);
  cw = w < 320 ? w : 320;
  ch = h < 200 ? h : 200;
  x0 = (320 - cw) / 2;
  y0 = (200 - ch) / 2;
  sx = (w - cw) / 2;
  sy = (h - ch) / 2;
  for (y = 0; y < ch; y++)
    memcpy(scr + (unsigned long)(y0 + y) * 320UL + (unsigned long)x0,
           idx + (unsigned long)(sy + y) * (unsigned long)w
               + (unsigned long)sx, (size_t)cw);
  return 1;
}

/* ---- start-up ---- */

#define ARG_MAX 32

/* Splits the PSP command tail (length at 80h, text from 81h, CR ends
** it) into words; double quotes group a word with spaces. */
static int args_parse(char *tail, char **argv)
{
  const unsigned char *psp = (const unsigned char *)lin_ptr(dos_psp + 0x80);
  unsigned len = psp[0], i;
  int argc = 1;
  char *p = tail;
  if (len > 126) len = 126;
  for (i = 0; i < len && psp[1 + i] != '\r'; i++) tail[i] = (char)psp[1 + i];
  tail[i] = '\0';
  argv[0] = (char *)"ZBEM";
  while (argc < ARG_MAX - 1) {
    char *o;
    int q = 0;
    while (*p == ' ' || *p == '\t') p++;
    if (*p == '\0') break;
    argv[argc++] = o = p;
    while (*p != '\0' && (q || (*p != ' ' && *p != '\t'))) {
      if (*p == '"') q = !q; else *o++ = *p;
      p++;
    }
    if (*p != '\0') p++;
    *o = '\0';
  }
  argv[argc] = NULL;
  return argc;
}

/* A CPU exception in protected mode (crt0_pm.S): says which, puts the
** machine back (PIT, XMS, video) and leaves with exit code 255. */
void plat_dos_fatal(int vec, unsigned long w1, unsigned long w2)
{
  static const char hex[] = "0123456789ABCDEF";
  char m[64];
  const char *h = "ZBEM: CPU exception ";
  int i, n = 0, k;
  unsigned long v[3];
  v[0] = (unsigned long)vec; v[1] = w1; v[2] = w2;
  while (*h != '\0') m[n++] = *h++;
  for (k = 0; k < 3; k++) {
    for (i = k == 0 ? 4 : 28; i >= 0; i -= 4) m[n++] = hex[(v[k] >> i) & 15];
    m[n++] = k < 2 ? ' ' : '\n';
  }
  m[n] = '\0';
  clk_fini();
  plat_err(m);
  plat_discard();                     /* closes and removes temporaries */
  mem_fini();
  if (vga_on) plat_show(NULL, 0, 0, NULL);
  dos_exit(255);
}

/* Called by crt0.S: sets up unreal mode, memory, clock, Ctrl-C; runs
** main; restores PIT, XMS, video.  Returns the exit code. */
int plat_dos_start(void)
{
  static char tail[128];
  static char *argv[ARG_MAX];
  dos_regs r;
  int argc, rc;
  long info;
  argc = args_parse(tail, argv);
  info = con_info(1);
  con_both = info >= 0 && (info & 0x80) == 0;
  if (!dos_unreal()) {
    plat_err("ZBEM: the CPU is in V86 mode (EMM386?): needs real mode\n");
    return 3;
  }
  regs_clear(&r);
  r.eax = 0x2523;                     /* Ctrl-C: ignored */
  r.edx = (unsigned long)dos_iret;    /* a real-mode handler in CS */
  int21(&r);
  if (mem_init() == 0) {
    plat_err("ZBEM: no memory beyond the 64 KB segment\n");
    return 3;
  }
  clk_init();
  rc = main(argc, argv);
  plat_discard();                     /* pending files nobody committed */
  clk_fini();
  mem_fini();
  if (vga_on) {
    /* wait for a key, then text mode: DOS character input (07h) reads
    ** standard input, so a redirected one (< KEY.TXT) answers it too */
    regs_clear(&r);
    r.eax = 0x0700;
    int21(&r);
    plat_show(NULL, 0, 0, NULL);
  }
  return rc;
}
