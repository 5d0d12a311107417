/*
 * boot.ld - the bootloader image of both boards: sector 0 of the flash (16 KiB at 0x0800 0000;
 * its budget is 8 KiB, checked by tools/fw_report.py) and the same section layout as the
 * applications (vector table, image header at 0x200, code; boards/common/joint_image.ld).
 * The applications are linked after it, in the app slot from 0x0800 4000
 * (firmware/boot/wb_boot_boards.h).
 * SRAM: the same 2 KiB stack region at the bottom as the applications, but the variables in the
 * last 8 KiB of the 64 KiB both parts have (the F205RB's all; the F446RE has more), far above
 * the applications' (static RAM <= 8 KiB from 0x2000 0800): zeroing its .bss at reset must not
 * clear the application's .noinit fault record, which is meant to survive the reset.
 */
MEMORY
{
    FLASH (rx) : ORIGIN = 0x08000000, LENGTH = 16K
    STACK (rw) : ORIGIN = 0x20000000, LENGTH = 2K
    RAM (rw)   : ORIGIN = 0x2000E000, LENGTH = 8K
}

INCLUDE joint_image.ld
