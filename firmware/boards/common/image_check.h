/*
 * image_check.h - the boot-time self check of a flashed image (header, length, CRC-32 of the
 * payload as firmware/boards/image_header.h defines it). Runs before the control loop starts;
 * any failure keeps the board in its safe state.
 */
#ifndef IMAGE_CHECK_H
#define IMAGE_CHECK_H

#include <stdint.h>

typedef enum {
    IMAGE_CHECK_OK = 0,
    IMAGE_CHECK_BAD_MAGIC = 1,    /* no header at FW_IMAGE_HEADER_OFFSET */
    IMAGE_CHECK_BAD_HEADER = 2,   /* header version/size/load address not what this build knows */
    IMAGE_CHECK_NOT_STAMPED = 3,  /* fwimage.py stamp never ran on this image */
    IMAGE_CHECK_BAD_LENGTH = 4,   /* image_length disagrees with the linked image or the flash */
    IMAGE_CHECK_BAD_CRC = 5,      /* payload CRC differs from the header's */
    IMAGE_CHECK_WRONG_TARGET = 6  /* header built for another CPU */
} image_check_status;

typedef struct {
    uint32_t length;    /* image_length from the header */
    uint32_t crc_hdr;   /* crc32 from the header */
    uint32_t crc_calc;  /* CRC computed over the flash (0 if not reached) */
} image_check_result;

/* image: the image start (load address); linked_length: what the linker placed (from the
 * linker script's __image_end); flash_size: the part's flash; cpu_partno: the running core's
 * CPUID.PARTNO. The CRC loop runs over at most flash_size bytes. */
image_check_status image_check(const uint8_t *image, uint32_t linked_length, uint32_t flash_size,
                               uint32_t cpu_partno, image_check_result *res);

#endif /* IMAGE_CHECK_H */
