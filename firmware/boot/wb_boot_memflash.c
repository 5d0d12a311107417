/* wb_boot_memflash.c - see wb_boot_memflash.h. */
#include "wb_boot_memflash.h"

#include <string.h>

static int in_flash(const wb_boot_memflash *mf, uint32_t addr, uint32_t len)
{
    return addr >= WB_BOOT_FLASH_BASE && len <= mf->board->flash_size &&
           addr - WB_BOOT_FLASH_BASE <= mf->board->flash_size - len;
}

/* The power cut: counts down the erase/program calls still allowed. */
static int cut(wb_boot_memflash *mf)
{
    if (mf->fail_after < 0) {
        return 0;
    }
    if (mf->fail_after == 0) {
        return 1;
    }
    mf->fail_after--;
    return 0;
}

static int mf_erase(void *ctx, uint32_t addr, uint32_t len)
{
    wb_boot_memflash *mf = ctx;
    mf->erases++;
    if (!in_flash(mf, addr, len) || cut(mf)) {
        return -1;
    }
    uint32_t start = 0u;
    uint32_t off = addr - WB_BOOT_FLASH_BASE;
    for (unsigned s = 0u; s < mf->board->nsectors; s++) {
        uint32_t size = mf->board->sector_size[s];
        if (start < off + len && off < start + size) {
            memset(mf->mem + start, 0xFF, size);
            mf->sectors_erased++;
        }
        start += size;
    }
    return 0;
}

static int mf_program(void *ctx, uint32_t addr, const uint8_t *data, uint32_t len)
{
    wb_boot_memflash *mf = ctx;
    mf->programs++;
    if ((addr & 3u) != 0u || (len & 3u) != 0u || !in_flash(mf, addr, len) || cut(mf)) {
        return -1;
    }
    uint8_t *p = mf->mem + (addr - WB_BOOT_FLASH_BASE);
    for (uint32_t i = 0u; i < len; i++) {
        p[i] &= data[i]; /* NOR: programming only clears bits */
    }
    return 0;
}

static int mf_read(void *ctx, uint32_t addr, uint8_t *data, uint32_t len)
{
    wb_boot_memflash *mf = ctx;
    mf->reads++;
    if (!in_flash(mf, addr, len)) {
        return -1;
    }
    memcpy(data, mf->mem + (addr - WB_BOOT_FLASH_BASE), len);
    return 0;
}

void wb_boot_memflash_bind(wb_boot_memflash *mf, uint8_t *mem, const wb_boot_board *board,
                           wb_boot_flash *flash)
{
    memset(mf, 0, sizeof *mf);
    mf->mem = mem;
    mf->board = board;
    mf->fail_after = -1;
    flash->erase = mf_erase;
    flash->program = mf_program;
    flash->read = mf_read;
    flash->ctx = mf;
}
