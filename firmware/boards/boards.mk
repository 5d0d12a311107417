# Flashable joint images (included by firmware/Makefile; documentation: boards/README.md).
#
#   make -C firmware images BUILD=<abs path>
#
# For every image: compile (objects, .su and .ci under $(BUILD)/obj/<image>/), link an unstamped
# ELF, stamp length/CRC/git hash into the image header (tools/fwimage.py stamp, which also
# derives the .bin and .hex from the stamped ELF), verify all three, print the size and
# worst-case stack report (tools/fw_report.py; the build fails over budget), check the
# fixed-point image for floating point (tools/fw_check_nofloat.py), and finally write
# $(BUILD)/manifest.json. Everything here is prefixed FWB_ so it cannot collide with qemu.mk.

FWB_DIR := $(FW)/boards
FWB_PORT := $(FW)/ports/stm32
FWB_TOOLS := $(ROOT)/tools
FWB_IMGDIR := $(BUILD)/images
FWB_RPTDIR := $(BUILD)/reports

# Firmware version: firmware/boards/VERSION, "major.minor.patch".
FWB_VERSION := $(strip $(file < $(FWB_DIR)/VERSION))
FWB_VERSION_WORDS := $(subst ., ,$(FWB_VERSION))
ifneq ($(words $(FWB_VERSION_WORDS)),3)
$(error firmware/boards/VERSION must hold major.minor.patch, found '$(FWB_VERSION)')
endif

# Build-time knobs (board_config.h documents them).
FWB_CONTROL_HZ ?= 5000
FWB_PWM_HZ ?= 20000
FWB_CAN_NODE_ID ?= 1
# Budgets: the build fails if an image exceeds them.
FWB_FLASH_BUDGET ?= 32768
FWB_RAM_BUDGET ?= 8192
# Interrupt priorities: the one source for the firmware (-D) and the stack report (nesting).
# Enabled interrupts: TIM7 (control loop). NMI (-2) and HardFault (-1) can preempt anything;
# MemManage/BusFault/UsageFault are left disabled and escalate to HardFault.
FWB_PRIO_CTRL := 1
FWB_ISRS := TIM7_IRQHandler:$(FWB_PRIO_CTRL) HardFault_Handler:-1 NMI_Handler:-2

FWB_DEFS := -DFW_VERSION_MAJOR=$(word 1,$(FWB_VERSION_WORDS)) \
            -DFW_VERSION_MINOR=$(word 2,$(FWB_VERSION_WORDS)) \
            -DFW_VERSION_PATCH=$(word 3,$(FWB_VERSION_WORDS)) \
            -DJOINT_CONTROL_HZ=$(FWB_CONTROL_HZ)u -DJOINT_PWM_HZ=$(FWB_PWM_HZ)u \
            -DJOINT_CAN_NODE_ID=$(FWB_CAN_NODE_ID)u -DJOINT_IRQ_PRIO_CTRL=$(FWB_PRIO_CTRL)u

FWB_COMMON_SRCS := $(FWB_DIR)/common/joint_main.c $(FWB_DIR)/common/image_header.c \
                   $(FWB_DIR)/common/image_check.c $(FWB_DIR)/common/fw_crc32.c
# The board application and the protocol codec (tables generated from the DBC into $(GEN_DIR)).
FWB_APP_SRCS := $(FW)/app/wb_board.c $(FW)/protocol/wb_codec.c
FWB_PORT_SRCS := $(FWB_PORT)/stm32_rcc.c $(FWB_PORT)/stm32_gpio.c $(FWB_PORT)/stm32_tim.c \
                 $(FWB_PORT)/stm32_spi.c $(FWB_PORT)/stm32_abs_encoder.c $(FWB_PORT)/stm32_can.c \
                 $(FWB_PORT)/stm32_iwdg.c $(FWB_PORT)/stm32_fault.c $(FWB_PORT)/stm32_stack.c \
                 $(FWB_PORT)/stm32_libc.c $(FWB_PORT)/stm32_startup.c
# No newlib at all (no stdio, no start files): libgcc only, for the 64-bit division helpers.
FWB_LDFLAGS := -nostdlib -nostartfiles -Wl,--gc-sections -Wl,--fatal-warnings \
               -L$(FWB_DIR)/common
FWB_LDLIBS := -lgcc

# The bootloader image of each board (firmware/boot; sector 0, boards/README.md "Bootloader and
# flash layout"): the hardware-free core, its register-level STM32 port, the protocol codec, the
# shared start-up and fault path, and an image header of its own (load address 0x0800 0000) so
# that fwimage.py stamps and verifies it like the applications. Budget 8 KiB of flash.
FWB_BOOT_DIR := $(FW)/boot
FWB_BOOT_FLASH_BUDGET ?= 8192
FWB_BOOT_WINDOW_MS ?= 500
FWB_BOOT_SRCS := $(FWB_BOOT_DIR)/wb_boot.c $(FWB_BOOT_DIR)/stm32/boot_stm32.c \
                 $(FW)/protocol/wb_codec.c $(FWB_DIR)/common/fw_crc32.c \
                 $(FWB_DIR)/common/image_header.c $(FWB_PORT)/stm32_can.c $(FWB_PORT)/stm32_gpio.c \
                 $(FWB_PORT)/stm32_fault.c $(FWB_PORT)/stm32_stack.c $(FWB_PORT)/stm32_libc.c \
                 $(FWB_PORT)/stm32_startup.c
FWB_BOOT_DEFS := -DWB_BOOT_STATIC_FLASH -DFW_IMAGE_LOAD_ADDRESS=0x08000000u \
                 -DBOOT_CAN_NODE_ID=$(FWB_CAN_NODE_ID)u -DBOOT_WINDOW_MS=$(FWB_BOOT_WINDOW_MS)u

FWB_IMAGES :=

# What differs between the two roles of an image (the last argument of FWB_IMAGE):
#   app   the joint application, linked in the app slot (the board's linker script), -O2, the
#         control interrupt in the stack report, the no-float check on fixed images;
#   boot  the bootloader, sector 0 (boot.ld), -Os, no interrupt enabled (CAN and SysTick are
#         polled: only the fault entries), its own 8 KiB budget, and the no-float check on both
#         (nothing in it needs floating point, so the M4F one never touches the FPU state the
#         application starts with).
FWB_SRCS_app = $(CORE_SRCS) $(FWB_APP_SRCS) $(FWB_COMMON_SRCS) $(FWB_PORT_SRCS)
FWB_SRCS_boot = $(FWB_BOOT_SRCS)
FWB_XFLAGS_app :=
FWB_XFLAGS_boot = -Os -I$(FWB_BOOT_DIR) $(FWB_BOOT_DEFS)
FWB_LD_app = $(FWB_DIR)/$(1)/$(1).ld
FWB_LD_boot = $(FWB_BOOT_DIR)/stm32/boot.ld
FWB_RPT_app = $(addprefix --isr ,$(FWB_ISRS)) --flash-budget $(FWB_FLASH_BUDGET) --role application
FWB_RPT_boot = --isr HardFault_Handler:-1 --isr NMI_Handler:-2 \
               --flash-budget $(FWB_BOOT_FLASH_BUDGET) --role bootloader
FWB_NOFLOAT_app = $(filter fixed,$(1))
FWB_NOFLOAT_boot = yes

# $(1) image name, $(2) board directory, $(3) CPU flags, $(4) backend (float|fixed),
# $(5) CPU label, $(6) bytes one exception entry can push (frame + alignment word):
#     Cortex-M4F with an active FP context 26 words + 1, Cortex-M3 8 words + 1,
# $(7) role: app or boot (above; of a bootloader, $(4) is the backend of the applications it
#     accepts).
define FWB_IMAGE
FWB_IMAGES += $(1)
$(1)_OBJDIR := $(BUILD)/obj/$(1)
$(1)_SRCS := $(FWB_SRCS_$(7)) $(wildcard $(FWB_DIR)/$(2)/*.c)
$(1)_OBJS := $$(patsubst $(FW)/%.c,$$($(1)_OBJDIR)/%.o,$$($(1)_SRCS)) $$($(1)_OBJDIR)/gen/wb_can_gen.o
$(1)_CFLAGS := $(FW_CFLAGS) $(3) $(BACKEND_$(4)) $(CORE_INC) $(APP_INC) -I$(FWB_DIR) \
               -I$(FWB_DIR)/common -I$(FWB_DIR)/$(2) -I$(FWB_PORT) $(FWB_DEFS) $(FWB_XFLAGS_$(7))
$(1)_LDSCRIPT := $(call FWB_LD_$(7),$(2))
$(1)_UNSTAMPED := $$($(1)_OBJDIR)/$(1).unstamped.elf
$(1)_FLAGSFILE := $$($(1)_OBJDIR)/cflags.txt

# Recompile when the flags change (e.g. FWB_CONTROL_HZ on the command line).
$$($(1)_FLAGSFILE): FORCE
	@mkdir -p $$(@D)
	@echo '$$($(1)_CFLAGS)' | cmp -s - $$@ || echo '$$($(1)_CFLAGS)' > $$@

$$($(1)_OBJDIR)/%.o: $(FW)/%.c $$($(1)_FLAGSFILE) $(FWB_DIR)/boards.mk $(GEN_H)
	@mkdir -p $$(@D)
	@echo "  CC    $(1): $$(patsubst $(FW)/%,%,$$<)"
	@$(ARM_CC) $$($(1)_CFLAGS) -MMD -MP -c $$< -o $$@

$$($(1)_OBJDIR)/gen/wb_can_gen.o: $(GEN_C) $$($(1)_FLAGSFILE)
	@mkdir -p $$(@D)
	@echo "  CC    $(1): gen/wb_can_gen.c"
	@$(ARM_CC) $$($(1)_CFLAGS) -MMD -MP -c $$< -o $$@

$$($(1)_UNSTAMPED): $$($(1)_OBJS) $$($(1)_LDSCRIPT) $(FWB_DIR)/common/joint_image.ld
	$(ARM_CC) $(3) $(FWB_LDFLAGS) -T $$($(1)_LDSCRIPT) -Wl,-Map=$$($(1)_OBJDIR)/$(1).map \
	    -o $$@ $$($(1)_OBJS) $(FWB_LDLIBS)

# Stamped every run (the git state can change without any file changing); cheap.
$(FWB_IMGDIR)/$(1).elf: $$($(1)_UNSTAMPED) FORCE
	@mkdir -p $(FWB_IMGDIR)
	$(PYTHON) $(FWB_TOOLS)/fwimage.py stamp --repo $(ROOT) --fw-version $(FWB_VERSION) \
	    --objcopy $(ARM_OBJCOPY) --bin $(FWB_IMGDIR)/$(1).bin --hex $(FWB_IMGDIR)/$(1).hex \
	    -o $$@ $$<

.PHONY: fwb-report-$(1)
fwb-report-$(1): $(FWB_IMGDIR)/$(1).elf
	$(PYTHON) $(FWB_TOOLS)/fwimage.py verify $(FWB_IMGDIR)/$(1).elf $(FWB_IMGDIR)/$(1).bin \
	    $(FWB_IMGDIR)/$(1).hex --same --no-manifest
	$(PYTHON) $(FWB_TOOLS)/fw_report.py image --name $(1) --board $(2) --cpu $(5) \
	    --backend $(4) --elf $(FWB_IMGDIR)/$(1).elf --ci-dir $$($(1)_OBJDIR) \
	    --objdump $(ARM_OBJDUMP) --entry Reset_Handler $(FWB_RPT_$(7)) \
	    --exception-frame $(6) \
	    --ram-budget $(FWB_RAM_BUDGET) --build $(BUILD) --json $(FWB_RPTDIR)/$(1).json
	$(if $(call FWB_NOFLOAT_$(7),$(4)),$(PYTHON) $(FWB_TOOLS)/fw_check_nofloat.py \
	    --objdump $(ARM_OBJDUMP) --nm $(ARM_NM) $(FWB_IMGDIR)/$(1).elf)

-include $$($(1)_OBJS:.o=.d)
endef

$(eval $(call FWB_IMAGE,stm32f446-float,stm32f446re,$(CPU_M4F),float,cortex-m4f,108,app))
$(eval $(call FWB_IMAGE,stm32f205-fixed,stm32f205rb,$(CPU_M3),fixed,cortex-m3,36,app))
$(eval $(call FWB_IMAGE,stm32f446-boot,stm32f446re,$(CPU_M4F),float,cortex-m4f,108,boot))
$(eval $(call FWB_IMAGE,stm32f205-boot,stm32f205rb,$(CPU_M3),fixed,cortex-m3,36,boot))

images: $(addprefix fwb-report-,$(FWB_IMAGES))
	$(PYTHON) $(FWB_TOOLS)/fw_report.py manifest --build $(BUILD) --out $(BUILD)/manifest.json \
	    $(foreach i,$(FWB_IMAGES),$(FWB_RPTDIR)/$(i).json)

.PHONY: FORCE
FORCE:
