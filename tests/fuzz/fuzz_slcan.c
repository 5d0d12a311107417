/*
 * fuzz_slcan.c - libFuzzer harness on the PIL board's SLCAN input: the bytes the UART delivers
 * go through the port's line parser (firmware/ports/qemu/wb_slcan.c) and dispatch (pil_node.c)
 * into the board application, the control core running on every SENSOR frame.
 * Invariants after every byte (a violation aborts: a finding):
 *   - rejected lines are counted once each, by class: total == sum over the classes, and the
 *     board answered exactly one BEL per rejected line;
 *   - the parser's line buffer and the robot-frame ring stay within their sizes;
 *   - everything the board writes back parses cleanly (frames, '\r' acknowledges, BEL): the
 *     port never emits a malformed line, whatever it is fed;
 *   - the board state stays one of the five.
 * And a round trip: the first 11 bytes as a frame, encoded and parsed, give the same frame.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pil_node.h"
#include "wb_slcan.h"

#define check(cond) check_at((cond), __LINE__, #cond)
static void check_at(int cond, int line, const char *what)
{
    if (!cond) {
        fprintf(stderr, "invariant violated (fuzz_slcan.c:%d): %s\n", line, what);
        abort();
    }
}

static wb_slcan_rx echo;     /* parses what the board writes */
static uint32_t bels, acks;

static void board_write(const char *s, uint32_t n)
{
    for (uint32_t i = 0; i < n; i++) {
        if (s[i] == '\a') {
            bels++;
            continue;
        }
        if (s[i] == '\r' && echo.len == 0u) {
            acks++;
            continue;
        }
        wb_can_frame f;
        const wb_slcan_event e = wb_slcan_feed(&echo, s[i], &f);
        check(e == WB_SLCAN_NONE || e == WB_SLCAN_FRAME);
    }
}

static void round_trip(const uint8_t *d, size_t n)
{
    if (n < 11u) {
        return;
    }
    wb_can_frame f = {((uint32_t)d[0] << 8 | d[1]) & 0x7FFu, (uint8_t)(d[2] % 9u), {0}};
    memcpy(f.data, d + 3, 8);
    for (unsigned i = f.dlc; i < 8u; i++) {
        f.data[i] = 0; /* bytes beyond the DLC are not carried */
    }
    char line[WB_SLCAN_FRAME_CHARS];
    const size_t len = wb_slcan_encode(&f, line, sizeof line);
    check(len == 6u + 2u * f.dlc);
    wb_slcan_rx p;
    wb_slcan_init(&p, 1);
    wb_can_frame g;
    memset(&g, 0, sizeof g);
    wb_slcan_event e = WB_SLCAN_NONE;
    for (size_t i = 0; i < len; i++) {
        e = wb_slcan_feed(&p, line[i], &g);
    }
    check(e == WB_SLCAN_FRAME && g.id == f.id && g.dlc == f.dlc && !memcmp(g.data, f.data, 8));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static pil_node node;
    round_trip(data, size);
    /* the node from the first byte; then every byte as received, the channel open or not as
     * the input says (it starts closed, as after reset) */
    const uint8_t id = size ? (uint8_t)(1u + data[0] % 4u) : 1u;
    pil_node_init(&node, id, board_write);
    wb_slcan_init(&echo, 1);
    bels = acks = 0;
    for (size_t i = size ? 1u : 0u; i < size; i++) {
        const pil_result r = pil_node_feed(&node, (char)data[i]);
        uint32_t sum = 0;
        for (unsigned k = 0; k < (unsigned)WB_SLCAN_BAD_CLASSES; k++) {
            sum += node.slcan.rejected_by[k];
        }
        check(sum == node.slcan.rejected);
        check(bels == node.slcan.rejected);
        check(node.slcan.len <= WB_SLCAN_LINE_MAX);
        check(node.robot_count <= PIL_ROBOT_RING);
        check((unsigned)node.board.state <= WB_STATE_FAULT);
        check(echo.rejected == 0u);
        if (r == PIL_CLOSED) {
            break;
        }
    }
    return 0;
}
