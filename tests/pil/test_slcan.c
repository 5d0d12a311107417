/*
 * test_slcan.c - the SLCAN line codec (firmware/ports/qemu/wb_slcan.c) and the PIL board's
 * dispatch (pil_node.c), on the host: every malformed-line class rejected and counted, nothing
 * half-applied, encode/parse round trips, and the tick order the lockstep relies on.
 */
#include <string.h>

#include "check.h"
#include "pil_node.h"
#include "wb_can_gen.h"
#include "wb_slcan.h"

/* Feeds a whole string; returns the last event other than NONE (NONE if there was none) and
 * the number of such events in *n. */
static wb_slcan_event feed(wb_slcan_rx *p, const char *s, wb_can_frame *f, int *n)
{
    wb_slcan_event last = WB_SLCAN_NONE;
    int k = 0;
    for (; *s != '\0'; s++) {
        const wb_slcan_event e = wb_slcan_feed(p, *s, f);
        if (e != WB_SLCAN_NONE) {
            last = e;
            k++;
        }
    }
    if (n) {
        *n = k;
    }
    return last;
}

static void test_frame_round_trip(void)
{
    wb_slcan_rx p;
    wb_slcan_init(&p, 1);
    wb_can_frame f = {0x7FF, 8, {0x00, 0x01, 0x7F, 0x80, 0xAB, 0xCD, 0xEF, 0xFF}}, g;
    char line[WB_SLCAN_FRAME_CHARS + 1];
    const size_t n = wb_slcan_encode(&f, line, sizeof line);
    CHECK_EQ_INT(n, 22);
    line[n] = '\0';
    CHECK(strcmp(line, "t7FF800017F80ABCDEFFF\r") == 0);
    memset(&g, 0x55, sizeof g);
    CHECK_EQ_INT(feed(&p, line, &g, NULL), WB_SLCAN_FRAME);
    CHECK_EQ_INT(g.id, 0x7FF);
    CHECK_EQ_INT(g.dlc, 8);
    CHECK(memcmp(g.data, f.data, 8) == 0);
    /* lower-case hex, DLC 0, and a terminal's '\n' are fine */
    CHECK_EQ_INT(feed(&p, "t0100\r\n", &g, NULL), WB_SLCAN_FRAME);
    CHECK_EQ_INT(g.id, 0x010);
    CHECK_EQ_INT(g.dlc, 0);
    CHECK_EQ_INT(feed(&p, "t0412abcd\r", &g, NULL), WB_SLCAN_FRAME);
    CHECK_EQ_INT(g.data[0], 0xAB);
    CHECK_EQ_INT(g.data[1], 0xCD);
    CHECK_EQ_INT(p.frames, 3);
    CHECK_EQ_INT(p.rejected, 0);
    /* what SLCAN cannot carry is not written */
    wb_can_frame big = {0x800, 1, {0}};
    CHECK_EQ_INT(wb_slcan_encode(&big, line, sizeof line), 0);
    wb_can_frame longf = {0x100, 9, {0}};
    CHECK_EQ_INT(wb_slcan_encode(&longf, line, sizeof line), 0);
    CHECK_EQ_INT(wb_slcan_encode(&f, line, 21), 0); /* buffer one short */
}

static void test_every_bad_class(void)
{
    static const struct {
        const char *line;
        wb_slcan_bad why;
    } cases[] = {
        {"\r", WB_SLCAN_BAD_COMMAND},
        {"x\r", WB_SLCAN_BAD_COMMAND},
        {"T000001230\r", WB_SLCAN_BAD_COMMAND}, /* extended frames: not on the robot bus */
        {"r1230\r", WB_SLCAN_BAD_COMMAND},      /* remote frames neither */
        {"t12G0\r", WB_SLCAN_BAD_HEX},
        {"t1231zz\r", WB_SLCAN_BAD_HEX},
        {"t12Z\r", WB_SLCAN_BAD_LENGTH},        /* too short for id and DLC */
        {"t8000\r", WB_SLCAN_BAD_ID},
        {"t1239\r", WB_SLCAN_BAD_DLC},
        {"t123200\r", WB_SLCAN_BAD_LENGTH},     /* one data byte of two */
        {"t12310000\r", WB_SLCAN_BAD_LENGTH},   /* one too many */
        {"O1\r", WB_SLCAN_BAD_LENGTH},
        {"S9\r", WB_SLCAN_BAD_HEX},
        {"t7FF800017F80ABCDEFFF00\r", WB_SLCAN_BAD_TOO_LONG},
    };
    const unsigned ncases = sizeof cases / sizeof cases[0];
    wb_slcan_rx p;
    wb_slcan_init(&p, 1);
    wb_can_frame f = {0x123, 2, {0xAA, 0xBB}};
    for (unsigned i = 0; i < ncases; i++) {
        int n = 0;
        const uint32_t before = p.rejected_by[cases[i].why];
        CHECK_EQ_INT(feed(&p, cases[i].line, &f, &n), WB_SLCAN_ERROR);
        CHECK_EQ_INT(n, 1); /* one rejection per line, however long */
        CHECK_EQ_INT(p.rejected_by[cases[i].why], before + 1u);
        CHECK_EQ_INT(p.last_bad, cases[i].why);
    }
    CHECK_EQ_INT(p.rejected, ncases);
    CHECK_EQ_INT(p.frames, 0);
    /* nothing half-applied: the frame buffer is as it was */
    CHECK_EQ_INT(f.id, 0x123);
    CHECK_EQ_INT(f.dlc, 2);
    CHECK_EQ_INT(f.data[0], 0xAA);
    /* a 1000-character line is one rejection, and the next line parses */
    for (int i = 0; i < 1000; i++) {
        CHECK_EQ_INT(wb_slcan_feed(&p, '5', &f), WB_SLCAN_NONE);
    }
    CHECK_EQ_INT(wb_slcan_feed(&p, '\r', &f), WB_SLCAN_ERROR);
    CHECK_EQ_INT(p.rejected_by[WB_SLCAN_BAD_TOO_LONG], 2);
    CHECK_EQ_INT(feed(&p, "t0011FF\r", &f, NULL), WB_SLCAN_FRAME);
}

static void test_channel_state(void)
{
    wb_slcan_rx p;
    wb_slcan_init(&p, 0);
    wb_can_frame f;
    CHECK_EQ_INT(feed(&p, "t0011FF\r", &f, NULL), WB_SLCAN_ERROR);
    CHECK_EQ_INT(p.rejected_by[WB_SLCAN_BAD_CLOSED], 1);
    CHECK_EQ_INT(feed(&p, "S6\r", &f, NULL), WB_SLCAN_BITRATE);
    CHECK_EQ_INT(p.bitrate, 6);
    CHECK_EQ_INT(feed(&p, "O\r", &f, NULL), WB_SLCAN_OPEN);
    CHECK_EQ_INT(feed(&p, "S8\r", &f, NULL), WB_SLCAN_ERROR); /* not while open */
    CHECK_EQ_INT(p.rejected_by[WB_SLCAN_BAD_STATE], 1);
    CHECK_EQ_INT(p.bitrate, 6);
    CHECK_EQ_INT(feed(&p, "t0011FF\r", &f, NULL), WB_SLCAN_FRAME);
    CHECK_EQ_INT(feed(&p, "C\r", &f, NULL), WB_SLCAN_CLOSE);
    CHECK_EQ_INT(feed(&p, "t0011FF\r", &f, NULL), WB_SLCAN_ERROR);
    CHECK_EQ_INT(p.rejected_by[WB_SLCAN_BAD_CLOSED], 2);
}

/* What the PIL node writes back, for the dispatch tests. */
static char out[4096];
static unsigned out_len;
static void capture(const char *s, uint32_t n)
{
    for (uint32_t i = 0; i < n && out_len + 1u < sizeof out; i++) {
        out[out_len++] = s[i];
    }
    out[out_len] = '\0';
}

static pil_result feed_node(pil_node *n, const char *s)
{
    pil_result last = PIL_MORE;
    for (; *s != '\0'; s++) {
        const pil_result r = pil_node_feed(n, *s);
        if (r != PIL_MORE) {
            last = r;
        }
    }
    return last;
}

static void sensor_line(uint8_t node, uint8_t tick, char *line)
{
    /* motor and link counts 0, the tick in the third signal */
    wb_can_frame f;
    memset(&f, 0, sizeof f);
    const int32_t raw[WB_SENSOR_NSIG] = {0, 0, tick};
    wb_encode(&wb_sensor_desc, WB_SENSOR_ID_BASE + node, raw, &f);
    line[wb_slcan_encode(&f, line, WB_SLCAN_FRAME_CHARS)] = '\0';
}

static void test_node_dispatch(void)
{
    static pil_node n;
    out_len = 0;
    pil_node_init(&n, 2, capture);
    char sensor[WB_SLCAN_FRAME_CHARS + 1];
    sensor_line(2, 0, sensor);
    /* closed: the sensor frame is refused with BEL, no tick */
    CHECK_EQ_INT(feed_node(&n, sensor), PIL_MORE);
    CHECK_EQ_INT(n.ticks, 0);
    CHECK(strcmp(out, "\a") == 0);
    out_len = 0;
    CHECK_EQ_INT(feed_node(&n, "O\r"), PIL_MORE);
    CHECK(strcmp(out, "\r") == 0);
    /* another node's frame is filtered; garbage is answered BEL and counted */
    out_len = 0;
    CHECK_EQ_INT(feed_node(&n, "t0310\rjunk\r"), PIL_MORE);
    CHECK_EQ_INT(n.filtered, 1);
    CHECK_EQ_INT(n.slcan.rejected, 2); /* the closed sensor frame and "junk" */
    CHECK(strcmp(out, "\a") == 0);
    /* a tick: the answer is one ACTUATOR frame of this node with the tick echoed */
    out_len = 0;
    CHECK_EQ_INT(feed_node(&n, sensor), PIL_TICK);
    CHECK_EQ_INT(n.ticks, 1);
    CHECK_EQ_INT(n.board.state, WB_STATE_DISABLED);
    wb_slcan_rx p;
    wb_slcan_init(&p, 1);
    wb_can_frame a;
    int events = 0;
    CHECK_EQ_INT(feed(&p, out, &a, &events), WB_SLCAN_FRAME);
    CHECK_EQ_INT(events, 1);
    CHECK_EQ_INT(a.id, WB_ACTUATOR_ID_BASE + 2u);
    CHECK_EQ_INT(wb_get_raw(a.data, &wb_actuator_desc.sigs[WB_ACTUATOR_AC_TICK]), 0);
    /* 40 robot frames for this node before a tick: the ring keeps 32, drops and counts 8 */
    wb_can_frame mode;
    memset(&mode, 0, sizeof mode);
    mode.id = WB_MODE_ID_BASE + 2u;
    mode.dlc = 2;
    char line[WB_SLCAN_FRAME_CHARS + 1];
    line[wb_slcan_encode(&mode, line, WB_SLCAN_FRAME_CHARS)] = '\0';
    for (int i = 0; i < 40; i++) {
        (void)feed_node(&n, line);
    }
    CHECK_EQ_INT(n.dropped, 8);
    CHECK_EQ_INT(n.robot_count, PIL_ROBOT_RING);
    sensor_line(2, 1, sensor);
    CHECK_EQ_INT(feed_node(&n, sensor), PIL_TICK);
    CHECK_EQ_INT(n.robot_count, 0); /* the tick handled every queued frame first */
    CHECK_EQ_INT(n.board.accepted + n.board.rejected + n.board.refused, 32);
    CHECK_EQ_INT(feed_node(&n, "C\r"), PIL_CLOSED);
    char stats[200];
    (void)pil_node_stats(&n, stats, sizeof stats);
    CHECK(strstr(stats, "PIL node=2 ticks=2 ") == stats);
    CHECK(strstr(stats, " dropped=8 ") != NULL);
    CHECK(strstr(stats, " filtered=1 ") != NULL);
}

int main(void)
{
    RUN(test_frame_round_trip);
    RUN(test_every_bad_class);
    RUN(test_channel_state);
    RUN(test_node_dispatch);
    return check_summary("slcan");
}
