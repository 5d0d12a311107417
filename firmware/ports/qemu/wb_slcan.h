/*
 * wb_slcan.h - CAN frames as SLCAN (Lawicel ASCII) lines, for the processor-in-the-loop boards:
 * the emulated Cortex-M has no CAN controller QEMU models, so its frames cross a UART. The same
 * code runs in the QEMU port (firmware/ports/qemu/pil_board.c) and in the host bridge
 * (host_sim/pil), so both ends parse and print exactly one dialect.
 *
 * Lines (each ends with '\r'; a '\n' before or after is ignored, as serial terminals add one):
 *   tIIILDD..   standard data frame: 3 hex digits id (<= 0x7FF), DLC 0..8, 2*DLC hex digits
 *   O           open the channel (frames are refused until then)
 *   C           close the channel
 *   Sn          bit rate n = 0..8 (10 k .. 1 M); accepted only while closed, as on a Lawicel
 *               adapter
 * Commands are answered with '\r' (done) or '\a' (BEL, refused). Data frames are not answered
 * (no 'z' acknowledge): at one frame per board per tick each way the acknowledges would double
 * the UART traffic and say nothing the lockstep does not already check. Extended ('T') and
 * remote ('r', 'R') frames are refused: the robot bus uses neither. Hex digits may be upper or
 * lower case; wb_slcan_encode writes upper case.
 *
 * Everything malformed is counted by class and never half-applied: a line longer than any valid
 * one is discarded up to its '\r' (counted once as too long).
 */
#ifndef WB_SLCAN_H
#define WB_SLCAN_H

#include <stddef.h>
#include <stdint.h>

#include "wb_codec.h"

/* "t" + 3 id + 1 dlc + 16 data: the longest valid line without its '\r'. */
#define WB_SLCAN_LINE_MAX 21u
/* The longest line wb_slcan_encode writes, with its '\r'. */
#define WB_SLCAN_FRAME_CHARS 22u

typedef enum {
    WB_SLCAN_NONE = 0,    /* no complete line yet */
    WB_SLCAN_FRAME,       /* *out holds a data frame */
    WB_SLCAN_OPEN,        /* 'O' accepted */
    WB_SLCAN_CLOSE,       /* 'C' accepted */
    WB_SLCAN_BITRATE,     /* 'Sn' accepted (wb_slcan_rx.bitrate) */
    WB_SLCAN_ERROR        /* a malformed or refused line (counted in rejected_by) */
} wb_slcan_event;

/* Why a line was rejected (index into rejected_by). */
typedef enum {
    WB_SLCAN_BAD_NONE = 0,
    WB_SLCAN_BAD_TOO_LONG,   /* longer than WB_SLCAN_LINE_MAX */
    WB_SLCAN_BAD_COMMAND,    /* unknown or unsupported first character, empty line */
    WB_SLCAN_BAD_HEX,        /* a non-hex digit where one is required */
    WB_SLCAN_BAD_ID,         /* id above 0x7FF */
    WB_SLCAN_BAD_DLC,        /* DLC above 8 */
    WB_SLCAN_BAD_LENGTH,     /* data digits do not match the DLC, or stray characters */
    WB_SLCAN_BAD_CLOSED,     /* a data frame while the channel is closed */
    WB_SLCAN_BAD_STATE,      /* 'S' while open */
    WB_SLCAN_BAD_CLASSES
} wb_slcan_bad;

typedef struct {
    char line[WB_SLCAN_LINE_MAX];
    uint8_t len;
    uint8_t discarding;  /* an over-long line: skip to its '\r' */
    uint8_t open;
    uint8_t bitrate;     /* last 'Sn' (0..8); 8 (1 Mbit/s, the robot bus) at reset */
    uint32_t frames;     /* data frames parsed */
    uint32_t rejected;   /* lines rejected, total */
    uint32_t rejected_by[WB_SLCAN_BAD_CLASSES];
    uint8_t last_bad;
} wb_slcan_rx;

/* open: start with the channel open (the host side: the bridge checks frames, not state). */
void wb_slcan_init(wb_slcan_rx *p, int open);

/* One received character. Returns the event the character completes (WB_SLCAN_NONE mostly);
 * on WB_SLCAN_FRAME the frame is in *out. Bounded: constant work per character. */
wb_slcan_event wb_slcan_feed(wb_slcan_rx *p, char c, wb_can_frame *out);

/* Writes f as "tIIILDD..\r" into buf (cap >= WB_SLCAN_FRAME_CHARS); returns the length, or 0
 * when the frame cannot be represented (id > 0x7FF, dlc > 8) or buf is too small. */
size_t wb_slcan_encode(const wb_can_frame *f, char *buf, size_t cap);

#endif
