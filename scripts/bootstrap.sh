#!/usr/bin/env bash
# Installs the Debian packages kinedex needs (those missing only), then configures and
# builds into build/ (or $KINEDEX_BUILD_DIR). Sourced by scripts/demo.sh and scripts/test.sh.
set -euo pipefail
KINEDEX_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
KINEDEX_BUILD_DIR="${KINEDEX_BUILD_DIR:-$KINEDEX_ROOT/build}"

kinedex_packages=(
  build-essential cmake pkg-config
  libeigen3-dev libfmt-dev nlohmann-json3-dev libcli11-dev libpng-dev zlib1g-dev
  libboost-dev liblo-dev libusb-1.0-0-dev libhidapi-dev
  googletest libgtest-dev libbenchmark-dev librapidcheck-dev
  python3-dev pybind11-dev python3-numpy libcpp-httplib-dev
  librtmidi-dev libjack-jackd2-dev libsimdjson-dev
)

kinedex_install_packages() {
  local missing=()
  for p in "${kinedex_packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "kinedex: installing Debian packages: ${missing[*]}"
  local sudo=()
  if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null; then
      echo "kinedex: not root, using sudo for apt-get"
      sudo=(sudo)
    else
      echo "kinedex: not root and no sudo: install these packages as root: ${missing[*]}" >&2
      exit 1
    fi
  fi
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

# kinedex_build [extra cmake args...]
# The Python module is built for Debian's python3, the one python3-numpy and pybind11-dev
# are for (a python3 earlier on PATH, such as pyenv's, may have neither).
kinedex_build() {
  local python=()
  [ -x /usr/bin/python3 ] && python=(-DPython3_EXECUTABLE=/usr/bin/python3)
  cmake -S "$KINEDEX_ROOT" -B "$KINEDEX_BUILD_DIR" -DCMAKE_BUILD_TYPE="${KINEDEX_BUILD_TYPE:-Release}" "${python[@]}" "$@" >/dev/null
  cmake --build "$KINEDEX_BUILD_DIR" -j"$(nproc)"
}
