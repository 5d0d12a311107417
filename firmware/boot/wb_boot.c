/* wb_boot.c - the bootloader core; see wb_boot.h for the protocol, layout and recovery rule. */
#include "wb_boot.h"

#include <string.h>

#include "fw_crc32.h"
#include "wb_can_gen.h"

#define HDR_END (FW_IMAGE_HEADER_OFFSET + FW_IMAGE_HEADER_SIZE)

/* The flash calls. On the MCU the driver is bound at link time (WB_BOOT_STATIC_FLASH): direct
 * calls keep the image's worst-case stack analysis (tools/fw_report.py) bounded, which refuses
 * indirect calls. Everywhere else through the wb_boot_flash pointers. */
#ifdef WB_BOOT_STATIC_FLASH
#define FLASH_ERASE(b, a, n) wb_boot_port_erase((b)->flash.ctx, (a), (n))
#define FLASH_PROGRAM(b, a, d, n) wb_boot_port_program((b)->flash.ctx, (a), (d), (n))
#define FLASH_READ(b, a, d, n) wb_boot_port_read((b)->flash.ctx, (a), (d), (n))
#else
#define FLASH_ERASE(b, a, n) (b)->flash.erase((b)->flash.ctx, (a), (n))
#define FLASH_PROGRAM(b, a, d, n) (b)->flash.program((b)->flash.ctx, (a), (d), (n))
#define FLASH_READ(b, a, d, n) (b)->flash.read((b)->flash.ctx, (a), (d), (n))
#endif

static uint32_t round4(uint32_t n) { return (n + 3u) & ~3u; }

void wb_boot_init(wb_boot *b, const wb_boot_config *cfg, const wb_boot_flash *flash)
{
    memset(b, 0, sizeof *b);
    b->cfg = *cfg;
    b->flash = *flash;
    b->state = WB_BOOT_IDLE;
}

/* The header fields an image must have on this board. The target is checked before the
 * backend so that an image for the other board reports the more fundamental mismatch. */
static wb_boot_status check_header(const wb_boot *b, const fw_image_header *h, uint32_t *len)
{
    *len = 0u;
    if (h->magic != FW_IMAGE_MAGIC || h->header_version != FW_IMAGE_HEADER_VERSION ||
        h->header_size != FW_IMAGE_HEADER_SIZE) {
        return WB_BOOT_BAD_HEADER;
    }
    if (h->target_devid != b->cfg.target_devid || h->cpu_partno != b->cfg.cpu_partno ||
        memcmp(h->board, b->cfg.board, sizeof h->board) != 0) {
        return WB_BOOT_WRONG_TARGET;
    }
    if (h->backend != b->cfg.backend) {
        return WB_BOOT_WRONG_BACKEND;
    }
    /* An image linked for another address would run from the wrong place after the jump. */
    if (h->load_address != b->cfg.app_addr || (h->flags & FW_IMAGE_FLAG_STAMPED) == 0u) {
        return WB_BOOT_BAD_HEADER;
    }
    if (h->image_length < HDR_END || h->image_length > b->cfg.app_size) {
        return WB_BOOT_BAD_HEADER;
    }
    *len = h->image_length;
    return WB_BOOT_OK;
}

static int read_header(wb_boot *b, uint32_t slot, fw_image_header *h)
{
    if (FLASH_READ(b, slot + FW_IMAGE_HEADER_OFFSET, b->buf, FW_IMAGE_HEADER_SIZE)) {
        return -1;
    }
    memcpy(h, b->buf, sizeof *h); /* both targets and the hosts are little-endian */
    return 0;
}

/* CRC-32 of the payload: [0, len) with the 4 bytes of the crc32 field read as zero. */
static int slot_crc(wb_boot *b, uint32_t slot, uint32_t len, uint32_t *crc)
{
    uint32_t c = FW_CRC32_INIT;
    for (uint32_t off = 0u; off < len; off += sizeof b->buf) { /* len <= app_size */
        uint32_t n = len - off < sizeof b->buf ? len - off : (uint32_t)sizeof b->buf;
        if (FLASH_READ(b, slot + off, b->buf, n)) {
            return -1;
        }
        for (uint32_t i = 0u; i < 4u; i++) {
            uint32_t at = FW_IMAGE_CRC_FIELD_OFFSET + i;
            if (at >= off && at < off + n) {
                b->buf[at - off] = 0u;
            }
        }
        c = fw_crc32_update(c, b->buf, n);
    }
    *crc = ~c;
    return 0;
}

wb_boot_status wb_boot_check_slot(wb_boot *b, uint32_t slot_addr, uint32_t *len_out)
{
    fw_image_header h;
    *len_out = 0u;
    if (read_header(b, slot_addr, &h)) {
        return WB_BOOT_FLASH_ERROR;
    }
    uint32_t len;
    wb_boot_status st = check_header(b, &h, &len);
    if (st != WB_BOOT_OK) {
        return st;
    }
    *len_out = len;
    uint32_t crc;
    if (slot_crc(b, slot_addr, len, &crc)) {
        return WB_BOOT_FLASH_ERROR;
    }
    return crc == h.crc32 ? WB_BOOT_OK : WB_BOOT_VERIFY_FAILED;
}

/* Copies the verified staging image into the app slot and checks it there. */
static wb_boot_status commit(wb_boot *b, uint32_t len)
{
    if (FLASH_ERASE(b, b->cfg.app_addr, b->cfg.app_size)) {
        return WB_BOOT_FLASH_ERROR;
    }
    uint32_t total = round4(len);
    for (uint32_t off = 0u; off < total; off += sizeof b->buf) { /* total <= app_size */
        uint32_t n = total - off < sizeof b->buf ? total - off : (uint32_t)sizeof b->buf;
        if (FLASH_READ(b, b->cfg.stage_addr + off, b->buf, n) ||
            FLASH_PROGRAM(b, b->cfg.app_addr + off, b->buf, n)) {
            return WB_BOOT_FLASH_ERROR;
        }
    }
    uint32_t got;
    wb_boot_status st = wb_boot_check_slot(b, b->cfg.app_addr, &got);
    return st == WB_BOOT_OK && got == len ? WB_BOOT_OK : WB_BOOT_FLASH_ERROR;
}

wb_boot_start wb_boot_startup(wb_boot *b)
{
    uint32_t len;
    if (wb_boot_check_slot(b, b->cfg.app_addr, &len) == WB_BOOT_OK) {
        return WB_BOOT_START_APP;
    }
    if (wb_boot_check_slot(b, b->cfg.stage_addr, &len) == WB_BOOT_OK &&
        commit(b, len) == WB_BOOT_OK) {
        return WB_BOOT_START_RECOVERED;
    }
    return WB_BOOT_START_STAY;
}

static wb_boot_status on_data(wb_boot *b, const int32_t raw[], uint32_t block)
{
    if (b->state != WB_BOOT_RECEIVING) {
        return WB_BOOT_BAD_STATE;
    }
    if (b->next_block > 0u && block == b->next_block - 1u) {
        b->retries++; /* our ack was lost: the block is already in flash; ack it again */
        return WB_BOOT_OK;
    }
    if (block != b->next_block) {
        return WB_BOOT_OUT_OF_ORDER;
    }
    if (block * 4u >= round4(b->length)) {
        return WB_BOOT_OUT_OF_RANGE;
    }
    uint8_t w[4] = {(uint8_t)raw[WB_FLASH_DATA_FD_D0], (uint8_t)raw[WB_FLASH_DATA_FD_D1],
                    (uint8_t)raw[WB_FLASH_DATA_FD_D2], (uint8_t)raw[WB_FLASH_DATA_FD_D3]};
    uint8_t back[4];
    uint32_t addr = b->cfg.stage_addr + block * 4u;
    if (FLASH_PROGRAM(b, addr, w, 4u) ||
        FLASH_READ(b, addr, back, 4u) || memcmp(w, back, 4u) != 0) {
        b->state = WB_BOOT_SESSION;
        return WB_BOOT_FLASH_ERROR;
    }
    b->next_block++;
    b->blocks_written++;
    /* Refuse an image for another board as soon as its header is in, not after the whole
     * transfer: the header sits at 0x200, so that is after 144 of the ~4000 blocks. */
    if (!b->header_ok && b->next_block * 4u >= HDR_END) {
        fw_image_header h;
        uint32_t len;
        wb_boot_status st = read_header(b, b->cfg.stage_addr, &h) ? WB_BOOT_FLASH_ERROR
                                                                 : check_header(b, &h, &len);
        if (st == WB_BOOT_OK && len != b->length) {
            st = WB_BOOT_BAD_HEADER; /* the header disagrees with the length ERASE declared */
        }
        if (st != WB_BOOT_OK) {
            b->state = WB_BOOT_SESSION; /* transfer over; a new one starts with ERASE */
            return st;
        }
        b->header_ok = 1u;
    }
    return WB_BOOT_OK;
}

static wb_boot_status on_cmd(wb_boot *b, uint32_t op, uint32_t arg, uint32_t *info)
{
    uint32_t len;
    wb_boot_status st;
    switch (op) {
    case WB_BOOT_OP_ENTER:
        b->state = WB_BOOT_SESSION;
        b->length = 0u;
        b->next_block = 0u;
        b->header_ok = 0u;
        *info = b->cfg.app_size;
        return WB_BOOT_OK;
    case WB_BOOT_OP_ERASE:
        if (b->state == WB_BOOT_IDLE) {
            return WB_BOOT_BAD_STATE;
        }
        if (arg < HDR_END || arg > b->cfg.app_size) {
            return WB_BOOT_OUT_OF_RANGE;
        }
        b->state = WB_BOOT_SESSION;
        if (FLASH_ERASE(b, b->cfg.stage_addr, b->cfg.stage_size)) {
            return WB_BOOT_FLASH_ERROR;
        }
        b->state = WB_BOOT_RECEIVING;
        b->length = arg;
        b->next_block = 0u;
        b->header_ok = 0u;
        return WB_BOOT_OK;
    case WB_BOOT_OP_VERIFY:
        if (b->state != WB_BOOT_RECEIVING || b->next_block * 4u < b->length) {
            return WB_BOOT_BAD_STATE;
        }
        st = wb_boot_check_slot(b, b->cfg.stage_addr, &len);
        if (st == WB_BOOT_OK && len != b->length) {
            st = WB_BOOT_BAD_HEADER;
        }
        b->state = st == WB_BOOT_OK ? WB_BOOT_VERIFIED : WB_BOOT_SESSION;
        *info = len;
        return st;
    case WB_BOOT_OP_COMMIT:
        if (b->state != WB_BOOT_VERIFIED) {
            return WB_BOOT_BAD_STATE;
        }
        st = commit(b, b->length);
        b->state = st == WB_BOOT_OK ? WB_BOOT_COMMITTED : WB_BOOT_SESSION;
        return st;
    case WB_BOOT_OP_BOOT:
        st = wb_boot_check_slot(b, b->cfg.app_addr, &len);
        if (st != WB_BOOT_OK) {
            return WB_BOOT_NO_APP;
        }
        b->boot_requested = 1u;
        *info = len;
        return WB_BOOT_OK;
    case WB_BOOT_OP_STATUS:
        *info = b->next_block;
        return WB_BOOT_OK;
    case WB_BOOT_OP_ABORT:
        if (b->state != WB_BOOT_IDLE) {
            b->state = WB_BOOT_SESSION;
        }
        return WB_BOOT_OK;
    default:
        return WB_BOOT_BAD_ARG;
    }
}

int wb_boot_handle(wb_boot *b, const wb_can_frame *rx, wb_can_frame *ack)
{
    int32_t raw[WB_MAX_SIGS];
    int32_t out[WB_FLASH_ACK_NSIG];
    uint32_t info = 0u;
    wb_boot_status st;
    uint32_t op;
    uint32_t seq;

    if (rx->id == WB_FLASH_DATA_ID_BASE + b->cfg.node) {
        /* The block number is taken as received even when the frame fails, so the ack names
         * it; the host retries its current block whatever it says. */
        op = WB_BOOT_OP_DATA;
        seq = (uint32_t)rx->data[0] | ((uint32_t)rx->data[1] << 8);
        wb_reject r = wb_decode(&wb_flash_data_desc, rx, raw);
        st = r == WB_OK ? on_data(b, raw, (uint32_t)raw[WB_FLASH_DATA_FD_BLOCK])
                        : (r == WB_REJ_RANGE ? WB_BOOT_BAD_ARG : WB_BOOT_BAD_CRC);
        info = b->next_block;
    } else if (rx->id == WB_FLASH_CMD_ID_BASE + b->cfg.node) {
        op = rx->data[0];
        seq = rx->data[1];
        wb_reject r = wb_decode(&wb_flash_cmd_desc, rx, raw);
        st = r == WB_OK ? on_cmd(b, (uint32_t)raw[WB_FLASH_CMD_FC_OP],
                                 (uint32_t)raw[WB_FLASH_CMD_FC_ARG], &info)
                        : (r == WB_REJ_RANGE ? WB_BOOT_BAD_ARG : WB_BOOT_BAD_CRC);
    } else {
        return 0;
    }
    b->frames++;
    if (st != WB_BOOT_OK) {
        b->rejected++;
    }
    out[WB_FLASH_ACK_FA_OP] = (int32_t)op;
    out[WB_FLASH_ACK_FA_STATUS] = (int32_t)st;
    out[WB_FLASH_ACK_FA_SEQ] = (int32_t)seq;
    out[WB_FLASH_ACK_FA_INFO] = (int32_t)info;
    out[WB_FLASH_ACK_FA_STATE] = (int32_t)b->state;
    out[WB_FLASH_ACK_FA_CRC] = 0;
    wb_encode(&wb_flash_ack_desc, WB_FLASH_ACK_ID_BASE + b->cfg.node, out, ack);
    b->acks++;
    return 1;
}
