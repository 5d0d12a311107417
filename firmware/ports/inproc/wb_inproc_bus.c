#include "wb_inproc_bus.h"

#include <stddef.h>

static int accepts(const wb_inproc_ep *e, uint32_t id)
{
    if (e->nfilters == 0u) {
        return 1;
    }
    for (unsigned i = 0; i < e->nfilters; i++) {
        if ((id & e->filter_mask[i]) == (e->filter_id[i] & e->filter_mask[i])) {
            return 1;
        }
    }
    return 0;
}

static int inproc_send(wb_bus *b, const wb_can_frame *f)
{
    wb_inproc_ep *self = (wb_inproc_ep *)b->ctx;
    wb_inproc_bus *bus = self->bus;
    bus->frames++;
    for (unsigned i = 0; i < WB_INPROC_MAX_EP; i++) {
        wb_inproc_ep *e = &bus->ep[i];
        if (!e->used || (e == self && !e->recv_own) || !accepts(e, f->id)) {
            continue;
        }
        if (e->count == WB_INPROC_QLEN) {
            e->dropped++;
            continue;
        }
        e->q[(e->head + e->count) % WB_INPROC_QLEN] = *f;
        e->count++;
    }
    return 0;
}

/* In one process nothing can arrive while we wait, so a timeout is the same as a poll. */
static int inproc_recv(wb_bus *b, wb_can_frame *f, long timeout_us)
{
    (void)timeout_us;
    wb_inproc_ep *e = (wb_inproc_ep *)b->ctx;
    if (e->count == 0u) {
        return 0;
    }
    *f = e->q[e->head];
    e->head = (e->head + 1u) % WB_INPROC_QLEN;
    e->count--;
    return 1;
}

void wb_inproc_init(wb_inproc_bus *bus)
{
    for (unsigned i = 0; i < WB_INPROC_MAX_EP; i++) {
        bus->ep[i].used = 0;
    }
    bus->frames = 0;
}

wb_bus *wb_inproc_open(wb_inproc_bus *bus, int recv_own)
{
    for (unsigned i = 0; i < WB_INPROC_MAX_EP; i++) {
        wb_inproc_ep *e = &bus->ep[i];
        if (!e->used) {
            e->used = 1;
            e->recv_own = (uint8_t)(recv_own != 0);
            e->bus = bus;
            e->head = e->count = 0;
            e->nfilters = 0;
            e->dropped = 0;
            e->iface.send = inproc_send;
            e->iface.recv = inproc_recv;
            e->iface.ctx = e;
            return &e->iface;
        }
    }
    return NULL;
}

int wb_inproc_add_filter(wb_bus *b, uint32_t fid, uint32_t mask)
{
    wb_inproc_ep *e = (wb_inproc_ep *)b->ctx;
    if (e->nfilters >= WB_INPROC_MAX_FILTERS) {
        return -1;
    }
    e->filter_id[e->nfilters] = fid;
    e->filter_mask[e->nfilters] = mask;
    e->nfilters++;
    return 0;
}

uint32_t wb_inproc_dropped(const wb_bus *b) { return ((const wb_inproc_ep *)b->ctx)->dropped; }
