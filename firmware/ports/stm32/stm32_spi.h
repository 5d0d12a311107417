/*
 * stm32_spi.h - polled SPI master (F4 RM0390 26 / F2 RM0033 25; identical on both), 8-bit frames,
 * software NSS. Every byte waits on TXE/RXNE with a poll budget.
 */
#ifndef STM32_SPI_H
#define STM32_SPI_H

#include <stdint.h>
#include "stm32_regs.h"

/* br: baud-rate code, SCK = fPCLK / 2^(br+1) (F4 26.7.1). mode: SPI mode 0..3 (CPOL<<1|CPHA). */
void stm32_spi_master_init(stm32_spi_t *spi, uint32_t br, uint32_t mode);

/* Full-duplex transfer of n bytes (tx may be NULL: sends 0xFF). Returns 0 on success, -1 if a
 * flag wait ran out of its budget (polls per flag), -2 on overrun/mode fault. */
int stm32_spi_transfer(stm32_spi_t *spi, const uint8_t *tx, uint8_t *rx, uint32_t n,
                       uint32_t polls);

#endif /* STM32_SPI_H */
