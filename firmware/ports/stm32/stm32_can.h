/*
 * stm32_can.h - bxCAN (F4 RM0390 30 / F2 RM0033 24; the same peripheral on both) in classic CAN:
 * initialization and bit timing, 32-bit mask-mode acceptance filters, and draining the two
 * receive FIFOs into a can_rx_ring, and queueing standard data frames in the three transmit
 * mailboxes.
 */
#ifndef STM32_CAN_H
#define STM32_CAN_H

#include <stdint.h>
#include "can_rx_ring.h"
#include "stm32_regs.h"

/* Bit timing in time quanta (values, not register codes): tq = brp / fPCLK1,
 * bit = (1 + ts1 + ts2) tq, sample point = (1 + ts1) / (1 + ts1 + ts2). */
typedef struct {
    uint32_t brp; /* 1..1024 */
    uint32_t ts1; /* 1..16 */
    uint32_t ts2; /* 1..8 */
    uint32_t sjw; /* 1..4, <= ts2 */
} stm32_can_timing;

typedef enum {
    STM32_CAN_OK = 0,
    STM32_CAN_ERR_INIT = -1,  /* did not enter initialization mode (peripheral unclocked?) */
    STM32_CAN_ERR_SYNC = -2   /* did not leave init: no 11 recessive bits seen yet (bus held
                                 dominant or unconnected); the peripheral joins by itself later */
} stm32_can_status;

typedef struct {
    uint32_t fifo_overruns; /* FOVR: a frame arrived while the 3-deep hardware FIFO was full */
    uint32_t serviced;      /* frames taken out of the hardware FIFOs */
} stm32_can_stats;

/* Enters init mode, sets bit timing and options (automatic bus-off recovery, automatic
 * retransmission, FIFOs locked on overrun), and requests normal mode. All filters start
 * deactivated: configure them with stm32_can_filter_std_mask before traffic is accepted. */
stm32_can_status stm32_can_init(stm32_can_t *can, const stm32_can_timing *t, uint32_t polls);

/* Filter bank `bank` (0..13 on CAN1) in 32-bit mask mode accepting standard-ID data frames with
 * (ID & mask) == (id & mask), routed to `fifo` (0/1). */
void stm32_can_filter_std_mask(stm32_can_t *can, uint32_t bank, uint32_t id, uint32_t mask,
                               uint32_t fifo);

/* Moves at most max_frames pending frames (both FIFOs) into the ring. Returns the number moved. */
uint32_t stm32_can_rx_service(stm32_can_t *can, can_rx_ring *ring, stm32_can_stats *stats,
                              uint32_t max_frames);

/* 1 if a transmit mailbox is empty. */
int stm32_can_tx_free(const stm32_can_t *can);

/* Queues a standard-ID data frame in an empty mailbox: 0, or -1 when all three are busy
 * (nothing written). With automatic retransmission the hardware resends on error. */
int stm32_can_tx(stm32_can_t *can, uint32_t id, uint8_t dlc, const uint8_t data[8]);

/* BTR register value for a timing (exposed for the compile-time checks and tests). */
static inline uint32_t stm32_can_btr(const stm32_can_timing *t)
{
    return ((t->brp - 1u) << CAN_BTR_BRP_POS) | ((t->ts1 - 1u) << CAN_BTR_TS1_POS) |
           ((t->ts2 - 1u) << CAN_BTR_TS2_POS) | ((t->sjw - 1u) << CAN_BTR_SJW_POS);
}

#endif /* STM32_CAN_H */
