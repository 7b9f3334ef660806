#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer, LeakSanitizer on.
# Usage: scripts/sanitize.sh [--no-gui] [ctest args...]   (e.g. -R reliability; --no-gui: core, CLI
#        and their tests only, about a third of the time)
# Builds the `asan` preset into build-asan/ (gcc, -fsanitize=address,undefined, UB is fatal) and
# runs ctest there. Leaks inside system libraries that allocate once per process (fontconfig,
# Mesa, GLib type registrations, X11) are suppressed in tests/sanitizers/lsan.supp; anything in
# Fringe Studio's own code is reported. Not strict_string_checks: libxkbcommon-x11 strndup()s
# unterminated buffers of the right length, which that mode reports as an overflow. The preset
# defines EIGEN_MALLOC_ALREADY_ALIGNED=1: Eigen otherwise switches to its own aligned malloc
# under ASan, while Debian's static libceres.a (not instrumented) uses plain malloc, and a
# matrix allocated on one side and freed on the other looks like a heap overflow.
# Takes about 1 h 20 min on 2 cores (build about 35 min, tests about 45 min; pipeline_test alone
# 14 min), which is why it is not part of .ci/run; `ctest -L sanitize` in the normal build runs this.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$ROOT/scripts/install-deps.sh"
export CCACHE_DIR=${CCACHE_DIR:-$HOME/.cache/ccache}
gui=ON
if [[ ${1:-} == --no-gui ]]; then
  gui=OFF
  shift
fi
cmake --preset asan -S "$ROOT" -DFRINGE_BUILD_GUI=$gui >/dev/null
cmake --build "$ROOT/build-asan" -j "$(nproc)"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$ROOT/tests/sanitizers/lsan.supp:print_suppressions=0
cd "$ROOT/build-asan"
# Not the sanitize label itself (it would start this script again).
exec ctest --output-on-failure -j "$(nproc)" --timeout 1800 -LE sanitize "$@"
