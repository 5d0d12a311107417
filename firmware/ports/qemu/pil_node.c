#include "pil_node.h"

#include "wb_board_io.h"
#include "wb_can_gen.h"

static int slcan_send(wb_bus *bus, const wb_can_frame *f)
{
    pil_node *n = (pil_node *)bus->ctx;
    char line[WB_SLCAN_FRAME_CHARS];
    const uint32_t len = (uint32_t)wb_slcan_encode(f, line, sizeof line);
    if (len == 0u) {
        n->bad_tx++;
        return -22; /* EINVAL: not a standard data frame */
    }
    n->write(line, len);
    return 0;
}

/* Never waits: every frame before the SENSOR frame was parsed before the tick runs. */
static int robot_recv(wb_bus *bus, wb_can_frame *f, long timeout_us)
{
    (void)timeout_us;
    pil_node *n = (pil_node *)bus->ctx;
    if (n->robot_count == 0u) {
        return 0;
    }
    *f = n->robot_q[n->robot_head];
    n->robot_head = (n->robot_head + 1u) % PIL_ROBOT_RING;
    n->robot_count--;
    return 1;
}

static int plant_recv(wb_bus *bus, wb_can_frame *f, long timeout_us)
{
    (void)timeout_us;
    pil_node *n = (pil_node *)bus->ctx;
    if (!n->sensor_pending) {
        return 0;
    }
    *f = n->sensor;
    n->sensor_pending = 0;
    return 1;
}

void pil_node_init(pil_node *n, uint8_t node, pil_write_fn write)
{
    wb_board_config cfg;
    wb_board_default_config(&cfg, node);
    wb_board_init(&n->board, &cfg);
    wb_slcan_init(&n->slcan, 0);
    n->robot.send = slcan_send;
    n->robot.recv = robot_recv;
    n->robot.ctx = n;
    n->plant.send = slcan_send;
    n->plant.recv = plant_recv;
    n->plant.ctx = n;
    n->write = write;
    n->robot_head = n->robot_count = 0;
    n->sensor_pending = 0;
    n->nids = wb_board_rx_ids(&cfg, n->ids, 4);
    n->sensor_id = WB_SENSOR_ID_BASE + node;
    n->ticks = n->filtered = n->dropped = n->bad_tx = 0;
}

static void queue_robot(pil_node *n, const wb_can_frame *f)
{
    unsigned mine = 0;
    for (unsigned i = 0; i < n->nids; i++) {
        mine |= (unsigned)(f->id == n->ids[i]);
    }
    if (!mine) {
        n->filtered++;
    } else if (n->robot_count == PIL_ROBOT_RING) {
        n->dropped++;
    } else {
        n->robot_q[(n->robot_head + n->robot_count) % PIL_ROBOT_RING] = *f;
        n->robot_count++;
    }
}

pil_result pil_node_feed(pil_node *n, char c)
{
    wb_can_frame f;
    switch (wb_slcan_feed(&n->slcan, c, &f)) {
    case WB_SLCAN_OPEN:
    case WB_SLCAN_BITRATE:
        n->write("\r", 1);
        return PIL_MORE;
    case WB_SLCAN_CLOSE:
        n->write("\r", 1);
        return PIL_CLOSED;
    case WB_SLCAN_ERROR:
        n->write("\a", 1);
        return PIL_MORE;
    case WB_SLCAN_FRAME:
        if (f.id != n->sensor_id) {
            queue_robot(n, &f);
            return PIL_MORE;
        }
        n->sensor = f;
        n->sensor_pending = 1;
        if (wb_board_service(&n->board, &n->robot, &n->plant) == 1) {
            n->ticks++;
            return PIL_TICK;
        }
        return PIL_MORE;
    case WB_SLCAN_NONE:
    default:
        return PIL_MORE;
    }
}

char *pil_utoa(uint32_t v, char *end)
{
    *--end = '\0';
    do {
        *--end = (char)('0' + v % 10u);
        v /= 10u;
    } while (v != 0u);
    return end;
}

static uint32_t append(char *buf, uint32_t at, uint32_t cap, const char *name, uint32_t v)
{
    char num[12];
    const char *d = pil_utoa(v, num + sizeof num);
    for (const char *s = name; *s != '\0' && at + 1u < cap; s++) {
        buf[at++] = *s;
    }
    for (; *d != '\0' && at + 1u < cap; d++) {
        buf[at++] = *d;
    }
    buf[at] = '\0';
    return at;
}

uint32_t pil_node_stats(const pil_node *n, char *buf, uint32_t cap)
{
    uint32_t at = 0;
    at = append(buf, at, cap, "PIL node=", n->board.cfg.node);
    at = append(buf, at, cap, " ticks=", n->ticks);
    at = append(buf, at, cap, " accepted=", n->board.accepted);
    at = append(buf, at, cap, " rejected=", n->board.rejected);
    at = append(buf, at, cap, " refused=", n->board.refused);
    at = append(buf, at, cap, " slcan_frames=", n->slcan.frames);
    at = append(buf, at, cap, " slcan_rejected=", n->slcan.rejected);
    at = append(buf, at, cap, " filtered=", n->filtered);
    at = append(buf, at, cap, " dropped=", n->dropped);
    at = append(buf, at, cap, " state=", (uint32_t)n->board.state);
    return at;
}
