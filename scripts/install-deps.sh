#!/usr/bin/env bash
# Installs every Debian 12 package Fringe Studio needs to build, run and test.
# Idempotent: when everything is already installed it only checks and exits (well under a second).
# Usage: scripts/install-deps.sh [--no-gui] [--fuzz]   (--no-gui skips Qt6 and Xvfb; --fuzz adds
#        clang-14 and its sanitizer runtimes for scripts/fuzz.sh)
set -euo pipefail

packages=(
  # toolchain; help2man writes the man pages at build time
  build-essential cmake ninja-build ccache pkg-config git help2man
  # core
  libeigen3-dev libopencv-dev libopencv-contrib-dev libceres-dev libpcl-dev
  nlohmann-json3-dev libyaml-dev libexpat1-dev libcli11-dev libspdlog-dev libfmt-dev libtbb-dev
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
fuzz_packages=(clang-14 libclang-rt-14-dev)
gui=1
for arg in "$@"; do
  case $arg in
    --no-gui) gui=0 ;;
    --fuzz) packages+=("${fuzz_packages[@]}") ;;
    *) echo "install-deps: unknown option '$arg' (use --no-gui, --fuzz)" >&2; exit 2 ;;
  esac
done
if ((gui)); then packages+=("${gui_packages[@]}"); fi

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
