/*
 * stm32f446re.ld - STM32F446RE memory (RM0390 2.2.2 memory map, 3.3 flash organization):
 *   flash 512 KiB at 0x0800 0000 (sectors 0-3 16 KiB, 4 64 KiB, 5-7 128 KiB),
 *   SRAM 128 KiB at 0x2000 0000 (SRAM1 112 KiB + SRAM2 16 KiB, contiguous).
 * The bottom 2 KiB of SRAM are the stack region (sized from tools/fw_report.py's worst case).
 */
MEMORY
{
    /* the app slot, sectors 1-2 (sector 0 is the bootloader's: firmware/boot/stm32/boot.ld) */
    FLASH (rx) : ORIGIN = 0x08004000, LENGTH = 32K
    STACK (rw) : ORIGIN = 0x20000000, LENGTH = 2K
    RAM (rw)   : ORIGIN = 0x20000800, LENGTH = 128K - 2K
}

INCLUDE joint_image.ld
