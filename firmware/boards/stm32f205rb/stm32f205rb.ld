/*
 * stm32f205rb.ld - STM32F205RB memory (RM0033 2.3 memory map, 2.3.4 flash organization;
 * DS6329 device summary):
 *   flash 128 KiB at 0x0800 0000 (sectors 0-3 16 KiB, sector 4 64 KiB),
 *   SRAM 64 KiB at 0x2000 0000.
 * The bottom 2 KiB of SRAM are the stack region (sized from tools/fw_report.py's worst case).
 */
MEMORY
{
    /* the app slot, sectors 1-2 (sector 0 is the bootloader's: firmware/boot/stm32/boot.ld) */
    FLASH (rx) : ORIGIN = 0x08004000, LENGTH = 32K
    STACK (rw) : ORIGIN = 0x20000000, LENGTH = 2K
    RAM (rw)   : ORIGIN = 0x20000800, LENGTH = 64K - 2K
}

INCLUDE joint_image.ld
