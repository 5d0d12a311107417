/*
 * cmsdk_uart.h - polled driver for UART0 of QEMU's mps2-an385/an386 (the ARM CMSDK APB UART),
 * the PIL board's one link to the host: QEMU's -serial carries it to a Unix socket.
 *
 * Polled, with one concession to the shared host: while the receive buffer is empty the core
 * sleeps in WFI, woken by the UART's receive interrupt. The interrupt is never taken (PRIMASK
 * stays set: the board has no interrupt handlers), it only ends the WFI, so the driver stays
 * polled and the board's event order is the byte order on the wire. A spinning emulated core
 * burns a host core per board for nothing: a 1 s PIL trial took 36 s of wall time with the
 * four boards spinning on RXFULL, 4.6 s with WFI (2 host cores, measured 2026-12-20).
 */
#ifndef CMSDK_UART_H
#define CMSDK_UART_H

#include <stdint.h>

void cmsdk_uart_init(void);
/* The next received byte; sleeps until there is one. */
char cmsdk_uart_getc(void);
/* Sends one byte; waits while the transmit buffer is full. */
void cmsdk_uart_putc(char c);
void cmsdk_uart_write(const char *s, uint32_t n);

#endif
