#!/usr/bin/env bash
# One vcan HIL run, inside tools/vcan/vcan-run: candump on both buses, four board processes,
# the scripted master. Usage: run_hil.sh OUT_DIR BIN_DIR
set -u
out="$1"
bin="$2"
mkdir -p "$out"
# A large socket buffer (-r, needs CAP_NET_ADMIN: root in the guest) so a slow logger drops
# nothing. Under TCG candump runs far behind the traffic, so at the end it is stopped only once
# its log has stopped growing (it has drained its backlog): killing it earlier loses the tail.
candump -r 16777216 -L vcan0 vcan1 > "$out/candump.log" &
dump=$!
source "$(dirname "$0")/boards.sh"
start_boards "$out" "$bin"
"$bin/hil_master" > "$out/master.log" 2>&1
rc=$?
stop_boards
last=-1
stable=0
for _ in $(seq 1 120); do # at most 60 s; done when the size holds for two readings (1 s)
  size=$(stat -c %s "$out/candump.log")
  if [[ "$size" == "$last" ]]; then
    stable=$((stable + 1))
    ((stable >= 2)) && break
  else
    stable=0
  fi
  last=$size
  sleep 0.5
done
kill -TERM "$dump" 2> /dev/null
wait "$dump" 2> /dev/null
# The plant-stall backstop (stall_master.c) in the same guest, saving a second boot: one board
# with a short --stall-ms, after candump has stopped so that its frames stay out of the log the
# main test counts. Its status goes to stall/rc; test_hil_vcan.py checks it.
mkdir -p "$out/stall"
"$bin/armjoint-board" --node 1 --stall-ms 300 --stats "$out/stall/board.json" \
  2> "$out/stall/board.log" &
sb=$!
wait_board_up "$out/stall/board.log" # the board binds its sockets first
"$bin/stall_master" --stall-ms 300 > "$out/stall/master.log" 2>&1
echo $? > "$out/stall/rc"
kill -TERM "$sb" 2> /dev/null
wait "$sb" 2> /dev/null
exit $rc
