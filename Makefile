# Entry point of the project. Every target first runs the idempotent set-up step.
#   make            build the host side (build/host: firmware libraries, sim, planner, tests)
#   make firmware   build the flashable images, the manifest, and the on-target test images
#   make test       set up, build everything, run every test (ctest)
#   make hil        the scripted HIL session over vcan (boards + master + plant stand-in)
#   make bench      instructions per control step (QEMU, callgrind); planner optimality and speed
#   make fuzz       the long fuzz run of the board frame handler (FUZZ_RUNS per backend)
#   make setup      install the Debian packages and the Python venv (.venv)
#   make clean      remove build/

ROOT := $(CURDIR)
BUILD := $(ROOT)/build
JOBS ?= 2
PY := $(ROOT)/.venv/bin/python
CMAKE_HOST := cmake -S host_sim -G Ninja -DWB_FW_BUILD=$(BUILD)/firmware -DWB_PYTHON=$(PY)

FUZZ_RUNS ?= 10000000

.PHONY: all setup host firmware test bench fuzz hil clean help

all: host

help:
	@sed -n '2,10p' Makefile

setup:
	@bash tools/setup.sh

host: setup
	@$(CMAKE_HOST) -B $(BUILD)/host -DCMAKE_BUILD_TYPE=Debug -DWB_SANITIZE=ON > /dev/null
	@cmake --build $(BUILD)/host -j $(JOBS)

firmware: setup
	@$(MAKE) --no-print-directory -C firmware BUILD=$(BUILD)/firmware all

test: setup
	@$(MAKE) --no-print-directory firmware
	@$(MAKE) --no-print-directory host
	ctest --test-dir $(BUILD)/host --output-on-failure -j $(JOBS)

bench: setup
	@$(MAKE) --no-print-directory firmware
	@$(CMAKE_HOST) -B $(BUILD)/bench -DCMAKE_BUILD_TYPE=Release -DWB_SANITIZE=OFF > /dev/null
	@cmake --build $(BUILD)/bench -j $(JOBS) --target bench_step_host_fixed bench_step_host_float \
	    planner-bench planner-solve
	$(PY) tools/bench_core.py --fw-build $(BUILD)/firmware --host-build $(BUILD)/bench
	$(PY) tools/bench_planner.py --build $(BUILD)/bench

hil: setup
	@$(MAKE) --no-print-directory host
	tools/hil_session.sh $(HIL_OUT)

fuzz: host
	bash tests/fuzz/fuzz.sh $(BUILD)/fuzz-long $(BUILD)/host/gen $(FUZZ_RUNS)

clean:
	rm -rf $(BUILD)
