# On-target test images: the core's unit tests, the backend property test and the SEA plant test
# compiled for the Cortex-M3 (mps2-an385) and Cortex-M4F (mps2-an386) and run under QEMU with
# semihosting by ctest (tests/CMakeLists.txt). Also the instruction-count benchmark images.
#   <BUILD>/qemu/<combo>/<test>.elf with combo in m3-fixed, m4f-float, m4f-fixed

QEMU_DIR := $(FW)/ports/qemu
TESTS_DIR := $(ROOT)/tests
QEMU_BUILD := $(BUILD)/qemu
QEMU_COMBOS := m3-fixed m4f-float m4f-fixed
QEMU_TESTS := test_core test_backends test_sea_plant

cpu_m3 := $(CPU_M3)
cpu_m4f := $(CPU_M4F)
# combo -> cpu flags and backend
combo_cpu = $(cpu_$(word 1,$(subst -, ,$(1))))
combo_backend = $(BACKEND_$(word 2,$(subst -, ,$(1))))

# Test code is hosted C (printf, double): the firmware-only warnings stay on the core objects.
QEMU_TEST_CFLAGS := -std=c11 -Wall -Wextra -Werror -O2 -g -ffunction-sections -fdata-sections
QEMU_LDFLAGS := --specs=rdimon.specs -nostartfiles -T $(QEMU_DIR)/mps2.ld -Wl,--gc-sections -lm

test_core_SRCS := $(TESTS_DIR)/unit/test_core.c
test_backends_SRCS := $(TESTS_DIR)/unit/test_backends.c $(TESTS_DIR)/ref/ajc_ref.c
test_sea_plant_SRCS := $(TESTS_DIR)/unit/test_sea_plant.c
bench_step_SRCS := $(QEMU_DIR)/bench_step.c $(TESTS_DIR)/bench/step_scenario.c
QEMU_SUPPORT := $(TESTS_DIR)/support/check.c $(QEMU_DIR)/startup_mps2.c
QEMU_INC := $(CORE_INC) -I$(TESTS_DIR)/support -I$(TESTS_DIR)/ref -I$(TESTS_DIR)/bench
CORE_HDRS := $(wildcard $(FW)/core/*.h)

QEMU_ELFS := $(foreach c,$(QEMU_COMBOS),$(foreach t,$(QEMU_TESTS) bench_step,$(QEMU_BUILD)/$(c)/$(t).elf))

qemu-tests: $(QEMU_ELFS)

# One rule per (combo, program): core sources with the firmware flags, the rest with test flags.
define qemu_elf
$(QEMU_BUILD)/$(1)/$(2).elf: $$($(2)_SRCS) $$(QEMU_SUPPORT) $$(CORE_SRCS) $$(CORE_HDRS) $$(QEMU_DIR)/mps2.ld
	@mkdir -p $$(QEMU_BUILD)/$(1)/core-$(2)
	@echo "  CC    qemu/$(1)/$(2).elf"
	@cd $$(QEMU_BUILD)/$(1)/core-$(2) && $$(ARM_CC) $$(FW_CFLAGS) $$(call combo_cpu,$(1)) \
	    $$(call combo_backend,$(1)) $$(CORE_INC) -c $$(CORE_SRCS)
	@$$(ARM_CC) $$(QEMU_TEST_CFLAGS) $$(call combo_cpu,$(1)) $$(call combo_backend,$(1)) \
	    $$(QEMU_INC) $$($(2)_SRCS) $$(QEMU_SUPPORT) $$(QEMU_BUILD)/$(1)/core-$(2)/*.o \
	    $$(QEMU_LDFLAGS) -o $$@
endef
$(foreach c,$(QEMU_COMBOS),$(foreach t,$(QEMU_TESTS) bench_step,$(eval $(call qemu_elf,$(c),$(t)))))

# Processor-in-the-loop board images (pil_board.c): the board application, core and codec with
# the firmware flags, on a QEMU port whose CAN is SLCAN over UART0. One image per target and
# backend as in the STM32 images: M3 fixed point (mps2-an385), M4F float (mps2-an386).
#   <BUILD>/qemu/<combo>/pil_board.elf, sizes in <BUILD>/reports/pil_sizes.txt (not in the
#   flash budget of the STM32 images: the QEMU port links newlib's semihosting)
PIL_COMBOS := m3-fixed m4f-float
PIL_SRCS := $(CORE_SRCS) $(FW)/app/wb_board.c $(FW)/app/wb_board_io.c $(FW)/protocol/wb_codec.c \
            $(GEN_C) $(QEMU_DIR)/pil_board.c $(QEMU_DIR)/pil_node.c $(QEMU_DIR)/cmsdk_uart.c $(QEMU_DIR)/wb_slcan.c \
            $(QEMU_DIR)/startup_mps2.c
PIL_HDRS := $(CORE_HDRS) $(wildcard $(FW)/app/*.h $(FW)/protocol/*.h $(QEMU_DIR)/*.h) \
            $(FW)/hal/wb_bus.h $(GEN_H)
PIL_INC := $(CORE_INC) $(APP_INC) -I$(FW)/hal -I$(QEMU_DIR)
PIL_ELFS := $(foreach c,$(PIL_COMBOS),$(QEMU_BUILD)/$(c)/pil_board.elf)
PIL_SIZES := $(BUILD)/reports/pil_sizes.txt

qemu-tests: $(PIL_SIZES)

define pil_elf
$(QEMU_BUILD)/$(1)/pil_board.elf: $$(PIL_SRCS) $$(PIL_HDRS) $$(QEMU_DIR)/mps2.ld
	@mkdir -p $$(QEMU_BUILD)/$(1)/pil-obj
	@echo "  CC    qemu/$(1)/pil_board.elf"
	@cd $$(QEMU_BUILD)/$(1)/pil-obj && $$(ARM_CC) $$(FW_CFLAGS) $$(call combo_cpu,$(1)) \
	    $$(call combo_backend,$(1)) $$(PIL_INC) -c $$(PIL_SRCS)
	@$$(ARM_CC) $$(call combo_cpu,$(1)) $$(QEMU_BUILD)/$(1)/pil-obj/*.o $$(QEMU_LDFLAGS) -o $$@
endef
$(foreach c,$(PIL_COMBOS),$(eval $(call pil_elf,$(c))))

# The fixed-point PIL image is checked like the STM32 fixed image: not one float instruction or
# soft-float call, so a PIL trial on the M3 runs the integer code the flash image runs.
$(PIL_SIZES): $(PIL_ELFS)
	@mkdir -p $(@D)
	@$(PYTHON) $(ROOT)/tools/fw_check_nofloat.py --objdump $(ARM_OBJDUMP) --nm $(ARM_NM) \
	    $(QEMU_BUILD)/m3-fixed/pil_board.elf
	@$(ARM_SIZE) $^ | sed 's|$(QEMU_BUILD)/||' > $@
	@echo "  PIL image sizes (text = flash, data + bss = RAM):"
	@sed 's/^/    /' $@
