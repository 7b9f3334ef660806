# Shared by scripts/studio.sh and scripts/test.sh: install dependencies, configure, build.
# Usage: source scripts/common.sh; fringe_build [extra cmake args...]
set -euo pipefail
FRINGE_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
FRINGE_BUILD=${FRINGE_BUILD:-$FRINGE_ROOT/build}

# FRINGE_TARGETS (optional): only these targets (space-separated), e.g. what studio.sh runs.
fringe_build() {
  bash "$FRINGE_ROOT/scripts/install-deps.sh"
  export CCACHE_DIR=${CCACHE_DIR:-$HOME/.cache/ccache}
  local jobs targets=()
  jobs=$(nproc)
  for t in ${FRINGE_TARGETS:-}; do targets+=(--target "$t"); done
  cmake -S "$FRINGE_ROOT" -B "$FRINGE_BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
  cmake --build "$FRINGE_BUILD" -j "$jobs" "${targets[@]}"
}
