#!/usr/bin/env bash
# Builds the PIL board's SLCAN fuzzer (fuzz_slcan.c) with clang/libFuzzer (ASan + UBSan) for
# both backends and runs it.
#   fuzz_slcan.sh BUILD_DIR GEN_DIR RUNS   (RUNS executions per backend, from the saved corpus)
# Prints the executions and the outcome per backend; a crash or invariant violation fails.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
out="$1"; gen="$2"; runs="$3"
mkdir -p "$out"
fw="$root/firmware"
srcs=("$root/tests/fuzz/fuzz_slcan.c" "$fw/ports/qemu/pil_node.c" "$fw/ports/qemu/wb_slcan.c"
      "$fw/app/wb_board.c" "$fw/app/wb_board_io.c" "$fw/core/ajc_joint.c"
      "$fw/core/ajc_stiffness.c" "$fw/protocol/wb_codec.c" "$gen/wb_can_gen.c")
for backend in fixed float; do
  exe="$out/fuzz_slcan_$backend"
  clang -std=c11 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
    -DAJC_BACKEND_${backend^^} -I"$fw/core" -I"$fw/protocol" -I"$fw/app" -I"$fw/hal" \
    -I"$fw/ports/qemu" -I"$gen" "${srcs[@]}" -o "$exe"
  work="$out/corpus_slcan_$backend"
  mkdir -p "$work"
  echo "fuzz_slcan ($backend): $runs runs from the saved corpus"
  "$exe" -runs="$runs" -print_final_stats=1 "$work" "$root/tests/fuzz/corpus_slcan" \
    2> "$out/fuzz_slcan_$backend.log" || {
    tail -40 "$out/fuzz_slcan_$backend.log"; echo "fuzz_slcan ($backend): FAILED"; exit 1; }
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$out/fuzz_slcan_$backend.log" \
    | sed "s/^/  /"
  echo "fuzz_slcan ($backend): no crash, no invariant violated"
done
