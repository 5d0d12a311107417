#!/usr/bin/env bash
# One idempotent set-up step for every entry point (make, make test, make hil, .ci/run).
# Installs the Debian packages and the project-local Python venv the project needs.
# Quick when nothing is missing: it asks dpkg which packages are absent and compares a stamp of
# the Python requirements before touching the network.
#   tools/setup.sh           what every entry point needs
#   tools/setup.sh --tests   also what only the tests need (make test): the browser of the Rerun
#                            web-viewer test (Debian's chromium and chromium-driver, ~90 MB)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${here}/.venv"
req="${here}/tools/requirements.txt"

debs=(
  # host build
  build-essential cmake ninja-build pkg-config libgtest-dev
  # firmware: Cortex-M cross toolchain and the on-target test machine
  gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm
  # vcan guest (kernels without CAN) and CAN tooling
  qemu-system-x86 busybox-static cpio kmod can-utils iproute2
  # host libraries
  libeigen3-dev libode-dev libnlopt-cxx-dev libnlopt-dev liblcm-dev liblcm-bin libglib2.0-dev
  liburdfdom-dev
  # JSON and command-line parsing of the host programs
  nlohmann-json3-dev libcli11-dev
  # quality gates: static analysis, instruction counts, fuzzing
  cppcheck valgrind clang libclang-rt-14-dev
  # lcm-spy (make spy): a JDK for the Java LCM types, a JRE with AWT's X11 part (the headless
  # one has none), and the spy test's virtual display, window search and screenshot
  default-jdk-headless default-jre xvfb xdotool imagemagick x11-utils
  # python venv
  python3-venv python3-dev
)

if [[ "${1:-}" == "--tests" ]]; then
  # kept out of the other entry points' set-up (make hil stays light): only the tests use them
  debs+=(chromium chromium-driver)
elif (($#)); then
  echo "setup: unknown option '$1' (tools/setup.sh [--tests])" >&2
  exit 2
fi

missing=()
for p in "${debs[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]})); then
  echo "setup: installing Debian packages: ${missing[*]}"
  sudo_cmd=""
  if [[ $(id -u) -ne 0 ]]; then sudo_cmd="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo_cmd apt-get update -q
  $sudo_cmd apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "setup: Debian packages present"
fi

# Python: a venv local to the checkout, rebuilt only when requirements.txt changes.
py="${PYTHON:-python3}"
stamp="${venv}/.requirements.sha256"
want="$(sha256sum "$req" | cut -d' ' -f1)"
if [[ ! -x "${venv}/bin/python" ]]; then
  echo "setup: creating ${venv}"
  "$py" -m venv "$venv"
fi
if [[ ! -f "$stamp" ]] || [[ "$(cat "$stamp")" != "$want" ]]; then
  echo "setup: installing Python packages from tools/requirements.txt"
  "${venv}/bin/python" -m pip install -q --upgrade pip
  "${venv}/bin/python" -m pip install -q -r "$req"
  echo "$want" > "$stamp"
else
  echo "setup: Python venv up to date"
fi
