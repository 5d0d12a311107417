/*
 * wb_boot_memflash.h - a NOR flash emulated in memory, for the Linux bootloader process (the
 * memory is a MAP_SHARED mapping of the flash file, so every programmed word is in the file at
 * once and survives a killed process) and for the unit tests (a plain array).
 *
 * It behaves like the STM32 flash where the core could get it wrong: erase works on whole
 * sectors and sets them to 0xFF; programming can only clear bits (new = old AND data), so
 * programming a word twice with other data reads back wrong, as on silicon; accesses outside the
 * flash fail. fail_after lets a test cut the power: after that many more erase/program calls,
 * every call fails (and the cut-off call does nothing).
 */
#ifndef WB_BOOT_MEMFLASH_H
#define WB_BOOT_MEMFLASH_H

#include <stdint.h>

#include "wb_boot.h"
#include "wb_boot_boards.h"

typedef struct {
    uint8_t *mem;          /* flash_size bytes, mem[0] at WB_BOOT_FLASH_BASE */
    const wb_boot_board *board;
    long fail_after;       /* < 0: never */
    uint32_t erases, programs, reads; /* calls */
    uint32_t sectors_erased;
} wb_boot_memflash;

/* Fills flash with the interface functions over mf. */
void wb_boot_memflash_bind(wb_boot_memflash *mf, uint8_t *mem, const wb_boot_board *board,
                           wb_boot_flash *flash);

#endif
