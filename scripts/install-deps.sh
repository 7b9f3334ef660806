#!/usr/bin/env bash
# Installs every Debian 12 package Fringe Studio needs to build, run and test.
# Idempotent: when everything is already installed it only checks and exits (well under a second).
# Usage: scripts/install-deps.sh [--no-gui]   (--no-gui skips Qt6 and Xvfb)
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build ccache pkg-config git
  # core
  libeigen3-dev libopencv-dev libopencv-contrib-dev libceres-dev libpcl-dev
  nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev libtbb-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # cameras: GenICam through Aravis (optional at build time); network namespaces for its tests
  libaravis-dev aravis-tools iproute2
  # 3D view (VTK without its Qt5 module)
  libvtk9-dev
)
gui_packages=(
  qt6-base-dev qt6-base-dev-tools libqt6opengl6-dev qt6-charts-dev qt6-svg-dev
  libgl1-mesa-dri libglx-mesa0 xvfb xauth
)
if [[ ${1:-} != --no-gui ]]; then packages+=("${gui_packages[@]}"); fi

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null || true)
  [[ $status == installed ]] || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
