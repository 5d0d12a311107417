/*
 * startup_stm32f205.c - start-up code of the STM32F205RB (Cortex-M3), in C.
 *
 *   - vector table: initial SP, the 15 Cortex-M exceptions and all 81 external interrupts of the
 *     part (RM0033 9.1.2 vector table), reserved slots 0; every handler is a weak alias of
 *     Default_Handler, the image overrides the ones it uses (TIM7_IRQHandler);
 *   - Reset_Handler: VTOR, .data copy, .bss zeroing, stack paint, main();
 *   - Default_Handler: any unexpected exception or interrupt: records the fault (exception
 *     number, fault status registers, stacked PC/LR/xPSR) in the .noinit fault record, turns
 *     the outputs off and resets the MCU (stm32_fault_entry).
 *
 * IRQ names follow RM0033 (the table of the whole F20x/F21x line: ETH, ETH_WKUP and CRYP are
 * peripherals the F205 does not have, their slots are kept so that the positions are right).
 */
#include <stdint.h>

#include "board.h"
#include "stm32_core.h"
#include "stm32_fault.h"
#include "stm32_regs.h"
#include "stm32_startup.h"

/* Linker-script symbols (boards/common/joint_image.ld). */
extern uint32_t _estack[];

void Reset_Handler(void);
void Default_Handler(void);

#define WEAK_DEFAULT __attribute__((weak, alias("Default_Handler")))

/* Cortex-M exceptions (PM0214 / PM0056 2.3.2). */
void NMI_Handler(void) WEAK_DEFAULT;
void HardFault_Handler(void) WEAK_DEFAULT;
void MemManage_Handler(void) WEAK_DEFAULT;
void BusFault_Handler(void) WEAK_DEFAULT;
void UsageFault_Handler(void) WEAK_DEFAULT;
void SVC_Handler(void) WEAK_DEFAULT;
void DebugMon_Handler(void) WEAK_DEFAULT;
void PendSV_Handler(void) WEAK_DEFAULT;
void SysTick_Handler(void) WEAK_DEFAULT;

/* External interrupts, IRQ 0..80 (RM0033 9.1.2). */
void WWDG_IRQHandler(void) WEAK_DEFAULT;
void PVD_IRQHandler(void) WEAK_DEFAULT;
void TAMP_STAMP_IRQHandler(void) WEAK_DEFAULT;
void RTC_WKUP_IRQHandler(void) WEAK_DEFAULT;
void FLASH_IRQHandler(void) WEAK_DEFAULT;
void RCC_IRQHandler(void) WEAK_DEFAULT;
void EXTI0_IRQHandler(void) WEAK_DEFAULT;
void EXTI1_IRQHandler(void) WEAK_DEFAULT;
void EXTI2_IRQHandler(void) WEAK_DEFAULT;
void EXTI3_IRQHandler(void) WEAK_DEFAULT;
void EXTI4_IRQHandler(void) WEAK_DEFAULT;
void DMA1_Stream0_IRQHandler(void) WEAK_DEFAULT;
void DMA1_Stream1_IRQHandler(void) WEAK_DEFAULT;
void DMA1_Stream2_IRQHandler(void) WEAK_DEFAULT;
void DMA1_Stream3_IRQHandler(void) WEAK_DEFAULT;
void DMA1_Stream4_IRQHandler(void) WEAK_DEFAULT;
void DMA1_Stream5_IRQHandler(void) WEAK_DEFAULT;
void DMA1_Stream6_IRQHandler(void) WEAK_DEFAULT;
void ADC_IRQHandler(void) WEAK_DEFAULT;
void CAN1_TX_IRQHandler(void) WEAK_DEFAULT;
void CAN1_RX0_IRQHandler(void) WEAK_DEFAULT;
void CAN1_RX1_IRQHandler(void) WEAK_DEFAULT;
void CAN1_SCE_IRQHandler(void) WEAK_DEFAULT;
void EXTI9_5_IRQHandler(void) WEAK_DEFAULT;
void TIM1_BRK_TIM9_IRQHandler(void) WEAK_DEFAULT;
void TIM1_UP_TIM10_IRQHandler(void) WEAK_DEFAULT;
void TIM1_TRG_COM_TIM11_IRQHandler(void) WEAK_DEFAULT;
void TIM1_CC_IRQHandler(void) WEAK_DEFAULT;
void TIM2_IRQHandler(void) WEAK_DEFAULT;
void TIM3_IRQHandler(void) WEAK_DEFAULT;
void TIM4_IRQHandler(void) WEAK_DEFAULT;
void I2C1_EV_IRQHandler(void) WEAK_DEFAULT;
void I2C1_ER_IRQHandler(void) WEAK_DEFAULT;
void I2C2_EV_IRQHandler(void) WEAK_DEFAULT;
void I2C2_ER_IRQHandler(void) WEAK_DEFAULT;
void SPI1_IRQHandler(void) WEAK_DEFAULT;
void SPI2_IRQHandler(void) WEAK_DEFAULT;
void USART1_IRQHandler(void) WEAK_DEFAULT;
void USART2_IRQHandler(void) WEAK_DEFAULT;
void USART3_IRQHandler(void) WEAK_DEFAULT;
void EXTI15_10_IRQHandler(void) WEAK_DEFAULT;
void RTC_Alarm_IRQHandler(void) WEAK_DEFAULT;
void OTG_FS_WKUP_IRQHandler(void) WEAK_DEFAULT;
void TIM8_BRK_TIM12_IRQHandler(void) WEAK_DEFAULT;
void TIM8_UP_TIM13_IRQHandler(void) WEAK_DEFAULT;
void TIM8_TRG_COM_TIM14_IRQHandler(void) WEAK_DEFAULT;
void TIM8_CC_IRQHandler(void) WEAK_DEFAULT;
void DMA1_Stream7_IRQHandler(void) WEAK_DEFAULT;
void FSMC_IRQHandler(void) WEAK_DEFAULT;
void SDIO_IRQHandler(void) WEAK_DEFAULT;
void TIM5_IRQHandler(void) WEAK_DEFAULT;
void SPI3_IRQHandler(void) WEAK_DEFAULT;
void UART4_IRQHandler(void) WEAK_DEFAULT;
void UART5_IRQHandler(void) WEAK_DEFAULT;
void TIM6_DAC_IRQHandler(void) WEAK_DEFAULT;
void TIM7_IRQHandler(void) WEAK_DEFAULT;
void DMA2_Stream0_IRQHandler(void) WEAK_DEFAULT;
void DMA2_Stream1_IRQHandler(void) WEAK_DEFAULT;
void DMA2_Stream2_IRQHandler(void) WEAK_DEFAULT;
void DMA2_Stream3_IRQHandler(void) WEAK_DEFAULT;
void DMA2_Stream4_IRQHandler(void) WEAK_DEFAULT;
void ETH_IRQHandler(void) WEAK_DEFAULT;
void ETH_WKUP_IRQHandler(void) WEAK_DEFAULT;
void CAN2_TX_IRQHandler(void) WEAK_DEFAULT;
void CAN2_RX0_IRQHandler(void) WEAK_DEFAULT;
void CAN2_RX1_IRQHandler(void) WEAK_DEFAULT;
void CAN2_SCE_IRQHandler(void) WEAK_DEFAULT;
void OTG_FS_IRQHandler(void) WEAK_DEFAULT;
void DMA2_Stream5_IRQHandler(void) WEAK_DEFAULT;
void DMA2_Stream6_IRQHandler(void) WEAK_DEFAULT;
void DMA2_Stream7_IRQHandler(void) WEAK_DEFAULT;
void USART6_IRQHandler(void) WEAK_DEFAULT;
void I2C3_EV_IRQHandler(void) WEAK_DEFAULT;
void I2C3_ER_IRQHandler(void) WEAK_DEFAULT;
void OTG_HS_EP1_OUT_IRQHandler(void) WEAK_DEFAULT;
void OTG_HS_EP1_IN_IRQHandler(void) WEAK_DEFAULT;
void OTG_HS_WKUP_IRQHandler(void) WEAK_DEFAULT;
void OTG_HS_IRQHandler(void) WEAK_DEFAULT;
void DCMI_IRQHandler(void) WEAK_DEFAULT;
void CRYP_IRQHandler(void) WEAK_DEFAULT;
void HASH_RNG_IRQHandler(void) WEAK_DEFAULT;

typedef void (*isr_fn)(void);
typedef struct {
    uint32_t *initial_sp;
    isr_fn exceptions[15]; /* exception numbers 1..15 */
    isr_fn irq[BOARD_IRQ_COUNT];
} vector_table;
_Static_assert(sizeof(vector_table) == 4u * (16u + BOARD_IRQ_COUNT), "vector table size");

__attribute__((used, section(".isr_vector"))) const vector_table g_vector_table = {
    .initial_sp = _estack,
    .exceptions = {
        Reset_Handler,      /*  1 */
        NMI_Handler,        /*  2 */
        HardFault_Handler,  /*  3 */
        MemManage_Handler,  /*  4 */
        BusFault_Handler,   /*  5 */
        UsageFault_Handler, /*  6 */
        0, 0, 0, 0,         /*  7..10 reserved */
        SVC_Handler,        /* 11 */
        DebugMon_Handler,   /* 12 */
        0,                  /* 13 reserved */
        PendSV_Handler,     /* 14 */
        SysTick_Handler,    /* 15 */
    },
    .irq = {
        [0] = WWDG_IRQHandler,
        [1] = PVD_IRQHandler,
        [2] = TAMP_STAMP_IRQHandler,
        [3] = RTC_WKUP_IRQHandler,
        [4] = FLASH_IRQHandler,
        [5] = RCC_IRQHandler,
        [6] = EXTI0_IRQHandler,
        [7] = EXTI1_IRQHandler,
        [8] = EXTI2_IRQHandler,
        [9] = EXTI3_IRQHandler,
        [10] = EXTI4_IRQHandler,
        [11] = DMA1_Stream0_IRQHandler,
        [12] = DMA1_Stream1_IRQHandler,
        [13] = DMA1_Stream2_IRQHandler,
        [14] = DMA1_Stream3_IRQHandler,
        [15] = DMA1_Stream4_IRQHandler,
        [16] = DMA1_Stream5_IRQHandler,
        [17] = DMA1_Stream6_IRQHandler,
        [18] = ADC_IRQHandler,
        [19] = CAN1_TX_IRQHandler,
        [20] = CAN1_RX0_IRQHandler,
        [21] = CAN1_RX1_IRQHandler,
        [22] = CAN1_SCE_IRQHandler,
        [23] = EXTI9_5_IRQHandler,
        [24] = TIM1_BRK_TIM9_IRQHandler,
        [25] = TIM1_UP_TIM10_IRQHandler,
        [26] = TIM1_TRG_COM_TIM11_IRQHandler,
        [27] = TIM1_CC_IRQHandler,
        [28] = TIM2_IRQHandler,
        [29] = TIM3_IRQHandler,
        [30] = TIM4_IRQHandler,
        [31] = I2C1_EV_IRQHandler,
        [32] = I2C1_ER_IRQHandler,
        [33] = I2C2_EV_IRQHandler,
        [34] = I2C2_ER_IRQHandler,
        [35] = SPI1_IRQHandler,
        [36] = SPI2_IRQHandler,
        [37] = USART1_IRQHandler,
        [38] = USART2_IRQHandler,
        [39] = USART3_IRQHandler,
        [40] = EXTI15_10_IRQHandler,
        [41] = RTC_Alarm_IRQHandler,
        [42] = OTG_FS_WKUP_IRQHandler,
        [43] = TIM8_BRK_TIM12_IRQHandler,
        [44] = TIM8_UP_TIM13_IRQHandler,
        [45] = TIM8_TRG_COM_TIM14_IRQHandler,
        [46] = TIM8_CC_IRQHandler,
        [47] = DMA1_Stream7_IRQHandler,
        [48] = FSMC_IRQHandler,
        [49] = SDIO_IRQHandler,
        [50] = TIM5_IRQHandler,
        [51] = SPI3_IRQHandler,
        [52] = UART4_IRQHandler,
        [53] = UART5_IRQHandler,
        [54] = TIM6_DAC_IRQHandler,
        [55] = TIM7_IRQHandler,
        [56] = DMA2_Stream0_IRQHandler,
        [57] = DMA2_Stream1_IRQHandler,
        [58] = DMA2_Stream2_IRQHandler,
        [59] = DMA2_Stream3_IRQHandler,
        [60] = DMA2_Stream4_IRQHandler,
        [61] = ETH_IRQHandler,
        [62] = ETH_WKUP_IRQHandler,
        [63] = CAN2_TX_IRQHandler,
        [64] = CAN2_RX0_IRQHandler,
        [65] = CAN2_RX1_IRQHandler,
        [66] = CAN2_SCE_IRQHandler,
        [67] = OTG_FS_IRQHandler,
        [68] = DMA2_Stream5_IRQHandler,
        [69] = DMA2_Stream6_IRQHandler,
        [70] = DMA2_Stream7_IRQHandler,
        [71] = USART6_IRQHandler,
        [72] = I2C3_EV_IRQHandler,
        [73] = I2C3_ER_IRQHandler,
        [74] = OTG_HS_EP1_OUT_IRQHandler,
        [75] = OTG_HS_EP1_IN_IRQHandler,
        [76] = OTG_HS_WKUP_IRQHandler,
        [77] = OTG_HS_IRQHandler,
        [78] = DCMI_IRQHandler,
        [79] = CRYP_IRQHandler,
        [80] = HASH_RNG_IRQHandler,
    },
};

void Reset_Handler(void)
{
    /* Cortex-M3: no FPU, nothing to enable (and the image must not contain any FP code). */
    stm32_startup_run(&g_vector_table);
}

/* Hands the stacked exception frame (MSP or PSP, from EXC_RETURN bit 2) and EXC_RETURN to the
 * C fault recorder. Naked: no prologue, so the stack pointer is the frame's address. (Defined
 * here, not shared: the weak IRQ aliases above need their target in this translation unit.) */
__attribute__((naked)) void Default_Handler(void)
{
    __asm__ volatile("tst lr, #4\n\t"
                     "ite eq\n\t"
                     "mrseq r0, msp\n\t"
                     "mrsne r0, psp\n\t"
                     "mov r1, lr\n\t"
                     "b stm32_fault_entry\n\t");
}
