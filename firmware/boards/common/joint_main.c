/*
 * joint_main.c - the flashable joint image: bring-up, boot self check, the control-loop
 * interrupt and the main loop. Shared by every board (board specifics come from board.h and
 * board_config.h); the control law itself is the core (firmware/core/ajc_joint.h).
 *
 * Boot order (every step either succeeds or leaves the board in the safe fault loop with the
 * drive disabled, before any actuator output exists):
 *   1. outputs to their safe state first (DRV_EN low, PWM pin low);
 *   2. CPU check (CPUID part number of this build);
 *   3. clocks: HSE 8 MHz -> PLL -> SYSCLK (stm32_clock_init);
 *   4. image self check: header, length and CRC-32 of the payload (image_check);
 *   5. peripherals: link encoder SPI, motor encoder timer, torque PWM (0 % = off), bxCAN and its
 *      acceptance filters;
 *   6. control core: parameters, motor encoder offset from the first link reading;
 *   7. independent watchdog, then the control timer interrupt.
 * Run time:
 *   - TIM7 update interrupt at JOINT_CONTROL_HZ: read both encoders, one control tick of the
 *     board application (wb_board_step: state machine, watchdog, the control core), PWM out;
 *   - main loop: move received CAN frames into g_can_rx, hand each to the application
 *     (wb_board_rx: checked whole, then applied or rejected and counted), send its telemetry and
 *     heartbeats through the transmit mailboxes, and feed the watchdog only if the control
 *     interrupt ran since the last feed (liveness-gated: a stuck control loop, or a stuck main
 *     loop, ends in a reset).
 * The application state is shared by the interrupt and the main loop: every main-loop access
 * runs with interrupts masked (PRIMASK) for its bounded few microseconds, well under one control
 * period, so a control tick never sees a half-applied setpoint (the frame is decoded and checked
 * whole before anything is written, in wb_board_rx).
 */
#include <stdint.h>

#include "ajc_joint.h"
#include "wb_board.h"
#include "board.h"
#include "board_config.h"
#include "can_rx_ring.h"
#include "image_check.h"
#include "image_header.h"
#include "stm32_abs_encoder.h"
#include "stm32_can.h"
#include "stm32_core.h"
#include "stm32_fault.h"
#include "stm32_gpio.h"
#include "stm32_iwdg.h"
#include "stm32_rcc.h"
#include "stm32_regs.h"
#include "stm32_spi.h"
#include "stm32_stack.h"
#include "stm32_tim.h"
#include "wb_can_gen.h"

/* Hardware assignment (pins in board.h). */
#define JOINT_TIM_CTRL STM32_TIM7
#define JOINT_TIM_ENC STM32_TIM2
#define JOINT_TIM_PWM STM32_TIM4
#define JOINT_IRQ_CTRL STM32_IRQ_TIM7
#define JOINT_IRQ_PRIO_CTRL 1u /* the only enabled interrupt; faults/NMI preempt it */

/* Motor encoder: 4096-line quadrature (x4 = 2^14 counts per motor revolution) behind the
 * 100:1 drive, counted at the joint output as the core expects. */
#define JOINT_MOTOR_COUNTS_PER_REV (16384 * 100)
/* Link encoder zero (counts at q = 0). Per-joint calibration belongs to the application layer's
 * configuration; 0 until then. */
#define JOINT_LINK_OFFSET 0

/* Everything the board knows at run time, in one place a debugger (and later the application
 * layer) can read. */
typedef struct {
    volatile uint32_t ticks;        /* control interrupts run */
    volatile uint32_t overruns;     /* the next period started before the step finished */
    volatile uint32_t enc_errors;   /* failed link encoder reads */
    volatile uint32_t enc_warnings; /* reads with the encoder's warning bit */
    volatile uint32_t enc_miss_run; /* consecutive failed reads */
    volatile uint32_t fault;        /* stm32_fault_reason latched at run time, 0 = running */
    volatile int32_t link_counts, motor_counts;
    volatile uint32_t pwm_ccr;
    volatile uint32_t wdg_feeds;
    volatile uint32_t can_init;     /* stm32_can_status of the bring-up (negated) */
    volatile uint32_t stack_free;   /* untouched bytes of the stack region, from the paint */
    image_check_result image;
} joint_board_status;

joint_board_status g_status;
can_rx_ring g_can_rx;        /* filled by the main loop; drained by the application layer */
stm32_can_stats g_can_stats;

static wb_board s_board; /* the board application: state machine, watchdog, control core */

static const abs_encoder k_link_encoder = {
    .spi = STM32_SPI1,
    .cs_port = BOARD_SPI_CS_PORT,
    .cs_pin = BOARD_SPI_CS_PIN,
    .polls = JOINT_SPI_POLLS,
};

/* Linker-script symbols: the image as linked. */
extern const uint8_t __image_start[];
extern const uint8_t __image_end[];

int main(void);
void TIM7_IRQHandler(void);

/* ---- Outputs ---------------------------------------------------------------------------- */

void stm32_fault_safe_outputs(void)
{
    /* Only touch what is clocked: before outputs_safe_early() the pins are still inputs in
     * their reset state and the external pull-down holds DRV_EN low. */
    if ((STM32_RCC->AHB1ENR & BOARD_DRV_EN_CLK) != 0u) {
        stm32_gpio_write(BOARD_DRV_EN_PORT, BOARD_DRV_EN_PIN, 0u);
    }
    if ((STM32_RCC->APB1ENR & RCC_APB1ENR_TIM4EN) != 0u) {
        JOINT_TIM_PWM->CCR1 = JOINT_PWM_OFF; /* 0 % duty: the line is held low */
    }
}

__attribute__((noreturn)) static void safe_fault_loop(stm32_fault_reason reason, uint32_t detail)
{
    stm32_irq_disable_all();
    stm32_fault_safe_outputs();
    stm32_fault_note(reason, detail);
    g_status.fault = (uint32_t)reason;
    /* Deliberately endless: the board stays here, drive disabled, until reset or power cycle.
     * The watchdog is not fed: if it already runs it resets the board, which then stops here
     * again at the same check. */
    for (;;) {
        stm32_fault_safe_outputs();
    }
}

/* Torque [Nm] -> CCR of the reference PWM: duty 50 % +- 40 % for +- full (see board_config.h). */
static uint32_t torque_to_ccr(ajc_real tau, ajc_real full)
{
    ajc_real r = ajc_div(ajc_clamp(tau, ajc_neg(full), full), full); /* -1 .. 1 */
#if defined(AJC_BACKEND_FIXED)
    int32_t off = (int32_t)(((int64_t)r * (int64_t)JOINT_PWM_SPAN + (1 << 15)) >> 16);
#else
    float x = r * (float)JOINT_PWM_SPAN; /* |x| <= span, or NaN if tau was NaN */
    int32_t off = 0;                      /* NaN: zero torque */
    if (x >= 0.0f) {
        off = (int32_t)(x + 0.5f);
    }
    /* not "else": a NaN fails both comparisons and keeps off = 0 (cppcheck assumes no NaN) */
    // cppcheck-suppress multiCondition
    else if (x < 0.0f) {
        off = (int32_t)(x - 0.5f);
    }
#endif
    if (off > (int32_t)JOINT_PWM_SPAN) {
        off = (int32_t)JOINT_PWM_SPAN;
    } else if (off < -(int32_t)JOINT_PWM_SPAN) {
        off = -(int32_t)JOINT_PWM_SPAN;
    }
    return (uint32_t)((int32_t)JOINT_PWM_MID + off);
}

/* Raw 18-bit link reading -> counts continuous around the link zero (the joint never turns
 * half a revolution away from it), so q has no jump at the encoder's wrap. */
static int32_t link_unwrap(uint32_t raw)
{
    uint32_t d = (raw - (uint32_t)JOINT_LINK_OFFSET) & (ABS_ENC_COUNTS - 1u);
    int32_t s = (int32_t)d;
    if (d >= ABS_ENC_COUNTS / 2u) {
        s -= (int32_t)ABS_ENC_COUNTS;
    }
    return JOINT_LINK_OFFSET + s;
}

/* ---- Control loop interrupt --------------------------------------------------------------- */

void TIM7_IRQHandler(void)
{
    if (!stm32_tim_ack_update(JOINT_TIM_CTRL)) {
        return;
    }
    int32_t motor = stm32_tim_count(JOINT_TIM_ENC);
    uint32_t raw = 0u;
    abs_enc_status es = abs_encoder_read(&k_link_encoder, &raw);

    if (es < 0) {
        g_status.enc_errors++;
        g_status.enc_miss_run++;
        if (g_status.enc_miss_run >= JOINT_ENC_MAX_MISSES && g_status.fault == 0u) {
            stm32_fault_safe_outputs();
            stm32_fault_note(FAULT_ENCODER, (uint32_t)(-(int32_t)es));
            g_status.fault = FAULT_ENCODER;
        }
        /* Below the limit the previous output is held for this period. */
    } else {
        if (es == ABS_ENC_WARN) {
            g_status.enc_warnings++;
        }
        g_status.enc_miss_run = 0u;
        int32_t link = link_unwrap(raw);
        g_status.link_counts = link;
        g_status.motor_counts = motor;
        if (g_status.fault == 0u) {
            ajc_real tau = wb_board_step(&s_board, motor, link);
            uint32_t ccr = torque_to_ccr(tau, s_board.cfg.joint.tau_max);
            stm32_tim_pwm_set(JOINT_TIM_PWM, ccr);
            g_status.pwm_ccr = ccr;
            stm32_gpio_write(BOARD_DRV_EN_PORT, BOARD_DRV_EN_PIN, 1u);
        }
    }
    if (g_status.fault != 0u) {
        stm32_fault_safe_outputs();
    }
    g_status.ticks++;
    if (stm32_tim_update_pending(JOINT_TIM_CTRL)) {
        g_status.overruns++;
    }
}

/* ---- Bring-up ----------------------------------------------------------------------------- */

static void outputs_safe_early(void)
{
    stm32_rcc_enable(&STM32_RCC->AHB1ENR, RCC_AHB1ENR_GPIOAEN | RCC_AHB1ENR_GPIOBEN);
    stm32_gpio_output(BOARD_DRV_EN_PORT, BOARD_DRV_EN_PIN, 0u, STM32_SPEED_LOW);
    stm32_gpio_output(BOARD_PWM_PORT, BOARD_PWM_PIN, 0u, STM32_SPEED_LOW);
}

static void peripherals_init(void)
{
    stm32_rcc_t *rcc = STM32_RCC;
    stm32_rcc_enable(&rcc->APB1ENR, RCC_APB1ENR_TIM2EN | RCC_APB1ENR_TIM4EN |
                                        RCC_APB1ENR_TIM7EN | RCC_APB1ENR_CAN1EN);
    stm32_rcc_enable(&rcc->APB2ENR, RCC_APB2ENR_SPI1EN);

    /* Link encoder: CS idle high, SCK/MISO on SPI1 (mode 1: CPOL 0, CPHA 1). MISO pulled up so
     * an absent encoder reads as all ones (rejected). */
    stm32_gpio_output(BOARD_SPI_CS_PORT, BOARD_SPI_CS_PIN, 1u, STM32_SPEED_MEDIUM);
    stm32_gpio_af(BOARD_SPI_PORT, BOARD_SPI_SCK_PIN, BOARD_SPI_AF, STM32_PULL_NONE,
                  STM32_SPEED_FAST);
    stm32_gpio_af(BOARD_SPI_PORT, BOARD_SPI_MISO_PIN, BOARD_SPI_AF, STM32_PULL_UP,
                  STM32_SPEED_FAST);
    stm32_spi_master_init(STM32_SPI1, BOARD_SPI_BR, 1u);

    /* Motor encoder: TIM2 CH1/CH2 in encoder mode, inputs pulled up (open-collector encoders),
     * filter code 3 (fCK_INT, N = 8 samples). */
    stm32_gpio_af(BOARD_ENC_PORT, BOARD_ENC_A_PIN, BOARD_ENC_AF, STM32_PULL_UP, STM32_SPEED_LOW);
    stm32_gpio_af(BOARD_ENC_PORT, BOARD_ENC_B_PIN, BOARD_ENC_AF, STM32_PULL_UP, STM32_SPEED_LOW);
    stm32_tim_encoder_init(JOINT_TIM_ENC, 3u);

    /* Torque PWM: TIM4 CH1, started at 0 % (no valid command) before the pin is handed over. */
    stm32_tim_pwm_init(JOINT_TIM_PWM, 1u, JOINT_PWM_ARR, JOINT_PWM_OFF);
    stm32_gpio_af(BOARD_PWM_PORT, BOARD_PWM_PIN, BOARD_PWM_AF, STM32_PULL_NONE,
                  STM32_SPEED_MEDIUM);

    /* CAN1: RX pulled up (recessive) so an unconnected transceiver does not hold init. */
    stm32_gpio_af(BOARD_CAN_PORT, BOARD_CAN_RX_PIN, BOARD_CAN_AF, STM32_PULL_UP,
                  STM32_SPEED_FAST);
    stm32_gpio_af(BOARD_CAN_PORT, BOARD_CAN_TX_PIN, BOARD_CAN_AF, STM32_PULL_NONE,
                  STM32_SPEED_FAST);
    static const stm32_can_timing timing = {
        .brp = JOINT_CAN_BRP, .ts1 = JOINT_CAN_TS1, .ts2 = JOINT_CAN_TS2, .sjw = JOINT_CAN_SJW};
    stm32_can_status cs = stm32_can_init(STM32_CAN1, &timing, JOINT_CAN_POLLS);
    if (cs == STM32_CAN_ERR_INIT) {
        safe_fault_loop(FAULT_PERIPHERAL, 1u); /* bxCAN not responding */
    }
    g_status.can_init = (uint32_t)(-(int32_t)cs); /* ERR_SYNC: joins the bus when it idles */
}

/* One exact-ID filter bank per frame this node accepts (wb_board_rx_ids: broadcast and node
 * mode, the arm's alpha, the node's setpoint); mode frames to FIFO 1, the rest to FIFO 0. */
static void can_filters_init(const wb_board_config *cfg)
{
    uint32_t ids[4];
    unsigned n = wb_board_rx_ids(cfg, ids, 4u);
    for (unsigned i = 0; i < n; i++) {
        stm32_can_filter_std_mask(STM32_CAN1, i, ids[i], 0x7FFu, i < 2u ? 1u : 0u);
    }
}

/* The motor encoder is incremental: at power-up the spring is taken as unloaded (th_m = q), so
 * the motor offset is set from the first valid link reading. */
static void core_init(void)
{
    wb_board_config cfg;
    wb_board_default_config(&cfg, (uint8_t)JOINT_CAN_NODE_ID);
    cfg.joint.link_counts_per_rev = (int32_t)ABS_ENC_COUNTS;
    cfg.joint.motor_counts_per_rev = JOINT_MOTOR_COUNTS_PER_REV;
    cfg.joint.link_offset = JOINT_LINK_OFFSET;
    cfg.period_ns = JOINT_CONTROL_PERIOD_NS;
    cfg.watchdog_ticks = JOINT_CONTROL_HZ / 10u;   /* 100 ms */
    cfg.telemetry_div = (uint16_t)(JOINT_CONTROL_HZ / 200u); /* 200 Hz */
    cfg.heartbeat_div = (uint16_t)(JOINT_CONTROL_HZ / 10u);  /* 10 Hz */

    uint32_t raw = 0u;
    abs_enc_status es = ABS_ENC_TIMEOUT;
    for (uint32_t attempt = 0u; attempt < 10u && es < 0; ++attempt) {
        es = abs_encoder_read(&k_link_encoder, &raw);
    }
    if (es < 0) {
        safe_fault_loop(FAULT_ENCODER, (uint32_t)(-(int32_t)es));
    }
    int32_t link = link_unwrap(raw);
    int32_t motor = stm32_tim_count(JOINT_TIM_ENC);
    int64_t motor_equiv =
        ((int64_t)(link - cfg.joint.link_offset) * cfg.joint.motor_counts_per_rev) /
        cfg.joint.link_counts_per_rev;
    cfg.joint.motor_offset = motor - (int32_t)motor_equiv;

    wb_board_init(&s_board, &cfg);
    if (!s_board.config_ok) {
        safe_fault_loop(FAULT_CORE_PARAMS, s_board.faults);
    }
    can_filters_init(&cfg);
}

/* Received frames to the application, its frames to the mailboxes (interrupts masked while the
 * shared state is touched; each call is bounded). */
static void can_service(void)
{
    can_frame rf;
    for (uint32_t i = 0u; i < CAN_RX_RING_SIZE && can_rx_ring_pop(&g_can_rx, &rf); i++) {
        if (rf.ext || rf.rtr) {
            continue; /* the protocol is CAN 2.0A data frames only */
        }
        wb_can_frame f = {rf.id, rf.dlc, {0}};
        for (uint32_t k = 0u; k < 8u; k++) {
            f.data[k] = rf.data[k];
        }
        stm32_irq_disable_all();
        wb_reject r = wb_board_rx(&s_board, &f);
        stm32_irq_enable_all();
        /* An accepted REBOOT (to this node or broadcast) resets the MCU, so that the bootloader
         * runs and opens its ENTER window: how a flashing tool reaches it over CAN
         * (boards/README.md, "Flashing over CAN"). The outputs go off with the reset. */
        if (r == WB_OK && f.dlc >= 1u && f.data[0] == (uint8_t)WB_CMD_REBOOT &&
            (f.id == WB_MODE_ID_BASE || f.id == WB_MODE_ID_BASE + JOINT_CAN_NODE_ID)) {
            stm32_fault_safe_outputs();
            stm32_system_reset();
        }
    }
    for (uint32_t i = 0u; i < 3u && stm32_can_tx_free(STM32_CAN1); i++) {
        wb_can_frame t;
        stm32_irq_disable_all();
        int have = wb_board_pop_tx(&s_board, &t);
        stm32_irq_enable_all();
        if (!have || stm32_can_tx(STM32_CAN1, t.id, t.dlc, t.data) != 0) {
            break;
        }
    }
}

int main(void)
{
    outputs_safe_early();

    uint32_t partno = SCB_CPUID_PARTNO(STM32_SCB->CPUID);
    if (partno != BOARD_CPU_PARTNO) {
        safe_fault_loop(FAULT_CPU, partno);
    }
    /* Trap integer division by zero instead of silently returning 0 (PM0214 4.4.7). */
    STM32_SCB->CCR |= SCB_CCR_DIV_0_TRP;

    static const stm32_clock_config clocks = {
        .pllm = BOARD_PLLM, .plln = BOARD_PLLN, .pllp = BOARD_PLLP, .pllq = BOARD_PLLQ,
        .pllr = BOARD_PLLR, .ppre1 = BOARD_PPRE1, .ppre2 = BOARD_PPRE2,
        .flash_latency = BOARD_FLASH_LATENCY, .overdrive = BOARD_OVERDRIVE};
    stm32_clock_status clk = stm32_clock_init(&clocks);
    if (clk != STM32_CLOCK_OK) {
        safe_fault_loop(FAULT_CLOCK, (uint32_t)clk);
    }

    image_check_status img =
        image_check(__image_start, (uint32_t)((uintptr_t)__image_end - (uintptr_t)__image_start),
                    BOARD_FLASH_SIZE, partno, &g_status.image);
    if (img != IMAGE_CHECK_OK) {
        safe_fault_loop(FAULT_IMAGE, (uint32_t)img);
    }

    peripherals_init();
    core_init();

    if (stm32_iwdg_start(JOINT_IWDG_PR, JOINT_IWDG_RELOAD, JOINT_IWDG_POLLS) != 0) {
        safe_fault_loop(FAULT_PERIPHERAL, 2u); /* watchdog not configurable */
    }
    STM32_DBGMCU->APB1_FZ |= DBGMCU_APB1_FZ_TIM7; /* control loop stops with the debugger */

    stm32_tim_periodic_init(JOINT_TIM_CTRL, JOINT_CTRL_PSC, JOINT_CTRL_ARR);
    stm32_nvic_set_priority(JOINT_IRQ_CTRL, JOINT_IRQ_PRIO_CTRL);
    stm32_nvic_enable(JOINT_IRQ_CTRL);
    stm32_irq_enable_all();
    stm32_tim_start(JOINT_TIM_CTRL);

    uint32_t fed_at = g_status.ticks;
    uint32_t loops = 0u;
    for (;;) { /* the main loop: runs until reset */
        (void)stm32_can_rx_service(STM32_CAN1, &g_can_rx, &g_can_stats, 6u);
        can_service();

        uint32_t now = g_status.ticks;
        if (now != fed_at) { /* the control interrupt ran since the last feed */
            stm32_iwdg_feed();
            fed_at = now;
            g_status.wdg_feeds++;
        }
        if ((++loops & 0xFFFFu) == 0u) {
            g_status.stack_free = stm32_stack_unused_bytes();
        }
    }
}
