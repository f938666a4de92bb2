/* mps2-an386.ld - QEMU's mps2-an386 (Cortex-M4, ARM AN386 FPGA image):
 * ZBT SSRAM1, 4 MiB at 0x00000000, holds the vector table (VTOR resets to 0)
 * and code; ZBT SSRAM2&3, 4 MiB at 0x20000000, holds data, bss and the
 * stack (hw/arm/mps2.c). Laid out as a flash part would be: .data is loaded
 * behind the code and copied to RAM by the reset handler. */
MEMORY
{
    CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

STACK_BYTES = 64K;

ENTRY(reset_handler)

SECTIONS
{
    .text :
    {
        KEEP(*(.vectors))
        *(.text .text.*)
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > CODE

    /* unwind tables of libgcc helpers; nothing here unwinds */
    .ARM.exidx :
    {
        *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    } > CODE

    .data :
    {
        __data_start = .;
        *(.data .data.*)
        . = ALIGN(4);
        __data_end = .;
    } > RAM AT > CODE
    __data_load = LOADADDR(.data);

    .bss (NOLOAD) :
    {
        __bss_start = .;
        *(.bss .bss.* COMMON)
        . = ALIGN(4);
        __bss_end = .;
    } > RAM

    /* The stack is the top of RAM; no heap: nothing may need one. */
    __stack_top = ORIGIN(RAM) + LENGTH(RAM);
    ASSERT(__bss_end + STACK_BYTES <= __stack_top, "RAM: data + bss leave no room for the stack")
}
