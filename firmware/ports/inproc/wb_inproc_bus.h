/*
 * wb_inproc_bus.h - an in-process CAN bus: endpoints in one process exchange frames through
 * bounded queues, with the broadcast semantics of CAN (a frame goes to every other endpoint
 * whose filter accepts it) and no kernel involved. For fast runs and tests; the frames are the
 * same ones that cross SocketCAN.
 */
#ifndef WB_INPROC_BUS_H
#define WB_INPROC_BUS_H

#include <stdint.h>

#include "wb_bus.h"

#define WB_INPROC_MAX_EP 16
#define WB_INPROC_QLEN 256
#define WB_INPROC_MAX_FILTERS 8

typedef struct wb_inproc_bus wb_inproc_bus;

typedef struct {
    wb_bus iface;        /* what the user holds */
    wb_inproc_bus *bus;
    wb_can_frame q[WB_INPROC_QLEN];
    unsigned head, count;
    uint32_t filter_id[WB_INPROC_MAX_FILTERS], filter_mask[WB_INPROC_MAX_FILTERS];
    unsigned nfilters;   /* 0 = accept everything */
    uint8_t used, recv_own;
    uint32_t dropped;    /* frames lost to a full queue */
} wb_inproc_ep;

struct wb_inproc_bus {
    wb_inproc_ep ep[WB_INPROC_MAX_EP];
    uint64_t frames;     /* frames sent on the bus */
};

void wb_inproc_init(wb_inproc_bus *bus);
/* A new endpoint; NULL when all are taken. recv_own: also receive own frames (like
 * CAN_RAW_RECV_OWN_MSGS). */
wb_bus *wb_inproc_open(wb_inproc_bus *bus, int recv_own);
/* Accept only frames with (id & mask) == (fid & mask); up to WB_INPROC_MAX_FILTERS, ORed. */
int wb_inproc_add_filter(wb_bus *ep, uint32_t fid, uint32_t mask);
uint32_t wb_inproc_dropped(const wb_bus *ep);

#endif
