/*
 * joint_image.ld - section layout shared by every joint image. The board's linker script
 * defines the MEMORY regions FLASH, STACK and RAM and then INCLUDEs this file.
 *
 * Flash (from the load address, contiguous, no gaps; this is exactly the .bin):
 *   0x000  .isr_vector    vector table, padded with 0xFF up to the image header
 *   0x200  .image_header  the 64-byte header (boards/image_header.h), fixed offset
 *   0x240  .text, .rodata, .ARM.exidx, then the .data initializers (LMA of .data)
 * SRAM:
 *   STACK region at the bottom of SRAM: the stack grows down toward 0x20000000, so an overflow
 *   runs into the reserved area below SRAM and faults (bus error) instead of corrupting data.
 *   RAM region: .data, .bss, .noinit (fault record, kept across resets).
 */
ENTRY(Reset_Handler)

FW_IMAGE_HEADER_OFFSET = 0x200;
FW_IMAGE_HEADER_SIZE = 64;

_sstack = ORIGIN(STACK);
_estack = ORIGIN(STACK) + LENGTH(STACK);
__stack_size__ = LENGTH(STACK);
_sram = ORIGIN(STACK);
_eram = ORIGIN(RAM) + LENGTH(RAM);

SECTIONS
{
    .isr_vector ORIGIN(FLASH) :
    {
        __image_start = .;
        KEEP(*(.isr_vector))
        __isr_vector_end = .;
        . = FW_IMAGE_HEADER_OFFSET;
    } > FLASH =0xFFFFFFFF
    ASSERT(__isr_vector_end - __image_start <= FW_IMAGE_HEADER_OFFSET,
           "vector table overlaps the image header")

    .image_header :
    {
        KEEP(*(.image_header))
    } > FLASH
    ASSERT(ADDR(.image_header) == ORIGIN(FLASH) + FW_IMAGE_HEADER_OFFSET,
           "image header is not at its fixed offset")
    ASSERT(SIZEOF(.image_header) == FW_IMAGE_HEADER_SIZE, "image header must be 64 bytes")

    .text :
    {
        *(.text .text.*)
        *(.glue_7) *(.glue_7t) *(.vfp11_veneer) *(.v4_bx)
        . = ALIGN(8);
    } > FLASH

    .rodata :
    {
        *(.rodata .rodata.*)
        . = ALIGN(8);
    } > FLASH

    /* Unwind index (libgcc's division helpers carry EXIDX_CANTUNWIND entries); the image
     * never unwinds. __flash_end is the first byte after the code and constants. */
    .ARM.exidx :
    {
        *(.ARM.exidx* .gnu.linkonce.armexidx.*)
        . = ALIGN(8);
        __flash_end = .;
    } > FLASH

    /* .data runs from RAM, its initializers follow the constants in flash. Only input sections
     * inside, and the symbols outside: then an empty .data is dropped by the linker. (Kept
     * empty, it would sit outside every segment with LMA = VMA in SRAM and objcopy would emit a
     * 400 MB .bin.) */
    .data ORIGIN(RAM) : AT(__flash_end)
    {
        *(.data .data.*)
        *(.ramfunc .ramfunc.*)
    } > RAM
    _sdata = ORIGIN(RAM);
    _edata = _sdata + ALIGN(SIZEOF(.data), 8);
    _sidata = __flash_end;
    __image_end = __flash_end + ALIGN(SIZEOF(.data), 8);
    ASSERT(__image_end <= ORIGIN(FLASH) + LENGTH(FLASH), "image larger than the flash")

    .bss _edata (NOLOAD) :
    {
        _sbss = .;
        *(.bss .bss.*)
        *(COMMON)
        . = ALIGN(4);
        _ebss = .;
    } > RAM

    .noinit (NOLOAD) :
    {
        . = ALIGN(4);
        *(.noinit .noinit.*)
        . = ALIGN(4);
    } > RAM

    /* Nothing from a C library start-up: the images link with -nostdlib. */
    /DISCARD/ :
    {
        *(.init) *(.fini) *(.init_array*) *(.fini_array*) *(.preinit_array*)
    }

    .ARM.attributes 0 : { KEEP(*(.ARM.attributes)) }
}
