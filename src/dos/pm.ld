/*
** pm.ld -- GNU ld script of the 32-bit ZBEM.COM (DOS_MODEL=pm32): an MZ
** load module whose offset 0 is the segment base B of every descriptor.
** The real-mode stub (crt0_pm.S, section .stub) comes first and must stay
** below 64 KB; then the gcc -m32 code and data, .bss with a 64 KB stack.
** The whole image must fit conventional memory with room to spare: at
** most 512 KB, which leaves 128 KB of the 640 for DOS, its drivers and
** the PSP (DOS 5 and 6 with HIMEM and DOS=HIGH leave about 600 KB free;
** DOSBox 630 KB).
*/
OUTPUT_FORMAT("elf32-i386")
OUTPUT_ARCH(i386)
ENTRY(_start)

DOS_STACK = 65536;

SECTIONS
{
  . = 0;
  .stub : { *(.stub) }
  .text : { _text = .; *(.text .text.*) }
  _etext = .;
  .rodata : { *(.rodata .rodata.*) }
  .data : { *(.data .data.*) }
  . = ALIGN(16);
  _edata = .;
  .bss (NOLOAD) : {
    __bss_start = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(16);
    . += DOS_STACK;
    _stack32_top = .;
    __bss_end = .;
  }
  _end = .;
  dos_heap0 = ALIGN(_end, 16);   /* arena fallback: conventional memory */
  /DISCARD/ : { *(.comment) *(.note .note.*) *(.eh_frame .eh_frame_hdr) }
}

ASSERT(_stub_end <= 0xFFF0, "ZBEM.COM: the real-mode stub passes 64 KB")
ASSERT(_end <= 0x80000, "ZBEM.COM: image + bss + stack exceed 512 KB")
