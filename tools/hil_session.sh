#!/usr/bin/env bash
# The scripted HIL session over vcan: four armjoint-board processes, the scripted master and
# plant stand-in (tests/vcan/hil_master.c), candump of both buses; inside tools/vcan/vcan-run
# (a QEMU guest where the kernel has no CAN). Writes OUT_DIR (default build/hil/<time>) with
# master.log, board<N>.json/.log and candump.log, and prints the decoded frame summary.
#   tools/hil_session.sh [OUT_DIR]        (make hil-script runs it after building)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then
  sed -n '2,6p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
out="${1:-$root/build/hil/$(date +%Y%m%d-%H%M%S)}"
if [[ -e "$out" && -n "$(ls -A "$out" 2>/dev/null)" ]]; then
  echo "hil_session: $out exists and is not empty; choose another directory" >&2
  exit 2
fi
mkdir -p "$out"
bin="$root/build/host/bin"
for b in armjoint-board hil_master; do
  [[ -x "$bin/$b" ]] || { echo "hil_session: $bin/$b missing: run make first" >&2; exit 2; }
done
echo "hil_session: 4 boards + scripted master over vcan0/vcan1, results in $out"
rc=0
"$root/tools/vcan/vcan-run" --timeout 600 -- "$root/tests/vcan/run_hil.sh" "$out" "$bin" || rc=$?
cat "$out/master.log" 2>/dev/null || true
"$root/.venv/bin/python" "$root/tools/candump_decode.py" "$out/candump.log" | tail -4 || true
echo "hil_session: $( ((rc == 0)) && echo passed || echo "FAILED (status $rc)"); results in $out"
exit $rc
