#!/usr/bin/env bash
# One wb-sim run over SocketCAN, inside tools/vcan/vcan-run: four armjoint-board processes on
# vcan0 (robot bus) and vcan1 (plant bus), then wb-sim --transport vcan with the given options.
# Usage: run_sim_vcan.sh OUT_DIR BIN_DIR [wb-sim options...]
set -u
out="$1"
bin="$2"
shift 2
mkdir -p "$out"
source "$(dirname "$0")/../vcan/boards.sh"
start_boards "$out" "$bin"
"$bin/wb-sim" --transport vcan --bus vcan0 --plant vcan1 "$@" > "$out/wb-sim.json" 2> "$out/wb-sim.log"
rc=$?
stop_boards
exit $rc
