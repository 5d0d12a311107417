#include "cmsdk_uart.h"

/* UART0 of the mps2 boards, and its receive interrupt (IRQ 0) at the NVIC. */
#define UART0_BASE 0x40004000u
#define UART_DATA (*(volatile uint32_t *)(UART0_BASE + 0x00u))
#define UART_STATE (*(volatile uint32_t *)(UART0_BASE + 0x04u))
#define UART_CTRL (*(volatile uint32_t *)(UART0_BASE + 0x08u))
#define UART_INTSTATUS (*(volatile uint32_t *)(UART0_BASE + 0x0Cu))
#define UART_BAUDDIV (*(volatile uint32_t *)(UART0_BASE + 0x10u))
#define STATE_TXFULL 1u
#define STATE_RXFULL 2u
#define CTRL_TXEN 1u
#define CTRL_RXEN 2u
#define CTRL_RXINTEN 8u
#define INT_RX 2u
#define NVIC_ISER0 (*(volatile uint32_t *)0xE000E100u)
#define NVIC_ICPR0 (*(volatile uint32_t *)0xE000E280u)
#define UART0_RX_IRQ_BIT 1u

void cmsdk_uart_init(void)
{
    /* PRIMASK set: a pending receive interrupt wakes WFI but is never taken. */
    __asm volatile("cpsid i" ::: "memory");
    /* 25 MHz / 16: the smallest divider the CMSDK UART accepts (QEMU does not pace bytes by
     * it, the socket sets the speed). */
    UART_BAUDDIV = 16u;
    UART_CTRL = CTRL_TXEN | CTRL_RXEN | CTRL_RXINTEN;
    NVIC_ISER0 = UART0_RX_IRQ_BIT;
}

char cmsdk_uart_getc(void)
{
    /* Clear the UART's interrupt before the NVIC's pending bit, and test RXFULL after both: a
     * byte that lands in between pends the interrupt again, so WFI cannot miss it. Unbounded
     * on purpose: the board has nothing to do until the lockstep sends its next byte, and
     * the host supervises a board that waits too long (the bridge's tick timeout). */
    while ((UART_STATE & STATE_RXFULL) == 0u) {
        __asm volatile("wfi" ::: "memory");
        UART_INTSTATUS = INT_RX;
        NVIC_ICPR0 = UART0_RX_IRQ_BIT;
    }
    return (char)(UART_DATA & 0xFFu);
}

void cmsdk_uart_putc(char c)
{
    /* QEMU holds TXFULL only while the socket does not take the byte (the bridge reads
     * every tick), so this ends; a host that stops reading is named by the runner. */
    while ((UART_STATE & STATE_TXFULL) != 0u) {
    }
    UART_DATA = (uint8_t)c;
}

void cmsdk_uart_write(const char *s, uint32_t n)
{
    for (uint32_t i = 0; i < n; i++) {
        cmsdk_uart_putc(s[i]);
    }
}
