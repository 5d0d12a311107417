/*
 * pil_node.h - one PIL board behind an SLCAN byte stream: the part of the PIL board that does
 * not depend on where it runs. The QEMU image (pil_board.c) feeds it UART bytes; the host
 * process wb-pil-board (host_sim/pil) feeds it socket bytes, so a PIL trial and its host twin
 * run the same dispatch, and differ only in the compiler and the instruction set.
 *
 * Frames are dispatched as a CAN controller would: the node's SENSOR frame runs one control
 * tick (wb_board_service, as the Linux board process does), robot-bus frames this node accepts
 * (wb_board_rx_ids) are queued for the next tick, any other id is dropped by the "acceptance
 * filter" and counted. Commands are answered '\r', malformed lines '\a' (BEL).
 */
#ifndef PIL_NODE_H
#define PIL_NODE_H

#include <stdint.h>

#include "wb_board.h"
#include "wb_bus.h"
#include "wb_slcan.h"

/* Robot-bus frames queued for the next tick: more than a tick's setpoints, mode frames and
 * heartbeats from the master (a full ring drops and counts, like a full CAN mailbox). */
#define PIL_ROBOT_RING 32u

typedef void (*pil_write_fn)(const char *s, uint32_t n);

typedef struct {
    wb_board board;
    wb_slcan_rx slcan;
    wb_bus robot, plant;
    pil_write_fn write;
    wb_can_frame robot_q[PIL_ROBOT_RING];
    uint32_t robot_head, robot_count;
    wb_can_frame sensor;
    uint8_t sensor_pending;
    uint32_t ids[4];
    unsigned nids;
    uint32_t sensor_id;
    uint32_t ticks;
    uint32_t filtered;   /* frames for other nodes */
    uint32_t dropped;    /* frames lost to a full ring */
    uint32_t bad_tx;     /* frames the board produced that SLCAN cannot carry */
} pil_node;

typedef enum { PIL_MORE = 0, PIL_TICK = 1, PIL_CLOSED = 2 } pil_result;

/* node 1..4 with the board's default configuration (that of the in-process and Linux boards). */
void pil_node_init(pil_node *n, uint8_t node, pil_write_fn write);

/* One received byte: PIL_TICK when it completed the SENSOR frame and a tick ran, PIL_CLOSED
 * on 'C' (the run is over), else PIL_MORE. */
pil_result pil_node_feed(pil_node *n, char c);

/* The counters as one line (no '\n'), for the end of a run:
 *   PIL node=N ticks=T accepted=A rejected=R refused=F slcan_frames=S slcan_rejected=B
 *   filtered=U dropped=D state=E
 * Returns the length written (buf of at least 200 bytes). */
uint32_t pil_node_stats(const pil_node *n, char *buf, uint32_t cap);

/* Decimal text of v ending at end (which gets the '\0'); returns its start. No printf: the
 * QEMU image links no stdio. */
char *pil_utoa(uint32_t v, char *end);

#endif
