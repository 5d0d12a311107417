# boards.sh - sourced by the vcan run scripts: the four armjoint-board processes.
#   start_boards OUT_DIR BIN_DIR   nodes 1..4 on vcan0/vcan1, stats and logs in OUT_DIR
#   stop_boards                    SIGTERM, then wait (they write their --stats on exit)
start_boards() {
  local out="$1" bin="$2"
  BOARD_PIDS=()
  for n in 1 2 3 4; do
    "$bin/armjoint-board" --node "$n" --stats "$out/board$n.json" 2> "$out/board$n.log" &
    BOARD_PIDS+=($!)
  done
  sleep 1 # the boards bind their sockets before the first sensor frame
}

stop_boards() {
  kill -TERM "${BOARD_PIDS[@]}" 2> /dev/null
  wait "${BOARD_PIDS[@]}" 2> /dev/null
}
