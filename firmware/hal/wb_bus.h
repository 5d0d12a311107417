/*
 * wb_bus.h - the one frame interface every CAN transport implements: SocketCAN (vcan or a real
 * can0, ports/linux), the in-process bus (ports/inproc) and the MCU's bxCAN (ports/stm32).
 * The board application never sees which one it talks to.
 */
#ifndef WB_BUS_H
#define WB_BUS_H

#include "wb_codec.h"

typedef struct wb_bus wb_bus;
struct wb_bus {
    /* Sends f; 0 on success, a negative errno-style value on failure (never blocks forever). */
    int (*send)(wb_bus *bus, const wb_can_frame *f);
    /* Waits up to timeout_us (0: poll, < 0: forever) for a frame; 1 = got one, 0 = timeout,
     * negative = error. */
    int (*recv)(wb_bus *bus, wb_can_frame *f, long timeout_us);
    void *ctx;
};

static inline int wb_bus_send(wb_bus *bus, const wb_can_frame *f) { return bus->send(bus, f); }
static inline int wb_bus_recv(wb_bus *bus, wb_can_frame *f, long timeout_us)
{
    return bus->recv(bus, f, timeout_us);
}

#endif
