/*
 * wb_boot.h - the hardware-free bootloader core: the flash protocol (FLASH_CMD / FLASH_DATA /
 * FLASH_ACK in firmware/protocol/wallbrace.dbc), the image checks and the boot decision.
 *
 * The same code runs in the STM32 bootloader images (firmware/boot/stm32, register-level flash
 * driver), in the Linux bootloader process (firmware/ports/linux/wb_bootloader.c, file-backed
 * flash on SocketCAN) and in the host unit tests. Everything the hardware does is behind
 * wb_boot_flash; the core never touches a pointer into flash, so a file or a RAM array can stand
 * in for the part.
 *
 * Flash layout (both boards, see firmware/boards/README.md "Bootloader and flash layout"):
 *   boot     sector 0            the bootloader (<= 8 KiB of the 16 KiB sector)
 *   app      sectors 1-2, 32 KiB  the slot the application is linked for and runs from
 *   stage    sector 4, 64 KiB     where a new image is received and verified (only the first
 *                                 app_size bytes are used)
 * Recovery rule ("verify before commit"): a transfer only ever writes the staging slot, so the
 * old application stays bootable until the new one has verified there. COMMIT copies the
 * verified staging image into the app slot. If that copy is interrupted, the app slot fails its
 * check at the next reset while the staging slot still holds the verified image, and
 * wb_boot_startup() copies it again. A board is never left without a bootable image once one
 * has been committed, whatever point a transfer or a commit is cut at.
 *
 * No dynamic allocation; every loop is bounded by the slot size.
 */
#ifndef WB_BOOT_H
#define WB_BOOT_H

#include <stdint.h>

#include "image_header.h"
#include "wb_codec.h"

/* Flash access. Addresses are absolute (0x0800 0000 based on both parts). Each returns 0 on
 * success, non-zero on a flash error. */
typedef struct {
    /* Erases every sector that holds [addr, addr + len); the core only passes whole slots. */
    int (*erase)(void *ctx, uint32_t addr, uint32_t len);
    /* Programs len bytes (a multiple of 4, addr 4-aligned) into erased flash. */
    int (*program)(void *ctx, uint32_t addr, const uint8_t *data, uint32_t len);
    /* Reads len bytes. */
    int (*read)(void *ctx, uint32_t addr, uint8_t *data, uint32_t len);
    void *ctx;
} wb_boot_flash;

#ifdef WB_BOOT_STATIC_FLASH
/* The MCU port's driver, called directly (see wb_boot.c); the wb_boot_flash pointers are unused
 * there except ctx. */
int wb_boot_port_erase(void *ctx, uint32_t addr, uint32_t len);
int wb_boot_port_program(void *ctx, uint32_t addr, const uint8_t *data, uint32_t len);
int wb_boot_port_read(void *ctx, uint32_t addr, uint8_t *data, uint32_t len);
#endif

/* What this board is: the slots and the identity an image's header must name. */
typedef struct {
    uint32_t app_addr;     /* app slot start = the load address images are linked for */
    uint32_t app_size;     /* app slot size = the largest image accepted */
    uint32_t stage_addr;   /* staging slot start */
    uint32_t stage_size;   /* staging slot size (erased whole; >= app_size) */
    uint16_t target_devid; /* DBGMCU DEV_ID the header must carry */
    uint16_t cpu_partno;   /* CPUID.PARTNO the header must carry */
    uint8_t backend;       /* FW_BACKEND_ID_* this board's application uses */
    uint8_t node;          /* protocol node 1..4 */
    char board[12];        /* board name, NUL padded, as in the header */
} wb_boot_config;

/* FC_OP / FA_OP values (the DBC's VAL_ table). */
enum {
    WB_BOOT_OP_ENTER = 1,
    WB_BOOT_OP_ERASE = 2,
    WB_BOOT_OP_VERIFY = 3,
    WB_BOOT_OP_COMMIT = 4,
    WB_BOOT_OP_BOOT = 5,
    WB_BOOT_OP_STATUS = 6,
    WB_BOOT_OP_ABORT = 7,
    WB_BOOT_OP_DATA = 16
};

/* FA_STATUS values. */
typedef enum {
    WB_BOOT_OK = 0,
    WB_BOOT_BAD_CRC = 1,       /* the frame's CRC-8 failed (or its DLC / a reserved field) */
    WB_BOOT_BAD_STATE = 2,     /* valid command the current state does not accept */
    WB_BOOT_OUT_OF_ORDER = 3,  /* a block other than the next one (or the last one again) */
    WB_BOOT_OUT_OF_RANGE = 4,  /* a block past the declared length, or a length over the slot */
    WB_BOOT_WRONG_TARGET = 5,  /* header names another board / part / core */
    WB_BOOT_WRONG_BACKEND = 6, /* header names another numeric backend */
    WB_BOOT_VERIFY_FAILED = 7, /* CRC-32 of the received image differs from its header */
    WB_BOOT_BAD_HEADER = 8,    /* no header, unstamped, other load address or length */
    WB_BOOT_FLASH_ERROR = 9,   /* erase / program / read-back failed */
    WB_BOOT_BAD_ARG = 10,      /* unknown operation */
    WB_BOOT_NO_APP = 11        /* BOOT asked but the app slot holds no valid image */
} wb_boot_status;

/* FA_STATE values. */
typedef enum {
    WB_BOOT_IDLE = 0,      /* not in a session: the reset window, or no valid app */
    WB_BOOT_SESSION = 1,   /* ENTER received; nothing being received */
    WB_BOOT_RECEIVING = 2, /* staging slot erased, blocks arriving */
    WB_BOOT_VERIFIED = 3,  /* staging image complete and verified */
    WB_BOOT_COMMITTED = 4  /* copied into the app slot and verified there */
} wb_boot_state;

typedef struct {
    wb_boot_config cfg;
    wb_boot_flash flash;
    wb_boot_state state;
    uint32_t length;       /* declared image length of the transfer (ERASE) */
    uint32_t next_block;   /* next block expected */
    uint8_t header_ok;     /* the header of the staged image was checked */
    uint8_t boot_requested;
    /* counters for the ports' logs and the tests */
    uint32_t frames, acks, rejected, blocks_written, retries;
    uint8_t buf[256];      /* copy / CRC buffer (no stack arrays of that size on the MCU) */
} wb_boot;

/* Result of the boot-time decision. */
typedef enum {
    WB_BOOT_START_APP = 0,       /* app slot valid */
    WB_BOOT_START_RECOVERED = 1, /* app slot was invalid, staging copied into it, now valid */
    WB_BOOT_START_STAY = 2       /* no valid image anywhere: stay in the bootloader */
} wb_boot_start;

void wb_boot_init(wb_boot *b, const wb_boot_config *cfg, const wb_boot_flash *flash);

/* The reset decision: checks the app slot; if it is invalid and the staging slot holds a
 * valid image (an interrupted commit), copies it over first. */
wb_boot_start wb_boot_startup(wb_boot *b);

/* Checks the image in a slot: header fields against cfg, length <= app_size, CRC-32 of the
 * payload. *len_out gets the image length (0 when the header is unusable). */
wb_boot_status wb_boot_check_slot(wb_boot *b, uint32_t slot_addr, uint32_t *len_out);

/* Handles one received frame. Returns 1 and fills *ack when the frame was for this node's
 * bootloader (FLASH_CMD or FLASH_DATA with its ID; every one is answered), 0 otherwise. */
int wb_boot_handle(wb_boot *b, const wb_can_frame *rx, wb_can_frame *ack);

/* True once a BOOT command was acknowledged OK: the port jumps after sending that ack. */
static inline int wb_boot_boot_requested(const wb_boot *b) { return b->boot_requested != 0u; }
/* True after ENTER: the port stops counting its reset window. */
static inline int wb_boot_in_session(const wb_boot *b) { return b->state != WB_BOOT_IDLE; }

#endif /* WB_BOOT_H */
