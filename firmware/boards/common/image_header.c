/*
 * image_header.c - the image header instance (layout and payload: firmware/boards/image_header.h).
 * Version fields come from firmware/boards/VERSION (boards.mk passes FW_VERSION_*); length,
 * CRC, git hash and flags are zero here and written post-link by tools/fwimage.py stamp.
 */
#include "image_header.h"

#include "ajc_joint.h"
#include "board.h"

#if !defined(FW_VERSION_MAJOR) || !defined(FW_VERSION_MINOR) || !defined(FW_VERSION_PATCH)
#error "FW_VERSION_MAJOR/MINOR/PATCH come from firmware/boards/VERSION via boards.mk"
#endif

#if defined(AJC_BACKEND_FIXED)
#define FW_BACKEND_ID FW_BACKEND_ID_FIXED
#else
#define FW_BACKEND_ID FW_BACKEND_ID_FLOAT
#endif

__attribute__((used, section(".image_header"))) const fw_image_header g_fw_image_header = {
    .magic = FW_IMAGE_MAGIC,
    .header_version = FW_IMAGE_HEADER_VERSION,
    .header_size = FW_IMAGE_HEADER_SIZE,
    .fw_major = FW_VERSION_MAJOR,
    .fw_minor = FW_VERSION_MINOR,
    .fw_patch = FW_VERSION_PATCH,
    .flags = 0u,
    .target_devid = BOARD_DEVID,
    .cpu_partno = BOARD_CPU_PARTNO,
    .backend = FW_BACKEND_ID,
    .core_api_major = AJC_VERSION_MAJOR,
    .core_api_minor = AJC_VERSION_MINOR,
    .reserved0 = 0u,
    .load_address = FW_IMAGE_LOAD_ADDRESS,
    .image_length = 0u,
    .crc32 = 0u,
    .git_sha1 = {0},
    .board = BOARD_NAME,
};
