/* wb_boot_boards.c - see wb_boot_boards.h. Sector sizes: RM0390 (F446) 3.3 table 4, RM0033
 * (F205) 3.3 table 5. */
#include "wb_boot_boards.h"

#include <string.h>

static const uint32_t f446_sectors[8] = {0x4000u, 0x4000u, 0x4000u, 0x4000u,
                                         0x10000u, 0x20000u, 0x20000u, 0x20000u};
static const uint32_t f205_sectors[5] = {0x4000u, 0x4000u, 0x4000u, 0x4000u, 0x10000u};

const wb_boot_board wb_boot_boards[WB_BOOT_BOARD_COUNT] = {
    {"stm32f446re", 0x80000u, 8u, f446_sectors, 0x421u, 0xC24u, FW_BACKEND_ID_FLOAT},
    {"stm32f205rb", 0x20000u, 5u, f205_sectors, 0x411u, 0xC23u, FW_BACKEND_ID_FIXED},
};

const wb_boot_board *wb_boot_board_find(const char *name)
{
    for (unsigned i = 0u; i < WB_BOOT_BOARD_COUNT; i++) {
        if (strcmp(wb_boot_boards[i].name, name) == 0) {
            return &wb_boot_boards[i];
        }
    }
    return 0;
}

void wb_boot_board_config(const wb_boot_board *bd, uint8_t node, wb_boot_config *cfg)
{
    memset(cfg, 0, sizeof *cfg);
    cfg->app_addr = WB_BOOT_APP_ADDR;
    cfg->app_size = WB_BOOT_APP_SIZE;
    cfg->stage_addr = WB_BOOT_STAGE_ADDR;
    cfg->stage_size = WB_BOOT_STAGE_SIZE;
    cfg->target_devid = bd->target_devid;
    cfg->cpu_partno = bd->cpu_partno;
    cfg->backend = bd->backend;
    cfg->node = node;
    /* the header's board field: the name NUL padded, not necessarily terminated at 12 chars */
    for (unsigned i = 0u; i < sizeof cfg->board && bd->name[i] != '\0'; i++) {
        cfg->board[i] = bd->name[i];
    }
}
