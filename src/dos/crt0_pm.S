/*
** crt0_pm.S -- start-up of the 32-bit ZBEM.COM (DOS_MODEL=pm32): a tiny
** DOS extender.  The engine does not fit the 64 KB of a tiny-model .COM,
** so the program is an MZ executable (DOS loads an MZ image whatever its
** extension) whose C code is ordinary gcc -m32 code running in 32-bit
** protected mode with segments based at the load address B (so a C
** pointer is linear - B, as in the tiny model), 4 GB limits, interrupts on.
**
** _start (real mode, CS = DS = SS = load segment): refuses V86 mode,
**   patches B into the GDT, saves the PIC mask, enters protected mode,
**   zeroes .bss, calls plat_dos_start, exits through DOS 4Ch.
** rm_call: every DOS/BIOS/XMS service: copies a dos_regs block to low
**   memory, drops to real mode (through a 16-bit protected-mode segment so
**   the real-mode segments keep 4 GB limits: unreal), restores the real
**   IDT and PIC mask, runs INT n or the XMS far call, and comes back.
** Protected-mode IDT: IRQ0 (vector 8, the BIOS PIC mapping) counts
**   dos_pm_ticks and acknowledges the PIC (other IRQs are masked while in
**   protected mode and delivered in real mode); vector 15 (spurious IRQ7)
**   returns; every other CPU exception calls plat_dos_fatal(vec, w1, w2).
** Calling convention: -mregparm=3 (first argument in %eax).
*/
        .section .stub, "awx"

/* ENTER_PM target (real mode, 16-bit code): interrupts off, every IRQ but
** the timer's masked at the PIC (the mask kept in pic_mask), our GDT and
** IDT loaded, PE set, far jump to the 32-bit code at target. */
        .macro  ENTER_PM target
        cli
        inb     $0x21, %al
        movb    %al, pic_mask
        movb    $0xFE, %al
        outb    %al, $0x21
        lgdtl   pm_gdtr
        lidtl   pm_idtr
        movl    %cr0, %eax
        orb     $1, %al
        movl    %eax, %cr0
        ljmpl   $0x08, $\target
        .endm

/* ---------------- real-mode entry ---------------- */
        .code16
        .globl  _start
_start:
        cld
        movw    %cs, %ax
        movw    %ax, %ds
        movw    %es, dos_psp_seg
        smsw    %bx
        testb   $1, %bl
        jz      1f
        movw    $msg_v86, %dx
        movb    $0x09, %ah
        int     $0x21
        movw    $0x4C03, %ax
        int     $0x21
1:      movzwl  %ax, %eax
        shll    $4, %eax
        movl    %eax, dos_base
        movzwl  dos_psp_seg, %ebx
        shll    $4, %ebx
        movl    %ebx, dos_psp
        movw    %cs, rm_jmp_seg
        /* base B into the descriptors 08h..20h (bits 0-23; B < 1 MB) */
        movw    $dos_gdt + 8, %si
        movw    $4, %cx
2:      movw    %ax, 2(%si)
        shrl    $16, %eax
        movb    %al, 4(%si)
        movl    dos_base, %eax
        addw    $8, %si
        loop    2b
        movl    dos_base, %eax
        addl    $dos_gdt, %eax
        movl    %eax, pm_gdtr + 2
        movl    dos_base, %eax
        addl    $dos_idt, %eax
        movl    %eax, pm_idtr + 2
        ENTER_PM pm_start

        .code32
pm_start:
        movw    $0x10, %ax
        movw    %ax, %ds
        movw    %ax, %es
        movw    %ax, %ss
        movw    %ax, %gs
        movw    $0x28, %ax
        movw    %ax, %fs
        movl    $_stack32_top, %esp
        movl    $__bss_start, %edi
        movl    $__bss_end, %ecx
        subl    %edi, %ecx
        shrl    $2, %ecx
        xorl    %eax, %eax
        rep stosl
        sti
        call    plat_dos_start
/* dos_exit(rc): back to DOS with an exit code (IRQs and IDT restored by
** the trip down). */
        .globl  dos_exit
dos_exit:
        movzbl  %al, %eax
        orl     $0x4C00, %eax
        subl    $40, %esp
        movl    %eax, (%esp)
        movl    %esp, %eax
        movb    $0x21, %cl
        call    rm_call
        hlt

/* ---------------- services ---------------- */
        .globl  dos_int10, dos_int15, dos_int21, dos_int2f, dos_xms
dos_int10:
        movb    $0x10, %cl
        jmp     rm_call
dos_int15:
        movb    $0x15, %cl
        jmp     rm_call
dos_int21:
        movb    $0x21, %cl
        jmp     rm_call
dos_int2f:
        movb    $0x2F, %cl
        jmp     rm_call
dos_xms:
        movb    $0xFF, %cl

/* rm_call: %eax = dos_regs * (eax ebx ecx edx esi edi es flags ds: 9 dwords),
** %cl = interrupt number, 0xFF: XMS far call. */
rm_call:
        pushl   %ebp
        pushl   %ebx
        pushl   %esi
        pushl   %edi
        pushl   %eax
        movb    %cl, rm_int + 1
        movb    %cl, rm_vec
        movl    %eax, %esi
        movl    $rm_regs, %edi
        movl    $9, %ecx
        rep movsl
        movl    %esp, pm_esp
        cli
        ljmp    $0x18, $rm_down16

        .code16
rm_down16:
        movw    $0x20, %ax
        movw    %ax, %ds
        movw    %ax, %es
        movw    %ax, %fs
        movw    %ax, %gs
        movw    %ax, %ss
        movl    %cr0, %eax
        andb    $0xFE, %al
        movl    %eax, %cr0
        .byte   0xEA            /* ljmp rm_jmp_seg:rm_real */
        .word   rm_real
rm_jmp_seg:
        .word   0
rm_real:
        movw    %cs, %ax
        movw    %ax, %ds
        movw    %ax, %es
        movw    %ax, %ss
        movl    $rm_stack_top, %esp
        lidtl   rm_idtr
        movb    pic_mask, %al
        outb    %al, $0x21
        sti
        cmpb    $0xFF, rm_vec
        movw    rm_regs + 24, %es
        movl    rm_regs + 0, %eax
        movl    rm_regs + 4, %ebx
        movl    rm_regs + 8, %ecx
        movl    rm_regs + 12, %edx
        movl    rm_regs + 16, %esi
        movl    rm_regs + 20, %edi
        movw    rm_regs + 32, %ds
        je      1f
rm_int:
        int     $0x21
        jmp     2f
1:      lcallw  *%cs:dos_xms_entry
2:      pushfl
        movl    %eax, %cs:rm_regs + 0
        movw    %ds, %ax
        movw    %ax, %cs:rm_regs + 32
        pushw   %cs
        popw    %ds
        popl    rm_regs + 28
        movl    %ebx, rm_regs + 4
        movl    %ecx, rm_regs + 8
        movl    %edx, rm_regs + 12
        movl    %esi, rm_regs + 16
        movl    %edi, rm_regs + 20
        movw    %es, rm_regs + 24
        ENTER_PM rm_up32

        .code32
rm_up32:
        movw    $0x10, %ax
        movw    %ax, %ds
        movw    %ax, %es
        movw    %ax, %ss
        movw    %ax, %gs
        movw    $0x28, %ax
        movw    %ax, %fs
        movl    pm_esp, %esp
        movl    (%esp), %edi
        movl    $rm_regs, %esi
        movl    $9, %ecx
        cld
        rep movsl
        sti
        popl    %eax
        popl    %edi
        popl    %esi
        popl    %ebx
        popl    %ebp
        ret

/* dos_unreal: nothing to do here (protected mode); kept for plat_dos.c. */
        .globl  dos_unreal
dos_unreal:
        movl    $1, %eax
        ret

/* ---------------- protected-mode interrupts ---------------- */
irq0:
        pushl   %eax
        pushl   %ds
        movw    $0x10, %ax
        movw    %ax, %ds
        incl    dos_pm_ticks
        movb    $0x20, %al
        outb    %al, $0x20
        popl    %ds
        popl    %eax
        iret
spurious:
        iret

/* dos_iret: real-mode handler for INT 23h (Ctrl-C ignored, so that the
** PIT, PIC and XMS are always restored on exit); CF is IRET in both modes. */
        .globl  dos_iret
dos_iret:
        iret

        .irp    v, 0,1,2,3,4,5,6,7,9,10,11,12,13,14,16,17,18,19,20,21,22,23,24,25,26,27,28,29,30,31
exc\v:
        pushl   $\v
        jmp     fatal
        .endr
fatal:
        popl    %eax
        popl    %edx
        popl    %ecx
        movw    $0x10, %bx
        movw    %bx, %ds
        movw    %bx, %es
        movw    %bx, %ss
        movl    $_stack32_top, %esp
        call    plat_dos_fatal
        movb    $255, %al
        jmp     dos_exit

/* ---------------- low data (below 64 KB: real mode reaches it) -------- */
        .balign 16
/* 00 null; 08 code32 base B; 10 data32 base B; 18 code16 base B 64 KB;
** 20 data16 base B 4 GB (B=0: real-mode SP semantics); 28 flat data. */
dos_gdt:
        .long   0, 0
        .word   0xFFFF, 0
        .byte   0, 0x9A, 0xCF, 0
        .word   0xFFFF, 0
        .byte   0, 0x92, 0xCF, 0
        .word   0xFFFF, 0
        .byte   0, 0x9A, 0x00, 0
        .word   0xFFFF, 0
        .byte   0, 0x92, 0x8F, 0
        .word   0xFFFF, 0
        .byte   0, 0x92, 0xCF, 0
pm_gdtr:
        .word   47
        .long   0
        .balign 4
pm_idtr:
        .word   32 * 8 - 1
        .long   0
        .balign 4
rm_idtr:
        .word   0x3FF
        .long   0

        .macro  GATE h
        .word   \h, 0x08, 0x8E00, 0
        .endm
        .balign 8
dos_idt:
        GATE exc0
        GATE exc1
        GATE exc2
        GATE exc3
        GATE exc4
        GATE exc5
        GATE exc6
        GATE exc7
        GATE irq0
        GATE exc9
        GATE exc10
        GATE exc11
        GATE exc12
        GATE exc13
        GATE exc14
        GATE spurious
        GATE exc16
        GATE exc17
        GATE exc18
        GATE exc19
        GATE exc20
        GATE exc21
        GATE exc22
        GATE exc23
        GATE exc24
        GATE exc25
        GATE exc26
        GATE exc27
        GATE exc28
        GATE exc29
        GATE exc30
        GATE exc31

        .balign 4
        .globl  dos_base, dos_psp, dos_pm_ticks, dos_xms_entry
dos_base:       .long   0       /* linear address of offset 0          */
dos_psp:        .long   0       /* linear address of the PSP           */
dos_pm_ticks:   .long   0       /* IRQ0 ticks taken in protected mode  */
dos_xms_entry:  .word   0, 0    /* XMS driver entry, offset:segment    */
dos_psp_seg:    .word   0
pm_esp:         .long   0
rm_regs:        .fill   9, 4, 0
rm_vec:         .byte   0
pic_mask:       .byte   0
msg_v86:        .ascii  "ZBEM: the CPU is in V86 mode (EMM386?): needs real mode\r\n$"
        .balign 16
rm_stack:       .fill   4096, 1, 0
rm_stack_top:
        .globl  _stub_end
_stub_end:

        .section .note.GNU-stack, "", @progbits
