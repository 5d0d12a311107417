/*
 * boot_stm32.c - the bootloader image of both joint boards (STM32F446RE, STM32F205RB): bring-up,
 * the register-level flash driver the core (firmware/boot/wb_boot.c) calls, the CAN loop and the
 * jump into the application. Linked at 0x0800 0000 in sector 0 (boot.ld), budget 8 KiB.
 *
 * UNTESTED ON SILICON (no board here): the flash sequences follow RM0390 3.5-3.6 (F446) and
 * RM0033 2.3.5-2.3.6 (F205), which are the same for what is used here (sector erase, 32-bit
 * programming); the core above them is tested on the host and on vcan.
 *
 * Reset path:
 *  1. Reset_Handler (the board's start-up file) -> main(); interrupts stay off throughout.
 *  2. CPU check; SYSCLK from the 8 MHz crystal directly (HSE, no PLL): the CAN bit rate needs a
 *     crystal (HSI is +-1 % at best, too coarse at 1 Mbit/s), and leaving the PLL off hands the
 *     application the clock tree as its own bring-up expects it (PLL off, reprogrammable).
 *  3. bxCAN at 1 Mbit/s from APB1 = 8 MHz: 8 tq, 1 + 6 + 1, sample point 87.5 % (CiA 301);
 *     filters for this node's FLASH_CMD and FLASH_DATA only.
 *  4. wb_boot_startup(): app valid, or recovered from the staging slot, or none.
 *  5. With a valid app: BOOT_WINDOW_MS for an ENTER, then the jump. Without: the loop forever
 *     (the host's ENTER / ERASE / DATA / VERIFY / COMMIT / BOOT).
 * The jump: CAN peripheral reset, clock back to HSI, SysTick off, VTOR and MSP from the app's
 * vector table, branch to its reset handler.
 */
#include <stddef.h>
#include <stdint.h>

#include "board.h"
#include "board_pins.h"
#include "can_rx_ring.h"
#include "image_header.h"
#include "stm32_can.h"
#include "stm32_core.h"
#include "stm32_fault.h"
#include "stm32_gpio.h"
#include "stm32_regs.h"
#include "stm32_wait.h"
#include "wb_boot.h"
#include "wb_boot_boards.h"
#include "wb_can_gen.h"

#ifndef BOOT_CAN_NODE_ID
#define BOOT_CAN_NODE_ID 1u
#endif
#ifndef BOOT_WINDOW_MS
#define BOOT_WINDOW_MS 500u
#endif
#define BOOT_POLLS 1000000u   /* bound of every wait on a hardware flag (at 8 MHz: > 100 ms) */
/* A sector erase takes up to 2 s (16 KiB) / 4 s (128 KiB) at x32 (DS10693 / DS6329 flash
 * characteristics); one poll is a few cycles at 8 MHz. */
#define BOOT_ERASE_POLLS 40000000u

#if defined(BOARD_HAS_FPU) && BOARD_HAS_FPU
#define BOOT_BACKEND FW_BACKEND_ID_FLOAT
#else
#define BOOT_BACKEND FW_BACKEND_ID_FIXED
#endif

int main(void);

/* ---- flash driver (RM0390 3.5 / RM0033 2.3.5) -------------------------------------------- */

#define FLASH_KEY1 0x45670123u
#define FLASH_KEY2 0xCDEF89ABu
#define FLASH_CR_PG (1u << 0)
#define FLASH_CR_SER (1u << 1)
#define FLASH_CR_SNB_POS 3u
#define FLASH_CR_PSIZE_X32 (2u << 8) /* 2.7-3.6 V: 32-bit parallelism */
#define FLASH_CR_STRT (1u << 16)
#define FLASH_CR_LOCK (1u << 31)
#define FLASH_SR_BSY (1u << 16)
/* EOP | OPERR | WRPERR | PGAERR | PGPERR | PGSERR: cleared by writing 1 */
#define FLASH_SR_ERRORS 0xF2u
#define FLASH_SR_CLEAR (FLASH_SR_ERRORS | 1u)

static const uint32_t k_sector_size[5] = {0x4000u, 0x4000u, 0x4000u, 0x4000u, 0x10000u};

static int flash_unlock(void)
{
    if ((STM32_FLASHIF->CR & FLASH_CR_LOCK) != 0u) {
        STM32_FLASHIF->KEYR = FLASH_KEY1;
        STM32_FLASHIF->KEYR = FLASH_KEY2;
    }
    return (STM32_FLASHIF->CR & FLASH_CR_LOCK) != 0u ? -1 : 0;
}

static void flash_lock(void) { STM32_FLASHIF->CR = FLASH_CR_LOCK; }

/* Waits for the end of an operation; 0 when it ended without an error flag. */
static int flash_wait(uint32_t polls)
{
    if (!stm32_wait_flags(&STM32_FLASHIF->SR, FLASH_SR_BSY, 0u, polls)) {
        return -1;
    }
    uint32_t sr = STM32_FLASHIF->SR;
    STM32_FLASHIF->SR = FLASH_SR_CLEAR;
    return (sr & FLASH_SR_ERRORS) != 0u ? -1 : 0;
}

int wb_boot_port_erase(void *ctx, uint32_t addr, uint32_t len)
{
    (void)ctx;
    /* Only the app slot (sectors 1-2) and the staging slot (sector 4): never sector 0, the
     * bootloader itself, whatever the caller asks. */
    if (addr < WB_BOOT_APP_ADDR || len == 0u || flash_unlock() != 0) {
        return -1;
    }
    STM32_FLASHIF->SR = FLASH_SR_CLEAR;
    int rc = 0;
    uint32_t start = WB_BOOT_FLASH_BASE;
    for (uint32_t s = 0u; s < 5u && rc == 0; s++) {
        if (start < addr + len && addr < start + k_sector_size[s]) {
            STM32_FLASHIF->CR = FLASH_CR_SER | (s << FLASH_CR_SNB_POS) | FLASH_CR_PSIZE_X32;
            STM32_FLASHIF->CR |= FLASH_CR_STRT;
            rc = flash_wait(BOOT_ERASE_POLLS);
        }
        start += k_sector_size[s];
    }
    flash_lock();
    return rc;
}

int wb_boot_port_program(void *ctx, uint32_t addr, const uint8_t *data, uint32_t len)
{
    (void)ctx;
    if (addr < WB_BOOT_APP_ADDR || (addr & 3u) != 0u || (len & 3u) != 0u ||
        addr + len > WB_BOOT_STAGE_ADDR + WB_BOOT_STAGE_SIZE || flash_unlock() != 0) {
        return -1;
    }
    STM32_FLASHIF->SR = FLASH_SR_CLEAR;
    int rc = 0;
    STM32_FLASHIF->CR = FLASH_CR_PG | FLASH_CR_PSIZE_X32;
    for (uint32_t i = 0u; i < len && rc == 0; i += 4u) {
        uint32_t w = (uint32_t)data[i] | ((uint32_t)data[i + 1u] << 8) |
                     ((uint32_t)data[i + 2u] << 16) | ((uint32_t)data[i + 3u] << 24);
        *(volatile uint32_t *)(uintptr_t)(addr + i) = w;
        rc = flash_wait(BOOT_POLLS);
    }
    STM32_FLASHIF->CR = 0u;
    flash_lock();
    return rc;
}

int wb_boot_port_read(void *ctx, uint32_t addr, uint8_t *data, uint32_t len)
{
    (void)ctx;
    if (addr < WB_BOOT_FLASH_BASE || addr + len > WB_BOOT_STAGE_ADDR + WB_BOOT_STAGE_SIZE) {
        return -1;
    }
    const volatile uint8_t *p = (const volatile uint8_t *)(uintptr_t)addr;
    for (uint32_t i = 0u; i < len; i++) {
        data[i] = p[i];
    }
    return 0;
}

/* memcmp for the core (the images link no C library; stm32_libc.c has memcpy and memset). */
int memcmp(const void *a, const void *b, size_t n);
int memcmp(const void *a, const void *b, size_t n)
{
    const uint8_t *x = a, *y = b;
    for (size_t i = 0u; i < n; i++) {
        if (x[i] != y[i]) {
            return x[i] < y[i] ? -1 : 1;
        }
    }
    return 0;
}

/* The bootloader drives no actuator: its pins stay inputs (the drive enable has its external
 * pull-down). Nothing to do, but the fault path of ports/stm32 calls it. */
void stm32_fault_safe_outputs(void) {}

/* ---- clock, time, CAN ------------------------------------------------------------------- */

#define RCC_CFGR_SW_HSE (1u << 0)
#define RCC_CFGR_SWS_HSE (1u << 2)
#define RCC_APB1RSTR_CAN1RST (1u << 25)
/* SysTick (PM0214 4.5): 1 ms ticks from the 8 MHz core clock, polled through COUNTFLAG. */
#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define SYST_CSR_ENABLE (1u << 0)
#define SYST_CSR_CLKSOURCE (1u << 2)
#define SYST_CSR_COUNTFLAG (1u << 16)

static int clock_hse(void)
{
    STM32_RCC->CR |= RCC_CR_HSEON;
    if (!stm32_wait_flags(&STM32_RCC->CR, RCC_CR_HSERDY, RCC_CR_HSERDY, BOOT_POLLS)) {
        return -1;
    }
    /* AHB, APB1, APB2 /1: 8 MHz everywhere (APB1 max 45 / 30 MHz); 0 wait states at 8 MHz. */
    STM32_RCC->CFGR = RCC_CFGR_SW_HSE;
    return stm32_wait_flags(&STM32_RCC->CFGR, RCC_CFGR_SWS_MASK, RCC_CFGR_SWS_HSE, BOOT_POLLS)
               ? 0
               : -1;
}

static void send_ack(const wb_can_frame *a)
{
    /* three mailboxes, one frame in flight per received frame: a free one within the bound */
    for (uint32_t i = 0u; i < BOOT_POLLS && !stm32_can_tx_free(STM32_CAN1); i++) {
    }
    (void)stm32_can_tx(STM32_CAN1, a->id, a->dlc, a->data);
}

__attribute__((noreturn)) static void jump_to_app(void)
{
    /* let the last ack leave: all three mailboxes empty again (TME0..2 in TSR [28:26]) */
    (void)stm32_wait_flags(&STM32_CAN1->TSR, 7u << CAN_TSR_TME0_POS, 7u << CAN_TSR_TME0_POS,
                           BOOT_POLLS);
    STM32_RCC->APB1RSTR |= RCC_APB1RSTR_CAN1RST; /* the application initializes it again */
    STM32_RCC->APB1RSTR &= ~RCC_APB1RSTR_CAN1RST;
    SYST_CSR = 0u;
    STM32_RCC->CFGR = 0u; /* back to HSI, the reset state its clock bring-up starts from */
    (void)stm32_wait_flags(&STM32_RCC->CFGR, RCC_CFGR_SWS_MASK, 0u, BOOT_POLLS);
    const volatile uint32_t *vt = (const volatile uint32_t *)(uintptr_t)WB_BOOT_APP_ADDR;
    STM32_SCB->VTOR = WB_BOOT_APP_ADDR;
    stm32_dsb();
    stm32_isb();
    uint32_t sp = vt[0], pc = vt[1];
    __asm__ volatile("msr msp, %0\n bx %1" : : "r"(sp), "r"(pc) : "memory");
    for (;;) {
    }
}

static can_rx_ring s_rx;
static stm32_can_stats s_can_stats;
static wb_boot s_boot;

int main(void)
{
    if (SCB_CPUID_PARTNO(STM32_SCB->CPUID) != BOARD_CPU_PARTNO || clock_hse() != 0) {
        /* wrong part or no crystal: no CAN possible; the application's own checks decide */
        jump_to_app();
    }
    STM32_RCC->AHB1ENR |= RCC_AHB1ENR_GPIOBEN;
    STM32_RCC->APB1ENR |= RCC_APB1ENR_CAN1EN;
    /* the application's CAN pins (board_pins.h); RX pulled up = recessive when unconnected */
    stm32_gpio_af(BOARD_CAN_PORT, BOARD_CAN_RX_PIN, BOARD_CAN_AF, STM32_PULL_UP,
                  STM32_SPEED_MEDIUM);
    stm32_gpio_af(BOARD_CAN_PORT, BOARD_CAN_TX_PIN, BOARD_CAN_AF, STM32_PULL_NONE,
                  STM32_SPEED_MEDIUM);
    static const stm32_can_timing timing = {.brp = 1u, .ts1 = 6u, .ts2 = 1u, .sjw = 1u};
    (void)stm32_can_init(STM32_CAN1, &timing, BOOT_POLLS); /* SYNC: joins when the bus idles */
    stm32_can_filter_std_mask(STM32_CAN1, 0u, WB_FLASH_CMD_ID_BASE + BOOT_CAN_NODE_ID, 0x7FFu, 0u);
    stm32_can_filter_std_mask(STM32_CAN1, 1u, WB_FLASH_DATA_ID_BASE + BOOT_CAN_NODE_ID, 0x7FFu,
                              0u);

    static const wb_boot_config cfg = {
        .app_addr = WB_BOOT_APP_ADDR, .app_size = WB_BOOT_APP_SIZE,
        .stage_addr = WB_BOOT_STAGE_ADDR, .stage_size = WB_BOOT_STAGE_SIZE,
        .target_devid = BOARD_DEVID, .cpu_partno = BOARD_CPU_PARTNO, .backend = BOOT_BACKEND,
        .node = BOOT_CAN_NODE_ID, .board = BOARD_NAME};
    static const wb_boot_flash flash = {0, 0, 0, 0}; /* bound statically (WB_BOOT_STATIC_FLASH) */
    wb_boot_init(&s_boot, &cfg, &flash);
    wb_boot_start start = wb_boot_startup(&s_boot);

    SYST_RVR = 8000u - 1u;
    SYST_CVR = 0u;
    SYST_CSR = SYST_CSR_ENABLE | SYST_CSR_CLKSOURCE;
    uint32_t ms = 0u;
    for (;;) { /* the bootloader's loop: runs until the jump */
        if ((SYST_CSR & SYST_CSR_COUNTFLAG) != 0u && ms < BOOT_WINDOW_MS) {
            ms++;
        }
        if (start != WB_BOOT_START_STAY && !wb_boot_in_session(&s_boot) && ms >= BOOT_WINDOW_MS) {
            jump_to_app();
        }
        /* The 3-deep hardware FIFO is emptied into the 16-frame ring before every frame is
         * handled: the tool sends up to 8 blocks ahead (tools/flash --window), back to back. */
        (void)stm32_can_rx_service(STM32_CAN1, &s_rx, &s_can_stats, 6u);
        can_frame rf;
        if (!can_rx_ring_pop(&s_rx, &rf)) {
            continue;
        }
        wb_can_frame f = {rf.id, rf.dlc, {0}};
        for (uint32_t k = 0u; k < 8u; k++) {
            f.data[k] = rf.data[k];
        }
        wb_can_frame ack;
        if (!rf.ext && !rf.rtr && wb_boot_handle(&s_boot, &f, &ack)) {
            send_ack(&ack);
        }
        if (wb_boot_boot_requested(&s_boot)) {
            jump_to_app();
        }
    }
}
