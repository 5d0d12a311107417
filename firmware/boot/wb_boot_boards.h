/*
 * wb_boot_boards.h - the flash layout and identity of the two boards, for the bootloader core's
 * users (the STM32 bootloader images, the Linux bootloader process, the tests).
 *
 * Both parts have the same first five sectors (0-3: 16 KiB, 4: 64 KiB) at 0x0800 0000, so one
 * layout serves both (firmware/boards/README.md, "Bootloader and flash layout"):
 *   0x0800 0000  sector 0     16 KiB  bootloader (budget 8 KiB)
 *   0x0800 4000  sectors 1-2  32 KiB  app slot: applications are linked here
 *   0x0800 C000  sector 3     16 KiB  unused (kept free for calibration data)
 *   0x0801 0000  sector 4     64 KiB  staging slot: a new image is received and verified here
 * The F446's sectors 5-7 (3 x 128 KiB) are unused.
 */
#ifndef WB_BOOT_BOARDS_H
#define WB_BOOT_BOARDS_H

#include <stdint.h>

#include "wb_boot.h"

#define WB_BOOT_FLASH_BASE 0x08000000u
#define WB_BOOT_SIZE 0x4000u      /* sector 0 */
#define WB_BOOT_BUDGET 8192u      /* what the bootloader image may use of it */
#define WB_BOOT_APP_ADDR 0x08004000u
#define WB_BOOT_APP_SIZE 0x8000u
#define WB_BOOT_STAGE_ADDR 0x08010000u
#define WB_BOOT_STAGE_SIZE 0x10000u

typedef struct {
    const char *name;      /* "stm32f205rb" */
    uint32_t flash_size;   /* bytes */
    uint8_t nsectors;
    const uint32_t *sector_size; /* nsectors sizes, from WB_BOOT_FLASH_BASE */
    uint16_t target_devid;
    uint16_t cpu_partno;
    uint8_t backend;
} wb_boot_board;

#define WB_BOOT_BOARD_COUNT 2u
extern const wb_boot_board wb_boot_boards[WB_BOOT_BOARD_COUNT];

/* The board called name, or 0. */
const wb_boot_board *wb_boot_board_find(const char *name);
/* The core configuration of board bd as node. */
void wb_boot_board_config(const wb_boot_board *bd, uint8_t node, wb_boot_config *cfg);

#endif
