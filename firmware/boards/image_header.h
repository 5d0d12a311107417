/*
 * image_header.h - the header every flashable joint image carries, and what it covers.
 *
 * Placement: section .image_header, at FW_IMAGE_HEADER_OFFSET (0x200) from the image start,
 * right after the vector table (the linker scripts pad the vector table section to that offset
 * with 0xFF and assert the address). The image starts at its load address: 0x0800 4000 for an
 * application (the app slot), 0x0800 0000 for the bootloader.
 *
 * Byte layout (little-endian, 64 bytes; tools/fwimage.py has the same table):
 *   0x00 u32  magic            0x4A4F494E ("JOIN" read as a big-endian word; bytes 4E 49 4F 4A)
 *   0x04 u16  header_version   1
 *   0x06 u16  header_size      64
 *   0x08 u8   fw_major         firmware version, from firmware/boards/VERSION
 *   0x09 u8   fw_minor
 *   0x0A u8   fw_patch
 *   0x0B u8   flags            bit0 STAMPED, bit1 GIT_UNKNOWN, bit2 GIT_DIRTY
 *   0x0C u16  target_devid     DBGMCU_IDCODE.DEV_ID of the part: 0x421 STM32F446, 0x411 STM32F2xx
 *   0x0E u16  cpu_partno       SCB CPUID.PARTNO: 0xC24 Cortex-M4(F), 0xC23 Cortex-M3
 *   0x10 u8   backend          numeric backend: 1 = fixed Q16.16, 2 = float32
 *   0x11 u8   core_api_major   AJC_VERSION_MAJOR of the control core
 *   0x12 u8   core_api_minor   AJC_VERSION_MINOR
 *   0x13 u8   reserved         0
 *   0x14 u32  load_address     0x08004000 (application), 0x08000000 (bootloader)
 *   0x18 u32  image_length     bytes of the image, from the load address to the end of the last
 *                              loaded byte (the .data initializers); = size of the .bin
 *   0x1C u32  crc32            CRC-32 (IEEE 802.3 / zlib) of the payload, see below
 *   0x20 u8[20] git_sha1       commit SHA-1, all zero when unknown (GIT_UNKNOWN set)
 *   0x34 char[12] board        board name, NUL padded ("stm32f446re")
 *
 * PAYLOAD: the whole image, bytes [0, image_length) from the load address, with the 4 bytes of
 * the crc32 field read as zero. It therefore covers the vector table, the padding, every other
 * header field (length, version, git hash, flags) and all code and data.
 * image_length, crc32, git_sha1 and flags are written after the link by `tools/fwimage.py
 * stamp`; the compiler emits zeros there, so an unstamped image fails the boot check.
 */
#ifndef IMAGE_HEADER_H
#define IMAGE_HEADER_H

#include <stddef.h>
#include <stdint.h>

#define FW_IMAGE_MAGIC 0x4A4F494Eu
#define FW_IMAGE_HEADER_VERSION 1u
#define FW_IMAGE_HEADER_OFFSET 0x200u
#define FW_IMAGE_HEADER_SIZE 64u
/* Where an application image is linked and runs: the app slot after the bootloader's sector 0
 * (firmware/boot/wb_boot_boards.h, boards/README.md "Bootloader and flash layout"). The
 * bootloader image itself is built with -DFW_IMAGE_LOAD_ADDRESS=0x08000000u. */
#ifndef FW_IMAGE_LOAD_ADDRESS
#define FW_IMAGE_LOAD_ADDRESS 0x08004000u
#endif
#define FW_BOOT_LOAD_ADDRESS 0x08000000u

#define FW_IMAGE_FLAG_STAMPED 0x01u
#define FW_IMAGE_FLAG_GIT_UNKNOWN 0x02u
#define FW_IMAGE_FLAG_GIT_DIRTY 0x04u

#define FW_BACKEND_ID_FIXED 1u
#define FW_BACKEND_ID_FLOAT 2u

typedef struct {
    uint32_t magic;
    uint16_t header_version;
    uint16_t header_size;
    uint8_t fw_major;
    uint8_t fw_minor;
    uint8_t fw_patch;
    uint8_t flags;
    uint16_t target_devid;
    uint16_t cpu_partno;
    uint8_t backend;
    uint8_t core_api_major;
    uint8_t core_api_minor;
    uint8_t reserved0;
    uint32_t load_address;
    uint32_t image_length;
    uint32_t crc32;
    uint8_t git_sha1[20];
    char board[12];
} fw_image_header;

_Static_assert(sizeof(fw_image_header) == FW_IMAGE_HEADER_SIZE, "header is 64 bytes");
_Static_assert(offsetof(fw_image_header, target_devid) == 0x0C, "header layout");
_Static_assert(offsetof(fw_image_header, backend) == 0x10, "header layout");
_Static_assert(offsetof(fw_image_header, image_length) == 0x18, "header layout");
_Static_assert(offsetof(fw_image_header, crc32) == 0x1C, "header layout");
_Static_assert(offsetof(fw_image_header, git_sha1) == 0x20, "header layout");
_Static_assert(offsetof(fw_image_header, board) == 0x34, "header layout");

/* Offset of the crc32 field from the image start (the 4 bytes read as zero for the CRC). */
#define FW_IMAGE_CRC_FIELD_OFFSET (FW_IMAGE_HEADER_OFFSET + offsetof(fw_image_header, crc32))

/* The header of the running image (defined in boards/common/image_header.c). Read it through a
 * volatile pointer (fw_image_header_get): the stamped fields differ from the compiled ones. */
extern const fw_image_header g_fw_image_header;

static inline const volatile fw_image_header *fw_image_header_get(void)
{
    return (const volatile fw_image_header *)&g_fw_image_header;
}

#endif /* IMAGE_HEADER_H */
