/* fw_crc32.c - see fw_crc32.h. */
#include "fw_crc32.h"

/* t[i] = the reflected CRC register after shifting the nibble i through 4 steps of 0xEDB88320. */
static const uint32_t k_crc32_nibble[16] = {
    0x00000000u, 0x1DB71064u, 0x3B6E20C8u, 0x26D930ACu, 0x76DC4190u, 0x6B6B51F4u,
    0x4DB26158u, 0x5005713Cu, 0xEDB88320u, 0xF00F9344u, 0xD6D6A3E8u, 0xCB61B38Cu,
    0x9B64C2B0u, 0x86D3D2D4u, 0xA00AE278u, 0xBDBDF21Cu,
};

uint32_t fw_crc32_update(uint32_t c, const uint8_t *p, uint32_t n)
{
    for (uint32_t i = 0; i < n; ++i) {
        c ^= p[i];
        c = (c >> 4) ^ k_crc32_nibble[c & 0xFu];
        c = (c >> 4) ^ k_crc32_nibble[c & 0xFu];
    }
    return c;
}
