#!/usr/bin/env bash
# cppcheck over the firmware C sources, once per numeric backend; any finding fails the test.
# Suppressions, each justified where it is needed, live inline in the sources
# (// cppcheck-suppress <id> with the reason) - none are global.
set -euo pipefail
root="${WB_ROOT:?}"
cppcheck="${CPPCHECK:-cppcheck}"
gen="${WB_GEN_DIR:?generated protocol tables (build/host/gen)}"
srcs=$(find "$root/firmware" -name '*.c' 2>/dev/null | sort)
incs=("-I$gen")
for d in $(find "$root/firmware" -type d); do incs+=("-I$d"); done
# the build-time definitions of firmware/boards/boards.mk
defs=(-DFW_VERSION_MAJOR=0 -DFW_VERSION_MINOR=1 -DFW_VERSION_PATCH=0 -DJOINT_CONTROL_HZ=5000u
      -DJOINT_PWM_HZ=20000u -DJOINT_CAN_NODE_ID=1u -DJOINT_IRQ_PRIO_CTRL=1u)
status=0
for backend in AJC_BACKEND_FIXED AJC_BACKEND_FLOAT; do
  echo "cppcheck: $backend"
  # shellcheck disable=SC2086
  if ! "$cppcheck" --std=c11 --enable=warning,style,performance,portability --inline-suppr \
      --error-exitcode=1 --quiet --suppress=missingIncludeSystem -D"$backend" \
      --library=gnu "${defs[@]}" "${incs[@]}" $srcs; then
    status=1
  fi
done
[[ $status -eq 0 ]] && echo "cppcheck: no findings"
exit $status
