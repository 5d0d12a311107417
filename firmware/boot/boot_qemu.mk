# The bootloader core's unit test (tests/unit/test_boot.c) on the target instruction set: the
# same program as the host's boot_core test, for the Cortex-M3 (mps2-an385) and the Cortex-M4F
# (mps2-an386) under QEMU with semihosting (ctest qemu_boot_m3, qemu_boot_m4f). It reuses the
# QEMU start-up and linker script of ports/qemu (qemu.mk) and only adds its own images to the
# qemu-tests target. Included by firmware/Makefile.
#   <BUILD>/qemu/boot/test_boot-<m3|m4f>.elf

BOOTQ_BUILD := $(BUILD)/qemu/boot
BOOTQ_SRCS := $(ROOT)/tests/unit/test_boot.c $(ROOT)/tests/support/check.c \
              $(FW)/ports/qemu/startup_mps2.c $(FW)/boot/wb_boot.c $(FW)/boot/wb_boot_boards.c \
              $(FW)/boot/wb_boot_memflash.c $(FW)/boards/common/fw_crc32.c \
              $(FW)/protocol/wb_codec.c $(GEN_C)
BOOTQ_HDRS := $(wildcard $(FW)/boot/*.h) $(FW)/boards/image_header.h $(GEN_H)
BOOTQ_INC := -I$(FW)/boot -I$(FW)/boards -I$(FW)/boards/common -I$(FW)/protocol -I$(GEN_DIR) \
             -I$(ROOT)/tests/support
BOOTQ_CFLAGS := -std=c11 -Wall -Wextra -Werror -O2 -g -ffunction-sections -fdata-sections
BOOTQ_LDFLAGS := --specs=rdimon.specs -nostartfiles -T $(FW)/ports/qemu/mps2.ld \
                 -Wl,--gc-sections -lm

$(BOOTQ_BUILD)/test_boot-m3.elf: $(BOOTQ_SRCS) $(BOOTQ_HDRS) $(FW)/ports/qemu/mps2.ld
	@mkdir -p $(@D)
	@echo "  CC    qemu/boot/test_boot-m3.elf"
	@$(ARM_CC) $(BOOTQ_CFLAGS) $(CPU_M3) $(BOOTQ_INC) $(BOOTQ_SRCS) $(BOOTQ_LDFLAGS) -o $@

$(BOOTQ_BUILD)/test_boot-m4f.elf: $(BOOTQ_SRCS) $(BOOTQ_HDRS) $(FW)/ports/qemu/mps2.ld
	@mkdir -p $(@D)
	@echo "  CC    qemu/boot/test_boot-m4f.elf"
	@$(ARM_CC) $(BOOTQ_CFLAGS) $(CPU_M4F) $(BOOTQ_INC) $(BOOTQ_SRCS) $(BOOTQ_LDFLAGS) -o $@

qemu-tests: $(BOOTQ_BUILD)/test_boot-m3.elf $(BOOTQ_BUILD)/test_boot-m4f.elf
