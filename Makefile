# Entry point of the project. Every target first runs the idempotent set-up step.
#   make            build the host side (build/host: firmware libraries, sim, planner, tests)
#   make firmware   build the flashable images, the manifest, the on-target test images and the
#                   PIL board images (QEMU, SLCAN over a UART)
#   make test       set up, build everything, run every test (ctest)
#   make hil        the main job: the wall-push trial (SCENARIO=paper; TRANSPORT=auto|inproc|vcan|pil,
#                   OUT=folder) with its report, trial.mcap and trial.rrd; prints where the report
#                   is. TRANSPORT=pil: the four boards as Cortex-M firmware under QEMU (builds the
#                   PIL images first). VIEW=1: streams the running trial live to Rerun
#   make view       a trial in Rerun: TRIAL=trials/<folder> (native viewer with a display, else
#                   the web viewer, its URL printed)
#   make sweep      push-survival sweep, arms against stabilizer only (SWEEP_ARGS=...)
#   make hil-script the scripted HIL session over vcan (boards + scripted master + plant stand-in)
#   make bench      instructions per control step (QEMU, callgrind); planner optimality and speed;
#                   simulation speed (sim-bench; both bus modes in one guest)
#   make fuzz       the long fuzz runs of the board's (FUZZ_RUNS per backend) and the master's
#                   frame handlers, and of the PIL board's SLCAN input
#   make spy        lcm-spy with our LCM types (decodes every WB_* channel); listens on the running
#                   trial's URL, else udpm://239.255.76.67:7667?ttl=0 (LCM_URL=... to choose)
#   make replay     play a trial's LCM log on udpm://239.255.76.67:7667?ttl=0, where make spy
#                   listens: TRIAL=trials/<folder> (its trial.lcmlog), SPEED=x (default 1), LCM_URL
#   make flash      flash a joint board over CAN through its bootloader: NODE=1..4
#                   IMAGE=build/firmware/images/<image>.bin BUS=can0|vcan0 (tools/flash --help)
#   make setup      install the Debian packages and the Python venv (.venv)
#   make clean      remove build/

ROOT := $(CURDIR)
BUILD := $(ROOT)/build
JOBS ?= 2
PY := $(ROOT)/.venv/bin/python
CMAKE_HOST := cmake -S host_sim -G Ninja -DWB_FW_BUILD=$(BUILD)/firmware -DWB_PYTHON=$(PY)

FUZZ_RUNS ?= 10000000

SCENARIO ?= paper
TRANSPORT ?=
OUT ?=
SWEEP_ARGS ?=
LCM_URL ?=
TRIAL ?=
SPEED ?=
VIEW ?=
REL := $(BUILD)/rel
# The user's values reach the recipes through the environment ("$$OUT"), never pasted into the
# command line: a path with a space or a quote stays one argument.
export SCENARIO TRANSPORT OUT LCM_URL TRIAL SPEED NODE IMAGE BUS VIEW
TRIAL_ENV := WB_BIN=$(REL)/bin WB_FW_BUILD=$(BUILD)/firmware WB_LCMTYPES_PYTHON=$(REL)/lcmtypes/python MPLBACKEND=Agg

.PHONY: all setup host firmware test bench fuzz hil hil-script sweep trial-build spy replay clean \
	help flash view

all: host

help:
	@sed -n '2,25p' Makefile

setup:
	@bash tools/setup.sh

host: setup
	@$(CMAKE_HOST) -B $(BUILD)/host -DCMAKE_BUILD_TYPE=Debug -DWB_SANITIZE=ON > /dev/null
	@cmake --build $(BUILD)/host -j $(JOBS)

firmware: setup
	@$(MAKE) --no-print-directory -C firmware BUILD=$(BUILD)/firmware all

test: setup
	@bash tools/setup.sh --tests
	@$(MAKE) --no-print-directory firmware
	@$(MAKE) --no-print-directory host
	ctest --test-dir $(BUILD)/host --output-on-failure -j $(JOBS)

bench: setup
	@$(MAKE) --no-print-directory firmware
	@$(CMAKE_HOST) -B $(BUILD)/bench -DCMAKE_BUILD_TYPE=Release -DWB_SANITIZE=OFF > /dev/null
	@cmake --build $(BUILD)/bench -j $(JOBS) --target bench_step_host_fixed bench_step_host_float \
	    planner-bench planner-bench3 planner-solve sim-bench wb-sim armjoint-board
	$(PY) tools/bench_core.py --fw-build $(BUILD)/firmware --host-build $(BUILD)/bench
	$(PY) tools/bench_planner.py --build $(BUILD)/bench
	-$(PY) tools/bench_planner3.py --build $(BUILD)/bench
	$(BUILD)/bench/bin/sim-bench
	$(PY) tools/bench_sim_modes.py --bin $(BUILD)/bench/bin --duration 5 --repeat 1

# Trials run the Release build of the trial programs (build/rel; the test build is ASan).
trial-build: setup
	@$(CMAKE_HOST) -B $(REL) -DCMAKE_BUILD_TYPE=Release -DWB_SANITIZE=OFF > /dev/null
	@cmake --build $(REL) -j $(JOBS) --target wb-sim wb-planner armjoint-board armjoint-board-fixed \
	    wb_lcmtypes_gen

hil: trial-build
	@$(if $(filter pil,$(TRANSPORT)),$(MAKE) --no-print-directory firmware)
	@$(TRIAL_ENV) $(PY) -m tools.trial.run "tools/scenarios/$$SCENARIO.toml" \
	    $${TRANSPORT:+--transport "$$TRANSPORT"} $${OUT:+--out "$$OUT"} \
	    $(if $(filter 1 yes true,$(VIEW)),--view)

# A trial in Rerun (tools/trial/view.py): its trial.rrd, written from its log when missing.
view: setup
	@$(TRIAL_ENV) $(PY) -m tools.trial.view $${TRIAL:+"$$TRIAL"}

sweep: trial-build
	@$(TRIAL_ENV) $(PY) -m tools.trial.sweep $(SWEEP_ARGS)

# The jar of the Java LCM types comes from the Release tree that make hil uses (only that target).
spy: setup
	@$(CMAKE_HOST) -B $(REL) -DCMAKE_BUILD_TYPE=Release -DWB_SANITIZE=OFF > /dev/null
	@cmake --build $(REL) -j $(JOBS) --target wb_lcmtypes_jar
	@tools/spy.sh --jar $(REL)/lcmtypes/wallbrace_lcmtypes.jar $${LCM_URL:+--url "$$LCM_URL"}

replay: setup
	@tools/replay.sh $${SPEED:+--speed "$$SPEED"} $${LCM_URL:+--url "$$LCM_URL"} \
	    $${TRIAL:+-- "$$TRIAL"}

hil-script: setup
	@$(MAKE) --no-print-directory host
	tools/hil_session.sh $(HIL_OUT)

fuzz: host
	bash tests/fuzz/fuzz.sh $(BUILD)/fuzz-long $(BUILD)/host/gen $(FUZZ_RUNS)
	bash tests/fuzz/fuzz_master.sh $(BUILD)/fuzz-long $(BUILD)/host/gen $(FUZZ_RUNS)
	bash tests/fuzz/fuzz_slcan.sh $(BUILD)/fuzz-long $(BUILD)/host/gen $(FUZZ_RUNS)

# Flashing over CAN (firmware/boards/README.md "Flashing over CAN"); exit status as tools/flash.
NODE ?=
IMAGE ?=
BUS ?=
flash: setup
	@test -n "$$NODE" -a -n "$$IMAGE" -a -n "$$BUS" || \
	    { echo "usage: make flash NODE=1..4 IMAGE=build/firmware/images/<image>.bin BUS=can0|vcan0" >&2; exit 1; }
	@$(PY) tools/flash --node "$$NODE" --bus "$$BUS" $(FLASH_ARGS) "$$IMAGE"

clean:
	rm -rf $(BUILD)
