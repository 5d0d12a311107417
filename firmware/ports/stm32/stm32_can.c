/* stm32_can.c - see stm32_can.h. Sequences: F4 RM0390 30.4 (modes), 30.7.4 (filters),
 * 30.7.5 (reception) / F2 RM0033 24.4, 24.7.4, 24.7.5. */
#include "stm32_can.h"

#include "stm32_wait.h"

stm32_can_status stm32_can_init(stm32_can_t *can, const stm32_can_timing *t, uint32_t polls)
{
    /* Leave sleep (the reset state), request initialization, wait INAK = 1 and SLAK = 0. */
    can->MCR = (can->MCR & ~CAN_MCR_SLEEP) | CAN_MCR_INRQ;
    if (!stm32_wait_flags(&can->MSR, CAN_MSR_INAK | CAN_MSR_SLAK, CAN_MSR_INAK, polls)) {
        return STM32_CAN_ERR_INIT;
    }
    /* ABOM: automatic bus-off recovery; NART = 0: retransmit until acknowledged; RFLM: a full
     * FIFO keeps its 3 oldest frames and the overrun is flagged; TXFP: transmit in request
     * order; DBF: CAN frozen while the core is halted by a debugger. */
    can->MCR = CAN_MCR_INRQ | CAN_MCR_ABOM | CAN_MCR_RFLM | CAN_MCR_TXFP | CAN_MCR_DBF;
    can->IER = 0u; /* polled from the main loop: no CAN interrupts */
    can->BTR = stm32_can_btr(t); /* LBKM = SILM = 0: normal mode on the bus */

    /* Filters: init mode, CAN1 owns banks 0..13 (CAN2SB = 14), all deactivated. */
    can->FMR = CAN_FMR_FINIT | (14u << CAN_FMR_CAN2SB_POS);
    can->FA1R = 0u;
    can->FMR &= ~CAN_FMR_FINIT;

    /* Request normal mode; INAK clears after 11 consecutive recessive bits (bus idle). */
    can->MCR &= ~CAN_MCR_INRQ;
    if (!stm32_wait_flags(&can->MSR, CAN_MSR_INAK, 0u, polls)) {
        return STM32_CAN_ERR_SYNC;
    }
    return STM32_CAN_OK;
}

void stm32_can_filter_std_mask(stm32_can_t *can, uint32_t bank, uint32_t id, uint32_t mask,
                               uint32_t fifo)
{
    if (bank >= 14u) {
        return; /* banks 14..27 belong to CAN2 */
    }
    uint32_t bit = 1u << bank;
    can->FMR |= CAN_FMR_FINIT;
    can->FA1R &= ~bit;  /* a bank is written only while deactivated */
    can->FM1R &= ~bit;  /* identifier mask mode */
    can->FS1R |= bit;   /* single 32-bit scale */
    if (fifo != 0u) {
        can->FFA1R |= bit;
    } else {
        can->FFA1R &= ~bit;
    }
    /* 32-bit layout: STID[10:0] in [31:21], IDE bit 2, RTR bit 1 (F4 30.7.4 / F2 24.7.4,
     * "filter bank scale configuration"). The mask also requires IDE = 0 and RTR = 0:
     * standard data frames only. */
    can->FB[bank].FR1 = (id & 0x7FFu) << CAN_RIR_STID_POS;
    can->FB[bank].FR2 = ((mask & 0x7FFu) << CAN_RIR_STID_POS) | CAN_RIR_IDE | CAN_RIR_RTR;
    can->FA1R |= bit;
    can->FMR &= ~CAN_FMR_FINIT;
}

static void read_mailbox(const stm32_can_rxmb_t *mb, uint32_t fifo, can_frame *f)
{
    uint32_t rir = mb->RIR, rdtr = mb->RDTR, lo = mb->RDLR, hi = mb->RDHR;
    f->ext = (rir & CAN_RIR_IDE) != 0u;
    f->rtr = (rir & CAN_RIR_RTR) != 0u;
    f->id = f->ext ? (rir >> CAN_RIR_EXID_POS) & 0x1FFFFFFFu : (rir >> CAN_RIR_STID_POS) & 0x7FFu;
    uint32_t dlc = rdtr & CAN_RDTR_DLC_MASK;
    f->dlc = (uint8_t)(dlc > 8u ? 8u : dlc); /* DLC 9..15 still carry 8 bytes in classic CAN */
    f->fmi = (uint8_t)((rdtr >> CAN_RDTR_FMI_POS) & 0xFFu);
    f->time = (uint16_t)(rdtr >> CAN_RDTR_TIME_POS);
    f->fifo = (uint8_t)fifo;
    for (uint32_t i = 0; i < 4u; ++i) {
        f->data[i] = (uint8_t)(lo >> (8u * i));
        f->data[4u + i] = (uint8_t)(hi >> (8u * i));
    }
}

uint32_t stm32_can_rx_service(stm32_can_t *can, can_rx_ring *ring, stm32_can_stats *stats,
                              uint32_t max_frames)
{
    uint32_t moved = 0u;
    for (uint32_t fifo = 0u; fifo < 2u; ++fifo) {
        volatile uint32_t *rfr = &can->RFR[fifo];
        if ((*rfr & CAN_RFR_FOVR) != 0u) {
            stats->fifo_overruns++;
            *rfr = CAN_RFR_FOVR; /* rc_w1 */
        }
        /* At most 3 frames are pending per FIFO; the budget bounds the loop anyway. */
        while (moved < max_frames && (*rfr & CAN_RFR_FMP_MASK) != 0u) {
            can_frame f;
            read_mailbox(&can->RX[fifo], fifo, &f);
            *rfr = CAN_RFR_RFOM; /* release the output mailbox */
            (void)can_rx_ring_push(ring, &f);
            stats->serviced++;
            moved++;
        }
    }
    return moved;
}

int stm32_can_tx_free(const stm32_can_t *can)
{
    return ((can->TSR >> CAN_TSR_TME0_POS) & 7u) != 0u;
}

int stm32_can_tx(stm32_can_t *can, uint32_t id, uint8_t dlc, const uint8_t data[8])
{
    uint32_t empty = (can->TSR >> CAN_TSR_TME0_POS) & 7u;
    for (uint32_t mb = 0u; mb < 3u; mb++) {
        if ((empty & (1u << mb)) == 0u) {
            continue;
        }
        stm32_can_txmb_t *m = &can->TX[mb];
        m->TDTR = (uint32_t)(dlc > 8u ? 8u : dlc) & CAN_TDTR_DLC_MASK;
        m->TDLR = (uint32_t)data[0] | ((uint32_t)data[1] << 8) | ((uint32_t)data[2] << 16) |
                  ((uint32_t)data[3] << 24);
        m->TDHR = (uint32_t)data[4] | ((uint32_t)data[5] << 8) | ((uint32_t)data[6] << 16) |
                  ((uint32_t)data[7] << 24);
        /* standard ID, data frame; TXRQ last, in the same write as the identifier */
        m->TIR = ((id & 0x7FFu) << CAN_TIR_STID_POS) | CAN_TIR_TXRQ;
        return 0;
    }
    return -1;
}
