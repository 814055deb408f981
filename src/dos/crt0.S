/*
** crt0.S -- start-up and machine helpers of ZBEM.COM (tiny model .COM,
** GNU as, .code16).  The C code is gcc -m16 output: 32-bit code with size
** prefixes, so every helper here is reached by calll (4-byte return
** address), returns with retl and takes its arguments by -mregparm=3
** (first in %eax, second in %edx, third in %ecx).
**
** _start          clears DF, zero-extends SP into ESP, clears EBP, zeroes
**                 .bss, sets FS = 0 (FS:linear reaches low memory: BIOS
**                 data, VGA), calls plat_dos_start (plat_dos.c), exits with
**                 DOS function 4Ch and its return value.
** dos_int10/15/16/21/2f   INT n with all registers from a dos_regs block
**                 (eax ebx ecx edx esi edi es flags ds, 32 bits each) and
**                 back; DS and ES are reset to the program's segment after.
** dos_exit        DOS function 4Ch with the code in %al.
** dos_xms         the same through the XMS driver's far entry point
**                 (dos_xms_entry, offset:segment, filled by plat_dos.c).
** dos_unreal      enters unreal mode: a moment of protected mode to load
**                 DS ES FS GS SS with 4 GB-limit 16-bit data descriptors,
**                 then back to real mode with the old selectors (the
**                 limits stay).  Returns 0 without doing it in V86 mode.
*/
        .code16

        .section .start, "ax"
        .globl  _start
_start:
        cld
        movzwl  %sp, %esp
        andl    $0xFFFFFFFC, %esp
        xorl    %ebp, %ebp
        movl    $__bss_start, %edi
        movl    $__bss_end, %ecx
        subl    %edi, %ecx
        xorb    %al, %al
        addr32 rep stosb
        xorw    %ax, %ax
        movw    %ax, %fs
        movw    %ds, %ax
        movzwl  %ax, %eax
        shll    $4, %eax
        movl    %eax, dos_base
        movl    %eax, dos_psp
        calll   plat_dos_start
        .globl  dos_exit
dos_exit:
        movb    $0x4C, %ah
        int     $0x21
        hlt

        .text

/* Body shared by the interrupt stubs: %eax = dos_regs *, \insn = the call. */
        .macro  REGCALL name, insn:vararg
        .globl  \name
\name:
        pushl   %ebp
        pushl   %ebx
        pushl   %esi
        pushl   %edi
        pushl   %eax
        movl    %eax, %ebp
        movw    24(%ebp), %es
        movl    0(%ebp), %eax
        movl    4(%ebp), %ebx
        movl    8(%ebp), %ecx
        movl    12(%ebp), %edx
        movl    16(%ebp), %esi
        movl    20(%ebp), %edi
        movw    32(%ebp), %ds
        \insn
        pushfl
        pushw   %ds
        pushw   %cs
        popw    %ds
        movl    6(%esp), %ebp
        movl    %eax, 0(%ebp)
        movl    %ebx, 4(%ebp)
        movl    %ecx, 8(%ebp)
        movl    %edx, 12(%ebp)
        movl    %esi, 16(%ebp)
        movl    %edi, 20(%ebp)
        xorl    %eax, %eax
        movw    %es, %ax
        movl    %eax, 24(%ebp)
        popw    %ax
        movl    %eax, 32(%ebp)
        popl    %eax
        movl    %eax, 28(%ebp)
        popl    %eax
        pushw   %cs
        popw    %es
        cld
        popl    %edi
        popl    %esi
        popl    %ebx
        popl    %ebp
        retl
        .endm

        REGCALL dos_int10, int $0x10
        REGCALL dos_int15, int $0x15
        REGCALL dos_int21, int $0x21
        REGCALL dos_int2f, int $0x2F
        REGCALL dos_xms, lcallw *%cs:dos_xms_entry

        .globl  dos_unreal
dos_unreal:
        smsw    %ax
        testb   $1, %al
        jz      1f
        xorl    %eax, %eax
        retl
1:      pushl   %ebx
        pushl   %edx
        xorl    %eax, %eax
        movw    %ds, %ax
        shll    $4, %eax
        addl    $dos_gdt, %eax
        movl    %eax, dos_gdtr + 2
        pushw   %ds
        pushw   %es
        pushw   %fs
        pushw   %gs
        movw    %ss, %bx
        cli
        lgdtl   dos_gdtr
        movl    %cr0, %eax
        orb     $1, %al
        movl    %eax, %cr0
        jmp     2f
2:      movw    $8, %dx
        movw    %dx, %ds
        movw    %dx, %es
        movw    %dx, %fs
        movw    %dx, %gs
        movw    %dx, %ss
        andb    $0xFE, %al
        movl    %eax, %cr0
        jmp     3f
3:      movw    %bx, %ss
        popw    %gs
        popw    %fs
        popw    %es
        popw    %ds
        sti
        popl    %edx
        popl    %ebx
        movl    $1, %eax
        retl

        .data
        .balign 8
/* null descriptor, then data: base 0, limit 4 GB (G=1), writable, 16-bit
** (B=0, so SS keeps 16-bit SP semantics for BIOS and DOS code). */
dos_gdt:
        .long   0, 0
        .word   0xFFFF, 0
        .byte   0, 0x92, 0x8F, 0
dos_gdtr:
        .word   15
        .long   0
        .globl  dos_xms_entry
dos_xms_entry:
        .word   0, 0
        .balign 4
        .globl  dos_base, dos_psp, dos_pm_ticks
dos_base:       .long   0       /* linear address of offset 0 (DS*16)  */
dos_psp:        .long   0       /* linear address of the PSP (= DS*16) */
dos_pm_ticks:   .long   0       /* always 0: no protected mode here    */

        .text
/* dos_iret: an interrupt handler that does nothing (Ctrl-C / Ctrl-Break
** are ignored so that the PIT and XMS are always restored on exit). */
        .globl  dos_iret
dos_iret:
        iret

        .section .note.GNU-stack, "", @progbits
