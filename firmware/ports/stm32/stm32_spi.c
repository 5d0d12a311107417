/* stm32_spi.c - see stm32_spi.h. Master transfer sequence: F4 RM0390 26.3.5 / F2 RM0033 25.3.5. */
#include "stm32_spi.h"

#include <stddef.h>
#include "stm32_wait.h"

void stm32_spi_master_init(stm32_spi_t *spi, uint32_t br, uint32_t mode)
{
    spi->CR1 = 0u; /* SPE off while configuring */
    spi->CR2 = 0u;
    spi->CR1 = ((br & 7u) << SPI_CR1_BR_POS) | (mode & 3u) | SPI_CR1_MSTR | SPI_CR1_SSM |
               SPI_CR1_SSI; /* software NSS held high: no mode fault */
    spi->CR1 |= SPI_CR1_SPE;
}

int stm32_spi_transfer(stm32_spi_t *spi, const uint8_t *tx, uint8_t *rx, uint32_t n,
                       uint32_t polls)
{
    /* Drain a stale byte and clear OVR (read DR then SR, F4 26.4.8). */
    (void)spi->DR;
    (void)spi->SR;
    for (uint32_t i = 0; i < n; ++i) {
        if (!stm32_wait_flags(&spi->SR, SPI_SR_TXE, SPI_SR_TXE, polls)) {
            return -1;
        }
        spi->DR = tx != NULL ? tx[i] : 0xFFu;
        if (!stm32_wait_flags(&spi->SR, SPI_SR_RXNE, SPI_SR_RXNE, polls)) {
            return -1;
        }
        uint8_t b = (uint8_t)spi->DR;
        if (rx != NULL) {
            rx[i] = b;
        }
        if ((spi->SR & (SPI_SR_OVR | SPI_SR_MODF)) != 0u) {
            return -2;
        }
    }
    /* Last byte out before the caller releases chip select. */
    if (!stm32_wait_flags(&spi->SR, SPI_SR_BSY, 0u, polls)) {
        return -1;
    }
    return 0;
}
