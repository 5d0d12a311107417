/*
 * test_boot.c - the bootloader core (firmware/boot/wb_boot.c) on the host, under ASan/UBSan, on
 * the in-memory NOR flash (wb_boot_memflash: sector erase, AND programming, power cuts).
 *
 * Images are built here the way tools/fwimage.py stamps them (header at 0x200, CRC-32 of the
 * payload with the crc32 field read as zero), so the test needs no firmware build.
 * Checked: a whole transfer lands byte for byte; every refusal class (frame CRC, order, range,
 * target, backend, image CRC, state, argument); a transfer cut at any point leaves the old image
 * bootable; a commit cut at every erase/program call is recovered from the staging slot at the
 * next reset; 200,000 malformed frames each get exactly one decodable ack and never touch the
 * app slot or the bootloader sector.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "fw_crc32.h"
#include "wb_boot.h"
#include "wb_boot_boards.h"
#include "wb_boot_memflash.h"
#include "wb_can_gen.h"

#define NODE 2u
#define IMG_LEN 16384u /* the size of an application image, as the issue states */

static uint8_t g_mem[0x80000];
static wb_boot_memflash g_mf;
static wb_boot_flash g_flash;
static wb_boot g_boot;
static const wb_boot_board *g_board;

/* A stamped image for board bd: pattern bytes seeded by seed, header as fwimage.py writes it. */
static void make_image(uint8_t *img, uint32_t len, const wb_boot_board *bd, uint8_t backend,
                       uint32_t seed)
{
    uint32_t x = seed * 2654435761u + 1u;
    for (uint32_t i = 0; i < len; i++) {
        x = x * 1103515245u + 12345u;
        img[i] = (uint8_t)(x >> 16);
    }
    fw_image_header h;
    memset(&h, 0, sizeof h);
    h.magic = FW_IMAGE_MAGIC;
    h.header_version = FW_IMAGE_HEADER_VERSION;
    h.header_size = FW_IMAGE_HEADER_SIZE;
    h.fw_major = 1;
    h.flags = FW_IMAGE_FLAG_STAMPED;
    h.target_devid = bd->target_devid;
    h.cpu_partno = bd->cpu_partno;
    h.backend = backend;
    h.load_address = WB_BOOT_APP_ADDR;
    h.image_length = len;
    size_t n = strlen(bd->name);
    memcpy(h.board, bd->name, n < sizeof h.board ? n : sizeof h.board); /* NUL padded */
    memcpy(img + FW_IMAGE_HEADER_OFFSET, &h, sizeof h);
    static const uint8_t zero4[4] = {0, 0, 0, 0};
    uint32_t c = fw_crc32_update(FW_CRC32_INIT, img, FW_IMAGE_CRC_FIELD_OFFSET);
    c = fw_crc32_update(c, zero4, 4);
    c = fw_crc32_update(c, img + FW_IMAGE_CRC_FIELD_OFFSET + 4, len - FW_IMAGE_CRC_FIELD_OFFSET - 4);
    h.crc32 = ~c;
    memcpy(img + FW_IMAGE_HEADER_OFFSET, &h, sizeof h);
}

static void fresh(const char *board)
{
    g_board = wb_boot_board_find(board);
    memset(g_mem, 0xFF, sizeof g_mem);
    wb_boot_memflash_bind(&g_mf, g_mem, g_board, &g_flash);
    wb_boot_config cfg;
    wb_boot_board_config(g_board, NODE, &cfg);
    wb_boot_init(&g_boot, &cfg, &g_flash);
}

/* A reset: a new core instance over the same flash. */
static wb_boot_start reset(void)
{
    g_mf.fail_after = -1;
    wb_boot_config cfg = g_boot.cfg;
    wb_boot_init(&g_boot, &cfg, &g_flash);
    return wb_boot_startup(&g_boot);
}

typedef struct {
    int op, status, seq, info, state;
} ack_t;

static ack_t exchange(const wb_can_frame *f)
{
    wb_can_frame a;
    ack_t r = {-1, -1, -1, -1, -1};
    if (!wb_boot_handle(&g_boot, f, &a)) {
        return r;
    }
    int32_t raw[WB_MAX_SIGS];
    CHECK_EQ_INT(a.id, WB_FLASH_ACK_ID_BASE + NODE);
    CHECK_EQ_INT(wb_decode(&wb_flash_ack_desc, &a, raw), WB_OK);
    r.op = raw[WB_FLASH_ACK_FA_OP];
    r.status = raw[WB_FLASH_ACK_FA_STATUS];
    r.seq = raw[WB_FLASH_ACK_FA_SEQ];
    r.info = raw[WB_FLASH_ACK_FA_INFO];
    r.state = raw[WB_FLASH_ACK_FA_STATE];
    return r;
}

static void cmd_frame(int op, int seq, int arg, wb_can_frame *f)
{
    int32_t raw[WB_FLASH_CMD_NSIG] = {0};
    raw[WB_FLASH_CMD_FC_OP] = op;
    raw[WB_FLASH_CMD_FC_SEQ] = seq;
    raw[WB_FLASH_CMD_FC_ARG] = arg;
    wb_encode(&wb_flash_cmd_desc, WB_FLASH_CMD_ID_BASE + NODE, raw, f);
}

static ack_t cmd(int op, int arg)
{
    static int seq;
    wb_can_frame f;
    seq = (seq + 1) & 0xFF;
    cmd_frame(op, seq, arg, &f);
    ack_t a = exchange(&f);
    CHECK_EQ_INT(a.op, op);
    CHECK_EQ_INT(a.seq, seq);
    return a;
}

static void data_frame(const uint8_t *img, uint32_t len, uint32_t block, wb_can_frame *f)
{
    int32_t raw[WB_FLASH_DATA_NSIG] = {0};
    raw[WB_FLASH_DATA_FD_BLOCK] = (int32_t)block;
    for (uint32_t i = 0; i < 4; i++) {
        uint32_t at = block * 4 + i;
        raw[WB_FLASH_DATA_FD_D0 + i] = at < len ? img[at] : 0xFF;
    }
    wb_encode(&wb_flash_data_desc, WB_FLASH_DATA_ID_BASE + NODE, raw, f);
}

static ack_t block(const uint8_t *img, uint32_t len, uint32_t b)
{
    wb_can_frame f;
    data_frame(img, len, b, &f);
    return exchange(&f);
}

/* ENTER, ERASE and blocks [0, upto); returns the first non-OK status (0 if none). */
static int send_blocks(const uint8_t *img, uint32_t len, uint32_t upto)
{
    CHECK_EQ_INT(cmd(WB_BOOT_OP_ENTER, 0).status, WB_BOOT_OK);
    ack_t e = cmd(WB_BOOT_OP_ERASE, (int)len);
    if (e.status != WB_BOOT_OK) {
        return e.status;
    }
    for (uint32_t b = 0; b < upto; b++) {
        ack_t a = block(img, len, b);
        if (a.status != WB_BOOT_OK) {
            return a.status;
        }
        CHECK_EQ_INT(a.info, b + 1);
    }
    return 0;
}

static void flash_whole(const uint8_t *img, uint32_t len)
{
    CHECK_EQ_INT(send_blocks(img, len, (len + 3) / 4), 0);
    CHECK_EQ_INT(cmd(WB_BOOT_OP_VERIFY, 0).status, WB_BOOT_OK);
    CHECK_EQ_INT(cmd(WB_BOOT_OP_COMMIT, 0).status, WB_BOOT_OK);
}

static const uint8_t *app_slot(void) { return g_mem + (WB_BOOT_APP_ADDR - WB_BOOT_FLASH_BASE); }

static uint8_t g_img[IMG_LEN], g_img2[IMG_LEN], g_bad[IMG_LEN];

static void test_empty_board_stays(void)
{
    fresh("stm32f446re");
    CHECK_EQ_INT(wb_boot_startup(&g_boot), WB_BOOT_START_STAY);
    CHECK_EQ_INT(cmd(WB_BOOT_OP_ENTER, 0).status, WB_BOOT_OK);
    CHECK_EQ_INT(cmd(WB_BOOT_OP_BOOT, 0).status, WB_BOOT_NO_APP);
    CHECK(!wb_boot_boot_requested(&g_boot));
}

static void test_whole_transfer_byte_for_byte(void)
{
    fresh("stm32f446re");
    make_image(g_img, IMG_LEN, g_board, FW_BACKEND_ID_FLOAT, 1);
    ack_t e = cmd(WB_BOOT_OP_ENTER, 0);
    CHECK_EQ_INT(e.info, WB_BOOT_APP_SIZE);
    CHECK_EQ_INT(e.state, WB_BOOT_SESSION);
    flash_whole(g_img, IMG_LEN);
    CHECK_EQ_INT(memcmp(app_slot(), g_img, IMG_LEN), 0);
    CHECK_EQ_INT(g_boot.blocks_written, IMG_LEN / 4);
    ack_t b = cmd(WB_BOOT_OP_BOOT, 0);
    CHECK_EQ_INT(b.status, WB_BOOT_OK);
    CHECK_EQ_INT(b.info, IMG_LEN);
    CHECK(wb_boot_boot_requested(&g_boot));
    CHECK_EQ_INT(reset(), WB_BOOT_START_APP);
    /* the bootloader sector was never written */
    for (uint32_t i = 0; i < WB_BOOT_SIZE; i++) {
        if (g_mem[i] != 0xFF) {
            CHECK(!"bootloader sector touched");
            break;
        }
    }
}

static void test_odd_length_image(void)
{
    fresh("stm32f205rb");
    make_image(g_img, 10001, g_board, FW_BACKEND_ID_FIXED, 7); /* not a multiple of 4 */
    flash_whole(g_img, 10001);
    CHECK_EQ_INT(memcmp(app_slot(), g_img, 10001), 0);
    CHECK_EQ_INT(block(g_img, 10001, 2501).status, WB_BOOT_BAD_STATE); /* after commit */
    CHECK_EQ_INT(reset(), WB_BOOT_START_APP);
}

static void test_bad_frame_crc_rejected_then_retried(void)
{
    fresh("stm32f446re");
    make_image(g_img, IMG_LEN, g_board, FW_BACKEND_ID_FLOAT, 2);
    CHECK_EQ_INT(send_blocks(g_img, IMG_LEN, 10), 0);
    wb_can_frame f;
    data_frame(g_img, IMG_LEN, 10, &f);
    f.data[3] ^= 0x10; /* one bit flipped in flight */
    ack_t a = exchange(&f);
    CHECK_EQ_INT(a.status, WB_BOOT_BAD_CRC);
    CHECK_EQ_INT(a.info, 10); /* still expecting block 10 */
    data_frame(g_img, IMG_LEN, 10, &f);
    f.data[0] ^= 0x01; /* the block number itself damaged: 11 */
    CHECK_EQ_INT(exchange(&f).status, WB_BOOT_BAD_CRC);
    CHECK_EQ_INT(block(g_img, IMG_LEN, 10).status, WB_BOOT_OK); /* the retry */
    for (uint32_t b = 11; b < IMG_LEN / 4; b++) {
        CHECK_EQ_INT(block(g_img, IMG_LEN, b).status, WB_BOOT_OK);
    }
    CHECK_EQ_INT(cmd(WB_BOOT_OP_VERIFY, 0).status, WB_BOOT_OK);
    data_frame(g_img, IMG_LEN, 0, &f);
    f.dlc = 7;
    CHECK_EQ_INT(exchange(&f).status, WB_BOOT_BAD_CRC); /* a short frame: same class */
}

static void test_order_and_duplicates(void)
{
    fresh("stm32f446re");
    make_image(g_img, IMG_LEN, g_board, FW_BACKEND_ID_FLOAT, 3);
    CHECK_EQ_INT(send_blocks(g_img, IMG_LEN, 5), 0);
    ack_t a = block(g_img, IMG_LEN, 7);
    CHECK_EQ_INT(a.status, WB_BOOT_OUT_OF_ORDER);
    CHECK_EQ_INT(a.seq, 7);
    CHECK_EQ_INT(a.info, 5);
    CHECK_EQ_INT(block(g_img, IMG_LEN, 3).status, WB_BOOT_OUT_OF_ORDER); /* too old */
    a = block(g_img, IMG_LEN, 4); /* the last one again: its ack was lost */
    CHECK_EQ_INT(a.status, WB_BOOT_OK);
    CHECK_EQ_INT(a.info, 5);
    CHECK_EQ_INT(g_boot.retries, 1);
    CHECK_EQ_INT(g_boot.blocks_written, 5);
    CHECK_EQ_INT(cmd(WB_BOOT_OP_VERIFY, 0).status, WB_BOOT_BAD_STATE); /* incomplete */
}

static void test_range(void)
{
    fresh("stm32f205rb");
    make_image(g_img, 1024, g_board, FW_BACKEND_ID_FIXED, 4);
    CHECK_EQ_INT(cmd(WB_BOOT_OP_ENTER, 0).status, WB_BOOT_OK);
    CHECK_EQ_INT(cmd(WB_BOOT_OP_ERASE, WB_BOOT_APP_SIZE + 1).status, WB_BOOT_OUT_OF_RANGE);
    CHECK_EQ_INT(cmd(WB_BOOT_OP_ERASE, 0x100).status, WB_BOOT_OUT_OF_RANGE); /* no header */
    CHECK_EQ_INT(send_blocks(g_img, 1024, 256), 0);
    ack_t a = block(g_img, 1024, 256); /* past the declared 1024 bytes */
    CHECK_EQ_INT(a.status, WB_BOOT_OUT_OF_RANGE);
    CHECK_EQ_INT(cmd(WB_BOOT_OP_VERIFY, 0).status, WB_BOOT_OK);
    /* the staging slot beyond the image stays erased: nothing was written out of range */
    CHECK_EQ_INT(g_mem[WB_BOOT_STAGE_ADDR - WB_BOOT_FLASH_BASE + 1024], 0xFF);
}

static void test_wrong_target_and_backend(void)
{
    const wb_boot_board *f205 = wb_boot_board_find("stm32f205rb");
    fresh("stm32f446re"); /* the float board */
    make_image(g_img, IMG_LEN, g_board, FW_BACKEND_ID_FLOAT, 5);
    flash_whole(g_img, IMG_LEN); /* its own image first */
    make_image(g_bad, IMG_LEN, f205, FW_BACKEND_ID_FIXED, 6); /* the fixed image */
    int st = send_blocks(g_bad, IMG_LEN, IMG_LEN / 4);
    CHECK_EQ_INT(st, WB_BOOT_WRONG_TARGET);
    CHECK_EQ_INT(g_boot.next_block, (FW_IMAGE_HEADER_OFFSET + FW_IMAGE_HEADER_SIZE) / 4);
    CHECK_EQ_INT(g_boot.state, WB_BOOT_SESSION);
    CHECK_EQ_INT(block(g_bad, IMG_LEN, 144).status, WB_BOOT_BAD_STATE); /* transfer over */
    CHECK_EQ_INT(cmd(WB_BOOT_OP_COMMIT, 0).status, WB_BOOT_BAD_STATE);
    /* F446 part, F446 board name, but the fixed backend */
    make_image(g_bad, IMG_LEN, g_board, FW_BACKEND_ID_FIXED, 6);
    CHECK_EQ_INT(send_blocks(g_bad, IMG_LEN, IMG_LEN / 4), WB_BOOT_WRONG_BACKEND);
    /* header length disagreeing with ERASE's */
    make_image(g_bad, IMG_LEN - 4, g_board, FW_BACKEND_ID_FLOAT, 6);
    CHECK_EQ_INT(send_blocks(g_bad, IMG_LEN, IMG_LEN / 4), WB_BOOT_BAD_HEADER);
    /* the old image is untouched and boots */
    CHECK_EQ_INT(memcmp(app_slot(), g_img, IMG_LEN), 0);
    CHECK_EQ_INT(reset(), WB_BOOT_START_APP);
}

static void test_verify_failed_keeps_old(void)
{
    fresh("stm32f446re");
    make_image(g_img, IMG_LEN, g_board, FW_BACKEND_ID_FLOAT, 8);
    flash_whole(g_img, IMG_LEN);
    make_image(g_bad, IMG_LEN, g_board, FW_BACKEND_ID_FLOAT, 9);
    g_bad[9000] ^= 0x80; /* damaged after stamping: the header is fine, the CRC is not */
    CHECK_EQ_INT(send_blocks(g_bad, IMG_LEN, IMG_LEN / 4), 0);
    ack_t v = cmd(WB_BOOT_OP_VERIFY, 0);
    CHECK_EQ_INT(v.status, WB_BOOT_VERIFY_FAILED);
    CHECK_EQ_INT(cmd(WB_BOOT_OP_COMMIT, 0).status, WB_BOOT_BAD_STATE);
    CHECK_EQ_INT(memcmp(app_slot(), g_img, IMG_LEN), 0);
    CHECK_EQ_INT(reset(), WB_BOOT_START_APP);
}

static void test_state_and_argument_errors(void)
{
    fresh("stm32f446re");
    make_image(g_img, IMG_LEN, g_board, FW_BACKEND_ID_FLOAT, 10);
    CHECK_EQ_INT(cmd(WB_BOOT_OP_ERASE, IMG_LEN).status, WB_BOOT_BAD_STATE); /* before ENTER */
    CHECK_EQ_INT(block(g_img, IMG_LEN, 0).status, WB_BOOT_BAD_STATE);
    CHECK_EQ_INT(cmd(WB_BOOT_OP_ENTER, 0).status, WB_BOOT_OK);
    CHECK_EQ_INT(cmd(WB_BOOT_OP_VERIFY, 0).status, WB_BOOT_BAD_STATE);
    CHECK_EQ_INT(cmd(99, 0).status, WB_BOOT_BAD_ARG);
    ack_t s = cmd(WB_BOOT_OP_STATUS, 0);
    CHECK_EQ_INT(s.status, WB_BOOT_OK);
    CHECK_EQ_INT(s.state, WB_BOOT_SESSION);
    /* a reserved field not zero, with a valid CRC */
    int32_t raw[WB_FLASH_CMD_NSIG] = {WB_BOOT_OP_STATUS, 1, 0, 0, 0};
    wb_can_frame f;
    wb_encode(&wb_flash_cmd_desc, WB_FLASH_CMD_ID_BASE + NODE, raw, &f);
    f.data[5] = 1;
    f.data[7] = wb_crc8(f.id, f.data, 7);
    CHECK_EQ_INT(exchange(&f).status, WB_BOOT_BAD_ARG);
    /* another node's frames, and the application's MODE frame, are not the bootloader's */
    cmd_frame(WB_BOOT_OP_ENTER, 1, 0, &f);
    f.id = WB_FLASH_CMD_ID_BASE + NODE + 1;
    wb_can_frame a;
    CHECK_EQ_INT(wb_boot_handle(&g_boot, &f, &a), 0);
    f.id = WB_MODE_ID_BASE + NODE;
    CHECK_EQ_INT(wb_boot_handle(&g_boot, &f, &a), 0);
}

/* A transfer cut after any number of blocks (the process killed, the power lost) leaves the old
 * image in place: the next reset boots it. */
static void test_interrupted_transfer_keeps_old(void)
{
    static const uint32_t cuts[] = {0, 1, 143, 144, 2048, IMG_LEN / 4 - 1, IMG_LEN / 4};
    for (unsigned i = 0; i < sizeof cuts / sizeof cuts[0]; i++) {
        fresh("stm32f446re");
        make_image(g_img, IMG_LEN, g_board, FW_BACKEND_ID_FLOAT, 11);
        flash_whole(g_img, IMG_LEN);
        make_image(g_img2, IMG_LEN, g_board, FW_BACKEND_ID_FLOAT, 12);
        CHECK_EQ_INT(send_blocks(g_img2, IMG_LEN, cuts[i]), 0);
        if (cuts[i] == IMG_LEN / 4) {
            CHECK_EQ_INT(cmd(WB_BOOT_OP_VERIFY, 0).status, WB_BOOT_OK); /* verified, no commit */
        }
        CHECK_EQ_INT(reset(), WB_BOOT_START_APP);
        CHECK_EQ_INT(memcmp(app_slot(), g_img, IMG_LEN), 0);
    }
}

/* A commit cut at every one of its erase/program calls: the next reset either finds the old
 * image intact (cut before the erase) or copies the verified new one again. Never STAY. */
static void test_interrupted_commit_recovers(void)
{
    fresh("stm32f446re");
    make_image(g_img, IMG_LEN, g_board, FW_BACKEND_ID_FLOAT, 13);
    make_image(g_img2, IMG_LEN, g_board, FW_BACKEND_ID_FLOAT, 14);
    uint32_t calls = 1 + IMG_LEN / sizeof g_boot.buf; /* 1 erase + the program calls */
    int recovered = 0;
    for (uint32_t k = 0; k <= calls; k++) {
        fresh("stm32f446re");
        flash_whole(g_img, IMG_LEN);
        CHECK_EQ_INT(send_blocks(g_img2, IMG_LEN, IMG_LEN / 4), 0);
        CHECK_EQ_INT(cmd(WB_BOOT_OP_VERIFY, 0).status, WB_BOOT_OK);
        g_mf.fail_after = (long)k;
        int st = cmd(WB_BOOT_OP_COMMIT, 0).status;
        CHECK_EQ_INT(st, k < calls ? WB_BOOT_FLASH_ERROR : WB_BOOT_OK);
        wb_boot_start s = reset();
        if (k == 0) {
            CHECK_EQ_INT(s, WB_BOOT_START_APP); /* the erase never happened */
            CHECK_EQ_INT(memcmp(app_slot(), g_img, IMG_LEN), 0);
        } else if (k < calls) {
            CHECK_EQ_INT(s, WB_BOOT_START_RECOVERED);
            CHECK_EQ_INT(memcmp(app_slot(), g_img2, IMG_LEN), 0);
            recovered++;
        } else {
            CHECK_EQ_INT(s, WB_BOOT_START_APP);
            CHECK_EQ_INT(memcmp(app_slot(), g_img2, IMG_LEN), 0);
        }
    }
    CHECK_EQ_INT(recovered, calls - 1);
}

/* Malformed and random frames: each one for the bootloader gets exactly one ack that decodes;
 * the app slot and the bootloader sector never change (no COMMIT can succeed: no random
 * transfer verifies). */
static void test_malformed_frames(void)
{
    fresh("stm32f446re");
    make_image(g_img, IMG_LEN, g_board, FW_BACKEND_ID_FLOAT, 15);
    flash_whole(g_img, IMG_LEN);
    static uint8_t before[WB_BOOT_STAGE_ADDR - WB_BOOT_FLASH_BASE];
    memcpy(before, g_mem, sizeof before);
    uint32_t x = 12345u;
    unsigned handled = 0, ok = 0;
    for (unsigned i = 0; i < 200000u; i++) {
        wb_can_frame f;
        x = x * 1664525u + 1013904223u;
        unsigned kind = (x >> 24) % 4u;
        if (kind == 0) { /* valid CRC, random fields: exercises the state machine */
            int32_t raw[WB_FLASH_CMD_NSIG] = {(int32_t)((x >> 8) % 9u), (int32_t)(x & 0xFF),
                                              (int32_t)((x >> 4) % 40000u), 0, 0};
            wb_encode(&wb_flash_cmd_desc, WB_FLASH_CMD_ID_BASE + NODE, raw, &f);
        } else if (kind == 1) {
            data_frame(g_img, IMG_LEN, (x >> 8) % 5000u, &f);
        } else { /* anything: random ID near the flash IDs, DLC, bytes */
            f.id = WB_FLASH_CMD_ID_BASE + ((x >> 8) % 0x30u);
            f.dlc = (uint8_t)((x >> 16) % 9u);
            for (unsigned j = 0; j < 8; j++) {
                x = x * 1664525u + 1013904223u;
                f.data[j] = (uint8_t)(x >> 24);
            }
        }
        wb_can_frame a;
        uint32_t acks = g_boot.acks;
        int h = wb_boot_handle(&g_boot, &f, &a);
        int mine = f.id == WB_FLASH_CMD_ID_BASE + NODE || f.id == WB_FLASH_DATA_ID_BASE + NODE;
        CHECK_EQ_INT(h, mine);
        CHECK_EQ_INT(g_boot.acks, acks + (uint32_t)mine);
        if (h) {
            int32_t raw[WB_MAX_SIGS];
            CHECK_EQ_INT(wb_decode(&wb_flash_ack_desc, &a, raw), WB_OK);
            handled++;
            ok += raw[WB_FLASH_ACK_FA_STATUS] == WB_BOOT_OK;
        }
        if (check_failures) {
            printf("  at frame %u\n", i);
            return;
        }
    }
    CHECK_EQ_INT(memcmp(before, g_mem, sizeof before), 0);
    CHECK(handled > 50000u);
    CHECK(ok > 1000u); /* the state machine was really driven, not just refusing */
    CHECK_EQ_INT(reset(), WB_BOOT_START_APP);
}

int main(void)
{
    RUN(test_empty_board_stays);
    RUN(test_whole_transfer_byte_for_byte);
    RUN(test_odd_length_image);
    RUN(test_bad_frame_crc_rejected_then_retried);
    RUN(test_order_and_duplicates);
    RUN(test_range);
    RUN(test_wrong_target_and_backend);
    RUN(test_verify_failed_keeps_old);
    RUN(test_state_and_argument_errors);
    RUN(test_interrupted_transfer_keeps_old);
    RUN(test_interrupted_commit_recovers);
    RUN(test_malformed_frames);
    return check_summary("boot");
}
