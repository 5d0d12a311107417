/*
 * fw_crc32.h - CRC-32 as IEEE 802.3 / zlib define it (reflected polynomial 0xEDB88320,
 * initial value 0xFFFFFFFF, final XOR 0xFFFFFFFF; check value "123456789" -> 0xCBF43926),
 * the same function as Python's zlib.crc32, which tools/fwimage.py uses.
 * Implementation: a 16-entry (64-byte) nibble table in flash, two table steps per byte.
 */
#ifndef FW_CRC32_H
#define FW_CRC32_H

#include <stdint.h>

#define FW_CRC32_INIT 0xFFFFFFFFu

/* Running CRC over n bytes: c = fw_crc32_update(FW_CRC32_INIT, ...); ...; crc = ~c. */
uint32_t fw_crc32_update(uint32_t c, const uint8_t *p, uint32_t n);

#endif /* FW_CRC32_H */
