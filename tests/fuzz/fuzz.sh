#!/usr/bin/env bash
# Builds the board fuzzer with clang/libFuzzer (ASan + UBSan) for both backends and runs it.
#   fuzz.sh BUILD_DIR GEN_DIR RUNS   (RUNS executions per backend, from the saved corpus)
# Prints the executions and the outcome per backend; a crash or invariant violation fails.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
out="$1"; gen="$2"; runs="$3"
mkdir -p "$out"
fw="$root/firmware"
srcs=("$root/tests/fuzz/fuzz_board.c" "$fw/app/wb_board.c" "$fw/core/ajc_joint.c"
      "$fw/core/ajc_stiffness.c" "$fw/protocol/wb_codec.c" "$gen/wb_can_gen.c")
for backend in fixed float; do
  exe="$out/fuzz_board_$backend"
  clang -std=c11 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
    -DAJC_BACKEND_${backend^^} -I"$fw/core" -I"$fw/protocol" -I"$fw/app" -I"$gen" \
    "${srcs[@]}" -o "$exe"
  mkdir -p "$root/tests/fuzz/corpus"
  work="$out/corpus_$backend"
  mkdir -p "$work"
  echo "fuzz_board ($backend): $runs runs from the saved corpus"
  "$exe" -runs="$runs" -print_final_stats=1 "$work" "$root/tests/fuzz/corpus" 2> "$out/fuzz_$backend.log" || {
    tail -40 "$out/fuzz_$backend.log"; echo "fuzz_board ($backend): FAILED"; exit 1; }
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$out/fuzz_$backend.log" | sed "s/^/  /"
  echo "fuzz_board ($backend): no crash, no invariant violated"
done
