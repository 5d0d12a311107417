# Firmware build: flashable Cortex-M images (boards/boards.mk) and the on-target test images that
# run the core's unit tests under QEMU (ports/qemu/qemu.mk). Called by the top-level Makefile as
#   make -C firmware BUILD=<abs path>/build/firmware [images|qemu-tests|all]
# Everything here is plain GNU make on purpose: the images are a handful of C files per target and
# the cross build must not depend on the host CMake configuration.

BUILD ?= $(abspath ../build/firmware)
ROOT := $(abspath ..)
FW := $(abspath .)

ARM_PREFIX ?= arm-none-eabi-
ARM_CC := $(ARM_PREFIX)gcc
ARM_OBJCOPY := $(ARM_PREFIX)objcopy
ARM_OBJDUMP := $(ARM_PREFIX)objdump
ARM_SIZE := $(ARM_PREFIX)size
ARM_NM := $(ARM_PREFIX)nm
PYTHON ?= python3

# The control core, shared by every target.
CORE_SRCS := $(FW)/core/ajc_stiffness.c $(FW)/core/ajc_joint.c
CORE_INC := -I$(FW)/core

# The protocol's frame tables, generated from the one DBC (needs cantools: the project venv).
VENV_PYTHON ?= $(ROOT)/.venv/bin/python
GEN_DIR := $(BUILD)/gen
GEN_H := $(GEN_DIR)/wb_can_gen.h
GEN_C := $(GEN_DIR)/wb_can_gen.c
APP_INC := -I$(FW)/app -I$(FW)/protocol -I$(GEN_DIR)
$(GEN_H) $(GEN_C) &: $(FW)/protocol/wallbrace.dbc $(ROOT)/tools/gen_can_codec.py
	@echo "  GEN   $(GEN_DIR) (from wallbrace.dbc)"
	@$(VENV_PYTHON) $(ROOT)/tools/gen_can_codec.py $< -o $(GEN_DIR)

# Firmware discipline: warnings are errors, no implicit double promotion (a stray double on the
# M4F would call soft-float helpers), per-function sections for --gc-sections, stack usage and
# call graphs for the worst-case stack report.
FW_WARN := -Wall -Wextra -Werror -Wshadow -Wdouble-promotion -Wundef -Wstrict-prototypes \
           -Wmissing-prototypes -Wcast-align -Wvla -Wstack-usage=1024
FW_CFLAGS := -std=c11 $(FW_WARN) -O2 -g -ffunction-sections -fdata-sections -fno-common \
             -fstack-usage -fcallgraph-info=su
# Cortex-M4F: float backend on the FPU. Cortex-M3: fixed-point backend, no FPU.
CPU_M4F := -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16
CPU_M3 := -mcpu=cortex-m3 -mthumb -mfloat-abi=soft
BACKEND_float := -DAJC_BACKEND_FLOAT
BACKEND_fixed := -DAJC_BACKEND_FIXED

.PHONY: all images qemu-tests clean
all: images qemu-tests

include $(FW)/boards/boards.mk
include $(FW)/ports/qemu/qemu.mk
include $(FW)/boot/boot_qemu.mk

clean:
	rm -rf $(BUILD)
