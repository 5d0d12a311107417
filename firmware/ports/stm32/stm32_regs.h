/*
 * stm32_regs.h - hand-written register definitions for the STM32F2/F4 peripherals the joint
 * images use, and the Cortex-M core registers they touch. No vendor HAL/CMSIS: every address and
 * bit below is taken from the reference manuals and only what the drivers use is defined.
 *
 *   RM0390  STM32F446xx reference manual (Rev 6)
 *   RM0033  STM32F205/207/215/217 reference manual (Rev 9)
 *   PM0214  STM32 Cortex-M4 programming manual;  PM0056  STM32 Cortex-M3 programming manual
 *
 * The F205 and the F446 share these blocks register for register (same base addresses, same
 * offsets): RCC core registers, FLASH_ACR, GPIO, TIM2..7, SPI1, bxCAN, IWDG, DBGMCU. The few
 * differences (PLLR field, 4-bit LATENCY, PWR VOS/over-drive on the F446 only) are marked.
 * Section numbers are given as "F4 x.y / F2 a.b".
 */
#ifndef STM32_REGS_H
#define STM32_REGS_H

#include <stddef.h>
#include <stdint.h>

#define STM32_REG volatile uint32_t

/* ---- Memory map (F4 2.2.2 / F2 2.3, "register boundary addresses"): flash 0x0800 0000, SRAM
 *      0x2000 0000, APB1 0x4000 0000, APB2 0x4001 0000, AHB1 0x4002 0000 (in the linker scripts
 *      and the peripheral base addresses below). */

/* ---- RCC: reset and clock control (F4 6.3 / F2 5.3), base 0x4002 3800 ------------------- */
typedef struct {
    STM32_REG CR;         /* 0x00 clock control */
    STM32_REG PLLCFGR;    /* 0x04 PLL configuration */
    STM32_REG CFGR;       /* 0x08 clock configuration */
    STM32_REG CIR;        /* 0x0C clock interrupt */
    STM32_REG AHB1RSTR;   /* 0x10 */
    STM32_REG AHB2RSTR;   /* 0x14 */
    STM32_REG AHB3RSTR;   /* 0x18 */
    uint32_t reserved0;   /* 0x1C */
    STM32_REG APB1RSTR;   /* 0x20 */
    STM32_REG APB2RSTR;   /* 0x24 */
    uint32_t reserved1[2];/* 0x28 */
    STM32_REG AHB1ENR;    /* 0x30 AHB1 peripheral clock enable */
    STM32_REG AHB2ENR;    /* 0x34 */
    STM32_REG AHB3ENR;    /* 0x38 */
    uint32_t reserved2;   /* 0x3C */
    STM32_REG APB1ENR;    /* 0x40 APB1 peripheral clock enable */
    STM32_REG APB2ENR;    /* 0x44 APB2 peripheral clock enable */
    uint32_t reserved3[2];/* 0x48 */
    STM32_REG AHB1LPENR;  /* 0x50 */
    STM32_REG AHB2LPENR;  /* 0x54 */
    STM32_REG AHB3LPENR;  /* 0x58 */
    uint32_t reserved4;   /* 0x5C */
    STM32_REG APB1LPENR;  /* 0x60 */
    STM32_REG APB2LPENR;  /* 0x64 */
    uint32_t reserved5[2];/* 0x68 */
    STM32_REG BDCR;       /* 0x70 backup domain control */
    STM32_REG CSR;        /* 0x74 clock control & status (reset flags) */
} stm32_rcc_t;
_Static_assert(offsetof(stm32_rcc_t, AHB1ENR) == 0x30, "RCC_AHB1ENR offset");
_Static_assert(offsetof(stm32_rcc_t, APB1ENR) == 0x40, "RCC_APB1ENR offset");
_Static_assert(offsetof(stm32_rcc_t, CSR) == 0x74, "RCC_CSR offset");
#define STM32_RCC ((stm32_rcc_t *)0x40023800u)

/* RCC_CR (F4 6.3.1 / F2 5.3.1) */
#define RCC_CR_HSEON (1u << 16)
#define RCC_CR_HSERDY (1u << 17)
#define RCC_CR_CSSON (1u << 19)
#define RCC_CR_PLLON (1u << 24)
#define RCC_CR_PLLRDY (1u << 25)
/* RCC_PLLCFGR (F4 6.3.2 / F2 5.3.2). PLLR exists on the F446 only. */
#define RCC_PLLCFGR_PLLM_POS 0u  /* [5:0]  2..63 */
#define RCC_PLLCFGR_PLLM_MASK (0x3Fu << 0)
#define RCC_PLLCFGR_PLLN_POS 6u  /* [14:6] */
#define RCC_PLLCFGR_PLLN_MASK (0x1FFu << 6)
#define RCC_PLLCFGR_PLLP_POS 16u /* [17:16] 00:/2 01:/4 10:/6 11:/8 */
#define RCC_PLLCFGR_PLLP_MASK (3u << 16)
#define RCC_PLLCFGR_PLLSRC_HSE (1u << 22)
#define RCC_PLLCFGR_PLLQ_POS 24u /* [27:24] 2..15 */
#define RCC_PLLCFGR_PLLQ_MASK (0xFu << 24)
#define RCC_PLLCFGR_PLLR_POS 28u /* [30:28] 2..7, F446 only (reserved on the F205) */
#define RCC_PLLCFGR_PLLR_MASK (7u << 28)
/* RCC_CFGR (F4 6.3.3 / F2 5.3.3) */
#define RCC_CFGR_SW_MASK (3u << 0)
#define RCC_CFGR_SW_PLL (2u << 0)
#define RCC_CFGR_SWS_MASK (3u << 2)
#define RCC_CFGR_SWS_PLL (2u << 2)
#define RCC_CFGR_HPRE_POS 4u   /* [7:4]   0xxx: /1 */
#define RCC_CFGR_PPRE1_POS 10u /* [12:10] 0xx:/1 100:/2 101:/4 110:/8 111:/16 */
#define RCC_CFGR_PPRE2_POS 13u /* [15:13] */
#define RCC_PPRE_DIV2 4u
#define RCC_PPRE_DIV4 5u
/* RCC_CIR (F4 6.3.4 / F2 5.3.4) */
#define RCC_CIR_CSSC (1u << 23)
/* RCC_AHB1ENR (F4 6.3.10 / F2 5.3.10) */
#define RCC_AHB1ENR_GPIOAEN (1u << 0)
#define RCC_AHB1ENR_GPIOBEN (1u << 1)
/* RCC_APB1ENR (F4 6.3.13 / F2 5.3.13) */
#define RCC_APB1ENR_TIM2EN (1u << 0)
#define RCC_APB1ENR_TIM4EN (1u << 2)
#define RCC_APB1ENR_TIM7EN (1u << 5)
#define RCC_APB1ENR_CAN1EN (1u << 25)
#define RCC_APB1ENR_PWREN (1u << 28)
/* RCC_APB2ENR (F4 6.3.14 / F2 5.3.14) */
#define RCC_APB2ENR_SPI1EN (1u << 12)

/* ---- FLASH interface (F4 3.8 / F2 2.9), base 0x4002 3C00 --------------------------------- */
typedef struct {
    STM32_REG ACR;     /* 0x00 access control */
    STM32_REG KEYR;    /* 0x04 */
    STM32_REG OPTKEYR; /* 0x08 */
    STM32_REG SR;      /* 0x0C */
    STM32_REG CR;      /* 0x10 */
    STM32_REG OPTCR;   /* 0x14 */
} stm32_flash_t;
#define STM32_FLASHIF ((stm32_flash_t *)0x40023C00u)
#define FLASH_ACR_LATENCY_MASK 0xFu /* F446 [3:0]; F205 uses [2:0] of the same field */
#define FLASH_ACR_PRFTEN (1u << 8)
#define FLASH_ACR_ICEN (1u << 9)
#define FLASH_ACR_DCEN (1u << 10)

/* ---- PWR (F4 5.4; F446 only here), base 0x4000 7000 -------------------------------------- */
typedef struct {
    STM32_REG CR;  /* 0x00 */
    STM32_REG CSR; /* 0x04 */
} stm32_pwr_t;
#define STM32_PWR ((stm32_pwr_t *)0x40007000u)
#define PWR_CR_VOS_POS 14u   /* [15:14] 11: scale 1 (F4 5.4.1) */
#define PWR_CR_VOS_MASK (3u << 14)
#define PWR_CR_ODEN (1u << 16)
#define PWR_CR_ODSWEN (1u << 17)
#define PWR_CSR_ODRDY (1u << 16)
#define PWR_CSR_ODSWRDY (1u << 17)

/* ---- GPIO (F4 7.4 / F2 6.4), ports at 0x4002 0000 + 0x400 * n ---------------------------- */
typedef struct {
    STM32_REG MODER;   /* 0x00 00 input, 01 output, 10 alternate, 11 analog */
    STM32_REG OTYPER;  /* 0x04 */
    STM32_REG OSPEEDR; /* 0x08 */
    STM32_REG PUPDR;   /* 0x0C 00 none, 01 pull-up, 10 pull-down */
    STM32_REG IDR;     /* 0x10 */
    STM32_REG ODR;     /* 0x14 */
    STM32_REG BSRR;    /* 0x18 [15:0] set, [31:16] reset */
    STM32_REG LCKR;    /* 0x1C */
    STM32_REG AFR[2];  /* 0x20 AFRL (pins 0..7), 0x24 AFRH (pins 8..15) */
} stm32_gpio_t;
_Static_assert(offsetof(stm32_gpio_t, AFR) == 0x20, "GPIO_AFRL offset");
#define STM32_GPIOA ((stm32_gpio_t *)0x40020000u)
#define STM32_GPIOB ((stm32_gpio_t *)0x40020400u)

/* ---- TIM2..TIM7 (general purpose F4 18.4 / F2 14.4, basic F4 20.4 / F2 16.4) ------------- */
typedef struct {
    STM32_REG CR1;   /* 0x00 */
    STM32_REG CR2;   /* 0x04 */
    STM32_REG SMCR;  /* 0x08 slave mode control (encoder mode) */
    STM32_REG DIER;  /* 0x0C DMA/interrupt enable */
    STM32_REG SR;    /* 0x10 status (rc_w0) */
    STM32_REG EGR;   /* 0x14 event generation */
    STM32_REG CCMR1; /* 0x18 */
    STM32_REG CCMR2; /* 0x1C */
    STM32_REG CCER;  /* 0x20 */
    STM32_REG CNT;   /* 0x24 counter (32 bit on TIM2/TIM5) */
    STM32_REG PSC;   /* 0x28 prescaler */
    STM32_REG ARR;   /* 0x2C auto-reload */
    STM32_REG RCR;   /* 0x30 (TIM1/8 only) */
    STM32_REG CCR1;  /* 0x34 */
    STM32_REG CCR2;  /* 0x38 */
    STM32_REG CCR3;  /* 0x3C */
    STM32_REG CCR4;  /* 0x40 */
    STM32_REG BDTR;  /* 0x44 (TIM1/8 only) */
    STM32_REG DCR;   /* 0x48 */
    STM32_REG DMAR;  /* 0x4C */
    STM32_REG OR;    /* 0x50 (TIM2/TIM5) */
} stm32_tim_t;
_Static_assert(offsetof(stm32_tim_t, CNT) == 0x24, "TIMx_CNT offset");
_Static_assert(offsetof(stm32_tim_t, CCR1) == 0x34, "TIMx_CCR1 offset");
#define STM32_TIM2 ((stm32_tim_t *)0x40000000u)
#define STM32_TIM4 ((stm32_tim_t *)0x40000800u)
#define STM32_TIM7 ((stm32_tim_t *)0x40001400u)
#define TIM_CR1_CEN (1u << 0)
#define TIM_CR1_URS (1u << 2)
#define TIM_CR1_ARPE (1u << 7)
#define TIM_DIER_UIE (1u << 0)
#define TIM_SR_UIF (1u << 0)
#define TIM_EGR_UG (1u << 0)
#define TIM_SMCR_SMS_ENC3 (3u << 0) /* encoder mode 3: count on TI1 and TI2 edges (x4) */
#define TIM_CCMR1_CC1S_TI1 (1u << 0)  /* CC1 input, IC1 on TI1 */
#define TIM_CCMR1_OC1PE (1u << 3)
#define TIM_CCMR1_OC1M_PWM1 (6u << 4)
#define TIM_CCMR1_IC1F_POS 4u
#define TIM_CCMR1_CC2S_TI2 (1u << 8)  /* CC2 input, IC2 on TI2 */
#define TIM_CCMR1_IC2F_POS 12u
#define TIM_CCER_CC1E (1u << 0)

/* ---- SPI1 (F4 26.7 / F2 25.5), base 0x4001 3000 ------------------------------------------ */
typedef struct {
    STM32_REG CR1;     /* 0x00 */
    STM32_REG CR2;     /* 0x04 */
    STM32_REG SR;      /* 0x08 */
    STM32_REG DR;      /* 0x0C */
    STM32_REG CRCPR;   /* 0x10 */
    STM32_REG RXCRCR;  /* 0x14 */
    STM32_REG TXCRCR;  /* 0x18 */
    STM32_REG I2SCFGR; /* 0x1C */
    STM32_REG I2SPR;   /* 0x20 */
} stm32_spi_t;
#define STM32_SPI1 ((stm32_spi_t *)0x40013000u)
#define SPI_CR1_MSTR (1u << 2)
#define SPI_CR1_BR_POS 3u /* [5:3] fPCLK / 2^(BR+1) */
#define SPI_CR1_SPE (1u << 6)
#define SPI_CR1_SSI (1u << 8)
#define SPI_CR1_SSM (1u << 9)
#define SPI_SR_RXNE (1u << 0)
#define SPI_SR_TXE (1u << 1)
#define SPI_SR_MODF (1u << 5)
#define SPI_SR_OVR (1u << 6)
#define SPI_SR_BSY (1u << 7)

/* ---- bxCAN (F4 30.9 / F2 24.9), CAN1 base 0x4000 6400 ------------------------------------ */
typedef struct {
    STM32_REG TIR, TDTR, TDLR, TDHR;
} stm32_can_txmb_t;
typedef struct {
    STM32_REG RIR;  /* identifier */
    STM32_REG RDTR; /* DLC, filter match index, time stamp */
    STM32_REG RDLR; /* data bytes 0..3 */
    STM32_REG RDHR; /* data bytes 4..7 */
} stm32_can_rxmb_t;
typedef struct {
    STM32_REG FR1, FR2;
} stm32_can_filter_t;
typedef struct {
    STM32_REG MCR;               /* 0x000 master control */
    STM32_REG MSR;               /* 0x004 master status */
    STM32_REG TSR;               /* 0x008 transmit status */
    STM32_REG RFR[2];            /* 0x00C RF0R, 0x010 RF1R receive FIFO */
    STM32_REG IER;               /* 0x014 */
    STM32_REG ESR;               /* 0x018 error status */
    STM32_REG BTR;               /* 0x01C bit timing */
    uint32_t reserved0[88];      /* 0x020..0x17F */
    stm32_can_txmb_t TX[3];      /* 0x180 */
    stm32_can_rxmb_t RX[2];      /* 0x1B0 FIFO 0, 0x1C0 FIFO 1 */
    uint32_t reserved1[12];      /* 0x1D0..0x1FF */
    STM32_REG FMR;               /* 0x200 filter master */
    STM32_REG FM1R;              /* 0x204 filter mode (0 = mask) */
    uint32_t reserved2;          /* 0x208 */
    STM32_REG FS1R;              /* 0x20C filter scale (1 = 32 bit) */
    uint32_t reserved3;          /* 0x210 */
    STM32_REG FFA1R;             /* 0x214 FIFO assignment */
    uint32_t reserved4;          /* 0x218 */
    STM32_REG FA1R;              /* 0x21C filter activation */
    uint32_t reserved5[8];       /* 0x220..0x23F */
    stm32_can_filter_t FB[28];   /* 0x240 filter banks 0..27 */
} stm32_can_t;
_Static_assert(offsetof(stm32_can_t, TX) == 0x180, "CAN_TI0R offset");
_Static_assert(offsetof(stm32_can_t, RX) == 0x1B0, "CAN_RI0R offset");
_Static_assert(offsetof(stm32_can_t, FMR) == 0x200, "CAN_FMR offset");
_Static_assert(offsetof(stm32_can_t, FB) == 0x240, "CAN_F0R1 offset");
#define STM32_CAN1 ((stm32_can_t *)0x40006400u)
#define CAN_MCR_INRQ (1u << 0)
#define CAN_MCR_SLEEP (1u << 1)
#define CAN_MCR_TXFP (1u << 2)
#define CAN_MCR_RFLM (1u << 3)
#define CAN_MCR_ABOM (1u << 6)
#define CAN_MCR_DBF (1u << 16)
#define CAN_MSR_INAK (1u << 0)
#define CAN_MSR_SLAK (1u << 1)
#define CAN_RFR_FMP_MASK 3u
#define CAN_RFR_FOVR (1u << 4)
#define CAN_RFR_RFOM (1u << 5)
#define CAN_BTR_BRP_POS 0u  /* [9:0]  tq = (BRP+1) tPCLK1 */
#define CAN_BTR_TS1_POS 16u /* [19:16] tBS1 = (TS1+1) tq */
#define CAN_BTR_TS2_POS 20u /* [22:20] tBS2 = (TS2+1) tq */
#define CAN_BTR_SJW_POS 24u /* [25:24] tRJW = (SJW+1) tq */
/* Transmit (RM0390 30.9.2 CAN_TSR, 30.9.3 CAN_TIxR / TDTxR) */
#define CAN_TSR_TME0_POS 26u /* TME0..TME2: mailbox 0..2 empty */
#define CAN_TIR_TXRQ (1u << 0)
#define CAN_TIR_STID_POS 21u
#define CAN_TDTR_DLC_MASK 0xFu
#define CAN_RIR_RTR (1u << 1)
#define CAN_RIR_IDE (1u << 2)
#define CAN_RIR_STID_POS 21u
#define CAN_RIR_EXID_POS 3u
#define CAN_RDTR_DLC_MASK 0xFu
#define CAN_RDTR_FMI_POS 8u
#define CAN_RDTR_TIME_POS 16u
#define CAN_FMR_FINIT (1u << 0)
#define CAN_FMR_CAN2SB_POS 8u

/* ---- IWDG (F4 21.4 / F2 17.4), base 0x4000 3000 ------------------------------------------ */
typedef struct {
    STM32_REG KR;  /* 0x00 key */
    STM32_REG PR;  /* 0x04 prescaler */
    STM32_REG RLR; /* 0x08 reload */
    STM32_REG SR;  /* 0x0C status */
} stm32_iwdg_t;
#define STM32_IWDG ((stm32_iwdg_t *)0x40003000u)
#define IWDG_KEY_RELOAD 0xAAAAu
#define IWDG_KEY_ACCESS 0x5555u
#define IWDG_KEY_START 0xCCCCu
#define IWDG_SR_PVU (1u << 0)
#define IWDG_SR_RVU (1u << 1)

/* ---- DBGMCU (F4 33.6 / F2 32.6), base 0xE004 2000 ---------------------------------------- */
typedef struct {
    STM32_REG IDCODE;  /* 0x00 DEV_ID [11:0]: 0x421 F446, 0x411 F2xx */
    STM32_REG CR;      /* 0x04 */
    STM32_REG APB1_FZ; /* 0x08 */
    STM32_REG APB2_FZ; /* 0x0C */
} stm32_dbgmcu_t;
#define STM32_DBGMCU ((stm32_dbgmcu_t *)0xE0042000u)
#define DBGMCU_APB1_FZ_TIM7 (1u << 5)
#define DBGMCU_APB1_FZ_IWDG (1u << 12)

/* ---- Cortex-M system control block (PM0214 4.4 / PM0056 4.4) ----------------------------- */
typedef struct {
    STM32_REG CPUID; /* 0x00 [15:4] PARTNO: 0xC24 Cortex-M4, 0xC23 Cortex-M3 */
    STM32_REG ICSR;  /* 0x04 */
    STM32_REG VTOR;  /* 0x08 */
    STM32_REG AIRCR; /* 0x0C */
    STM32_REG SCR;   /* 0x10 */
    STM32_REG CCR;   /* 0x14 */
    STM32_REG SHPR[3]; /* 0x18 */
    STM32_REG SHCSR; /* 0x24 */
    STM32_REG CFSR;  /* 0x28 configurable fault status (MMFSR|BFSR|UFSR) */
    STM32_REG HFSR;  /* 0x2C hard fault status */
    STM32_REG DFSR;  /* 0x30 */
    STM32_REG MMFAR; /* 0x34 */
    STM32_REG BFAR;  /* 0x38 */
    STM32_REG AFSR;  /* 0x3C */
} stm32_scb_t;
_Static_assert(offsetof(stm32_scb_t, CFSR) == 0x28, "SCB_CFSR offset");
#define STM32_SCB ((stm32_scb_t *)0xE000ED00u)
#define SCB_CPUID_PARTNO(v) (((v) >> 4) & 0xFFFu)
#define SCB_AIRCR_VECTKEY (0x05FAu << 16)
#define SCB_AIRCR_SYSRESETREQ (1u << 2)
#define SCB_CCR_DIV_0_TRP (1u << 4)
/* CPACR (PM0214 4.6.1): CP10/CP11 full access, bits [23:20]. M4F only. */
#define STM32_CPACR (*(STM32_REG *)0xE000ED88u)
#define CPACR_CP10_CP11_FULL (0xFu << 20)

/* ---- NVIC (PM0214 4.3 / PM0056 4.3) ------------------------------------------------------ */
#define STM32_NVIC_ISER ((STM32_REG *)0xE000E100u) /* set-enable, 32 IRQs per word */
#define STM32_NVIC_ICPR ((STM32_REG *)0xE000E280u) /* clear-pending */
#define STM32_NVIC_IPR ((volatile uint8_t *)0xE000E400u) /* one priority byte per IRQ */
#define STM32_NVIC_PRIO_BITS 4u /* STM32F2/F4 implement the top 4 bits (16 levels) */

/* IRQ number used (vector tables of F4 10.2 / F2 9.1.2: identical on both) */
#define STM32_IRQ_TIM7 55u

#endif /* STM32_REGS_H */
