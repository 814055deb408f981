/*
** com.ld -- GNU ld script of ZBEM.COM: tiny model, one 64 KB segment
** (CS = DS = ES = SS = PSP), image loaded at offset 100h.  Code, data,
** bss and an 8 KB stack must fit below 10000h: the link fails otherwise.
*/
OUTPUT_FORMAT("elf32-i386")
OUTPUT_ARCH(i386)
ENTRY(_start)

DOS_STACK = 8192;

SECTIONS
{
  . = 0x100;
  .text : {
    *(.start)
    *(.text .text.*)
  }
  _etext = .;
  .rodata : { *(.rodata .rodata.*) }
  .data : { *(.data .data.*) }
  _edata = .;
  .bss (NOLOAD) : {
    __bss_start = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end = .;
  }
  _end = .;
  dos_heap0 = 0x10000;   /* arena fallback: conventional memory past the segment */
  /DISCARD/ : { *(.comment) *(.note .note.*) *(.eh_frame .eh_frame_hdr) }
}

ASSERT(_end + DOS_STACK <= 0x10000,
       "ZBEM.COM: code + data + bss + 8 KB stack exceed the 64 KB segment")
