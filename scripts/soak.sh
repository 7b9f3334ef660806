#!/usr/bin/env bash
# Soak: the studio's live preview on the virtual scanner for a while, with its memory sampled.
# Usage: scripts/soak.sh [MINUTES] (default 30). Runs fringe-studio under Xvfb, samples its
# resident memory (VmRSS) and CPU time every 10 s into build/soak.tsv, and reports the growth
# after the first tenth of the run (warm-up: caches, the first decoded sets). Exits 1 when the
# resident memory grew by 5 % or more, or when the preview stopped working (no CPU time used in
# the last minute). A script, not a unit test: it takes half an hour.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
minutes=${1:-30}
[[ $minutes =~ ^[0-9]+$ && $minutes -ge 1 ]] || { echo "soak.sh: MINUTES must be a whole number ≥ 1" >&2; exit 2; }
fringe_build >/dev/null
studio=$FRINGE_BUILD/app/studio/fringe-studio
log=$FRINGE_BUILD/soak.tsv
runtime=$(mktemp -d)
export XDG_RUNTIME_DIR=$runtime QT_QPA_PLATFORM=xcb
# The studio's settings (last device, window state) stay out of the user's own.
export XDG_CONFIG_HOME=$runtime/config
# Its own process group (setsid), so that the studio and Xvfb end with the script.
setsid xvfb-run -a -s "-screen 0 1600x1000x24" "$studio" --device virtual --preset plane500 >"$runtime/studio.log" 2>&1 &
runner=$!
trap 'kill -- -$runner 2>/dev/null; rm -rf "$runtime"' EXIT
pid=""
for _ in $(seq 100); do
  pid=$(pgrep -g "$runner" -f "^$studio" || true)
  [[ -n $pid ]] && break
  sleep 0.1
done
[[ -n $pid ]] || { echo "soak.sh: the studio did not start:"; cat "$runtime/studio.log"; exit 1; }
ticks=$(getconf CLK_TCK)
sample() {  # prints "seconds rss_kb cpu_s"
  local rss cpu
  rss=$(awk '/^VmRSS/ {print $2}' /proc/"$pid"/status 2>/dev/null) || return 1
  cpu=$(awk -v t="$ticks" '{print ($14 + $15) / t}' /proc/"$pid"/stat 2>/dev/null) || return 1
  echo "$SECONDS $rss $cpu"
}
SECONDS=0
echo -e "seconds\trss_kb\tcpu_s" >"$log"
end=$((minutes * 60))
warm=$((end / 10))
base_rss="" peak=0
while ((SECONDS < end)); do
  sleep 10
  s=$(sample) || { echo "soak.sh: the studio exited after $SECONDS s:"; tail -5 "$runtime/studio.log"; exit 1; }
  read -r t rss cpu <<<"$s"
  echo -e "$t\t$rss\t$cpu" >>"$log"
  if [[ -z $base_rss ]] && ((t >= warm)); then base_rss=$rss; fi
  ((rss > peak)) && peak=$rss
done
read -r _ last_rss last_cpu <<<"$(tail -1 "$log")"
cpu_minute_ago=$(awk -v t=$((SECONDS - 70)) 'NR > 1 && $1 <= t {c = $3} END {print c + 0}' "$log")
growth=$(awk -v a="$base_rss" -v b="$last_rss" 'BEGIN {printf "%.2f", 100 * (b - a) / a}')
busy=$(awk -v a="$cpu_minute_ago" -v b="$last_cpu" 'BEGIN {printf "%.1f", b - a}')
echo "soak: ${minutes} min of live preview; RSS after warm-up $((base_rss / 1024)) MB, at the end $((last_rss / 1024)) MB" \
     "(growth ${growth} %, peak $((peak / 1024)) MB); ${busy} CPU s in the last minute; samples in $log"
awk -v g="$growth" 'BEGIN {exit !(g < 5)}' || { echo "soak: memory grew by ${growth} % (limit 5 %)"; exit 1; }
awk -v c="$busy" 'BEGIN {exit !(c > 5)}' || { echo "soak: the preview stopped (no CPU time used)"; exit 1; }
