/* Memory map of QEMU's mps2-an386 (Cortex-M4 with FPU): SSRAM1 at 0x0 holds the image
 * and plays the flash, SSRAM2/3 at 0x20000000 is the RAM. .data is loaded into "flash"
 * and copied to RAM by Reset_Handler, as on a real MCU, so `size` reports what a chip
 * with flash and RAM would need. The stack (STACK_SIZE at the top of RAM) is painted
 * and scanned by the test to measure its high-water mark. */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}
STACK_SIZE = 0x4000;
ENTRY(Reset_Handler)
SECTIONS
{
    .isr_vector : { KEEP(*(.isr_vector)) } > FLASH
    .text : {
        *(.text*)
        *(.rodata*)
        . = ALIGN(4);
    } > FLASH
    .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
    .ARM.exidx : { __exidx_start = .; *(.ARM.exidx*) __exidx_end = .; } > FLASH
    _sidata = LOADADDR(.data);
    .data : {
        . = ALIGN(4);
        _sdata = .;
        *(.data*)
        . = ALIGN(4);
        _edata = .;
    } > RAM AT > FLASH
    .bss (NOLOAD) : {
        . = ALIGN(4);
        _sbss = .;
        __bss_start__ = .;
        *(.bss*)
        *(COMMON)
        . = ALIGN(4);
        _ebss = .;
        __bss_end__ = .;
    } > RAM
    . = ALIGN(8);
    end = .;                  /* the heap (newlib's _sbrk) starts here, for printf's buffers */
    _stack_top = ORIGIN(RAM) + LENGTH(RAM);
    _stack_bottom = _stack_top - STACK_SIZE;
    __stack = _stack_top;
}
