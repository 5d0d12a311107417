#!/usr/bin/env bash
# One vcan HIL run, inside tools/vcan/vcan-run: candump on both buses, four board processes,
# the scripted master. Usage: run_hil.sh OUT_DIR BIN_DIR
set -u
out="$1"
bin="$2"
mkdir -p "$out"
# A large socket buffer (-r, needs CAP_NET_ADMIN: root in the guest) so a slow logger drops
# nothing, and -T: candump exits by itself 3 s after the last frame, once it has drained its
# backlog (under TCG it runs far behind the traffic; killing it would lose the tail).
candump -r 16777216 -T 3000 -L vcan0 vcan1 > "$out/candump.log" &
dump=$!
source "$(dirname "$0")/boards.sh"
start_boards "$out" "$bin"
"$bin/hil_master" > "$out/master.log" 2>&1
rc=$?
stop_boards
wait "$dump" 2> /dev/null
exit $rc
