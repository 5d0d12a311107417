/* image_check.c - see image_check.h and firmware/boards/image_header.h (payload definition). */
#include "image_check.h"

#include "fw_crc32.h"
#include "image_header.h"

image_check_status image_check(const uint8_t *image, uint32_t linked_length, uint32_t flash_size,
                               uint32_t cpu_partno, image_check_result *res)
{
    /* Read the header as it is in flash, through a volatile pointer, never as compiled. */
    const volatile fw_image_header *h =
        (const volatile fw_image_header *)(const void *)(image + FW_IMAGE_HEADER_OFFSET);
    res->length = h->image_length;
    res->crc_hdr = h->crc32;
    res->crc_calc = 0u;

    if (h->magic != FW_IMAGE_MAGIC) {
        return IMAGE_CHECK_BAD_MAGIC;
    }
    if (h->header_version != FW_IMAGE_HEADER_VERSION || h->header_size != FW_IMAGE_HEADER_SIZE ||
        h->load_address != (uint32_t)(uintptr_t)image) {
        return IMAGE_CHECK_BAD_HEADER;
    }
    if ((h->flags & FW_IMAGE_FLAG_STAMPED) == 0u || h->image_length == 0u) {
        return IMAGE_CHECK_NOT_STAMPED;
    }
    uint32_t len = h->image_length;
    if (len != linked_length || len > flash_size ||
        len < FW_IMAGE_CRC_FIELD_OFFSET + 4u) {
        return IMAGE_CHECK_BAD_LENGTH;
    }
    if (h->cpu_partno != cpu_partno) {
        return IMAGE_CHECK_WRONG_TARGET;
    }
    static const uint8_t zero4[4] = {0u, 0u, 0u, 0u};
    uint32_t c = fw_crc32_update(FW_CRC32_INIT, image, FW_IMAGE_CRC_FIELD_OFFSET);
    c = fw_crc32_update(c, zero4, 4u);
    c = fw_crc32_update(c, image + FW_IMAGE_CRC_FIELD_OFFSET + 4u,
                        len - FW_IMAGE_CRC_FIELD_OFFSET - 4u);
    res->crc_calc = ~c;
    return res->crc_calc == res->crc_hdr ? IMAGE_CHECK_OK : IMAGE_CHECK_BAD_CRC;
}
