#!/usr/bin/env bash
# Runs the libFuzzer targets (tests/fuzz) for a given time each and reports findings.
# Usage: scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]     (default 600 s; targets: ply obj
#        calibration sequence project omni poses colour image structure). Targets run side by
#        side, one per core.
# Builds build-fuzz/ with clang-14, -fsanitize=fuzzer,address,undefined (LeakSanitizer on). The
# working corpus starts from tests/fuzz/corpus/<target> (the regression inputs ctest replays) and
# grows in build-fuzz/corpus/<target>; a finding is written to build-fuzz/findings/<target>/ and
# the script exits 1. After fixing one, minimise it (fuzz_<target> -minimize_crash=1 FILE) and add
# it to tests/fuzz/corpus/<target>/ so ctest keeps replaying it.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD=${FRINGE_FUZZ_BUILD:-$ROOT/build-fuzz}
seconds=${1:-600}
shift || true
targets=("$@")
if ((${#targets[@]} == 0)); then targets=(ply obj calibration sequence project omni poses colour image structure); fi
[[ $seconds =~ ^[0-9]+$ ]] || { echo "fuzz.sh: SECONDS must be a whole number, got '$seconds'" >&2; exit 2; }

bash "$ROOT/scripts/install-deps.sh" --no-gui --fuzz
export CCACHE_DIR=${CCACHE_DIR:-$HOME/.cache/ccache}
sanitize="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g"
cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_CXX_FLAGS="$sanitize -fsanitize=fuzzer-no-link" -DCMAKE_C_FLAGS="$sanitize" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DBUILD_TESTING=OFF -DFRINGE_BUILD_GUI=OFF -DFRINGE_FUZZ=ON >/dev/null
cmake --build "$BUILD" -j "$(nproc)" --target "${targets[@]/#/fuzz_}"

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
run_one() {
  local t=$1
  local corpus=$BUILD/corpus/$t findings=$BUILD/findings/$t
  mkdir -p "$corpus" "$findings"
  # -rss_limit_mb / -malloc_limit_mb: a loader must stay in bounded memory whatever the header
  # claims; -timeout: and answer within seconds.
  "$BUILD/tests/fuzz/fuzz_$t" "$corpus" "$ROOT/tests/fuzz/corpus/$t" \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 -max_len=65536 \
    -artifact_prefix="$findings/" -print_final_stats=1 >"$BUILD/fuzz_$t.log" 2>&1
}
pids=()
status=0
running=0
for t in "${targets[@]}"; do
  run_one "$t" &
  pids+=("$!:$t")
  running=$((running + 1))
  if ((running >= $(nproc))); then
    wait -n || true
    running=$((running - 1))
  fi
done
wait || true
for t in "${targets[@]}"; do
  log=$BUILD/fuzz_$t.log
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 || true)
  found=$(find "$BUILD/findings/$t" -type f | wc -l)
  printf '%-12s %8s s  %10s runs  %-10s  findings: %d\n' "$t" "$seconds" "$runs" "${cov:-cov: ?}" "$found"
  if ((found > 0)); then
    status=1
    find "$BUILD/findings/$t" -type f | sed 's/^/    /'
    grep -m1 -A3 'ERROR:\|runtime error' "$log" | sed 's/^/    /' || true
  fi
done
exit $status
