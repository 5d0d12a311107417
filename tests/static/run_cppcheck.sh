#!/usr/bin/env bash
# cppcheck over the firmware C sources, once per numeric backend; any finding fails the test.
# Suppressions, each justified where it is needed, live inline in the sources
# (// cppcheck-suppress <id> with the reason) - none are global.
set -euo pipefail
root="${WB_ROOT:?}"
cppcheck="${CPPCHECK:-cppcheck}"
srcs=$(find "$root/firmware/core" "$root/firmware/boards" "$root/firmware/ports" -name '*.c' 2>/dev/null | sort)
incs=()
for d in $(find "$root/firmware" -type d); do incs+=("-I$d"); done
status=0
for backend in AJC_BACKEND_FIXED AJC_BACKEND_FLOAT; do
  echo "cppcheck: $backend"
  # shellcheck disable=SC2086
  if ! "$cppcheck" --std=c11 --enable=warning,style,performance,portability --inline-suppr \
      --error-exitcode=1 --quiet --suppress=missingIncludeSystem -D"$backend" \
      --library=gnu "${incs[@]}" $srcs; then
    status=1
  fi
done
[[ $status -eq 0 ]] && echo "cppcheck: no findings"
exit $status
