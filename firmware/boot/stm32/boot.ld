/*
 * boot.ld - the bootloader image of both boards: sector 0 of the flash (16 KiB at 0x0800 0000;
 * its budget is 8 KiB, checked by tools/fw_report.py), the same section layout as the
 * applications (vector table, image header at 0x200, code; boards/common/joint_image.ld), and
 * the SRAM both parts have (64 KiB: the F205RB's; the F446RE has more).
 * The applications are linked after it, in the app slot from 0x0800 4000
 * (firmware/boot/wb_boot_boards.h).
 */
MEMORY
{
    FLASH (rx) : ORIGIN = 0x08000000, LENGTH = 16K
    STACK (rw) : ORIGIN = 0x20000000, LENGTH = 2K
    RAM (rw)   : ORIGIN = 0x20000800, LENGTH = 64K - 2K
}

INCLUDE joint_image.ld
