/*
 * can_rx_ring.h - bounded single-producer/single-consumer ring of received CAN frames.
 *
 * THE HAND-OFF POINT TO THE APPLICATION LAYER: the board's main loop drains the bxCAN receive
 * FIFOs into one of these (stm32_can_rx_service); the CAN protocol/application layer (a later
 * issue) consumes frames with can_rx_ring_pop() and owns their meaning. Frames are copied whole;
 * when the ring is full the newest frame is dropped and counted, never half-stored.
 * Producer and consumer both run in thread mode (the main loop), so no locking is needed; the
 * indices are free-running and only the owner side writes each.
 */
#ifndef CAN_RX_RING_H
#define CAN_RX_RING_H

#include <stdint.h>

#define CAN_RX_RING_SIZE 16u /* power of two */
_Static_assert((CAN_RX_RING_SIZE & (CAN_RX_RING_SIZE - 1u)) == 0u, "ring size power of two");

typedef struct {
    uint32_t id;      /* 11-bit standard or 29-bit extended identifier */
    uint8_t ext;      /* 1 = extended identifier */
    uint8_t rtr;      /* 1 = remote frame */
    uint8_t dlc;      /* 0..8 */
    uint8_t fifo;     /* receive FIFO (0 or 1) */
    uint8_t fmi;      /* filter match index (which acceptance filter passed it) */
    uint8_t data[8];
    uint16_t time;    /* bxCAN 16-bit time stamp (valid with TTCM; 0 otherwise) */
} can_frame;

typedef struct {
    can_frame slot[CAN_RX_RING_SIZE];
    volatile uint32_t head;  /* written by the producer only */
    volatile uint32_t tail;  /* written by the consumer only */
    uint32_t dropped;        /* frames lost because the ring was full */
    uint32_t received;       /* frames stored */
} can_rx_ring;

static inline uint32_t can_rx_ring_count(const can_rx_ring *r) { return r->head - r->tail; }

/* Producer side. Returns 1 if stored, 0 if the ring was full (frame dropped and counted). */
static inline int can_rx_ring_push(can_rx_ring *r, const can_frame *f)
{
    if (can_rx_ring_count(r) >= CAN_RX_RING_SIZE) {
        r->dropped++;
        return 0;
    }
    r->slot[r->head & (CAN_RX_RING_SIZE - 1u)] = *f;
    r->head = r->head + 1u;
    r->received++;
    return 1;
}

/* Consumer side (application layer). Returns 1 and copies the oldest frame, 0 if empty. */
static inline int can_rx_ring_pop(can_rx_ring *r, can_frame *out)
{
    if (can_rx_ring_count(r) == 0u) {
        return 0;
    }
    *out = r->slot[r->tail & (CAN_RX_RING_SIZE - 1u)];
    r->tail = r->tail + 1u;
    return 1;
}

#endif /* CAN_RX_RING_H */
