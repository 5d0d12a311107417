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
  # the boards bind their sockets before the first sensor frame: each says so on stderr once
  # its sockets are open (a fixed sleep lost that race under TCG on a loaded machine)
  for n in 1 2 3 4; do wait_board_up "$out/board$n.log"; done
}

# wait_board_up LOG: until the board's first line is in LOG (at most 120 s)
wait_board_up() {
  local i
  for i in $(seq 1 1200); do
    [[ -s "$1" ]] && return 0
    sleep 0.1
  done
  echo "boards.sh: no board came up (nothing in $1 after 120 s)" >&2
  return 1
}

stop_boards() {
  kill -TERM "${BOARD_PIDS[@]}" 2> /dev/null
  wait "${BOARD_PIDS[@]}" 2> /dev/null
}
