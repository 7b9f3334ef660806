#!/usr/bin/env bash
# Quick start 1: set up, build and run the studio on the virtual scanner.
# With a display and a GUI build it opens Fringe Studio; otherwise it runs the same scan headless
# and writes scan.ply (in the current folder) with a one-line summary.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
# Only what it runs (the target studio-run: the CLI and the studio), not the tests or benchmarks.
FRINGE_TARGETS=studio-run fringe_build
gui="$FRINGE_BUILD/app/studio/fringe-studio"
if [[ -n ${DISPLAY:-}${WAYLAND_DISPLAY:-} && -x $gui ]]; then
  exec "$gui" --device virtual --preset plane500
fi
exec "$FRINGE_BUILD/app/fringe/fringe" scan --device virtual --preset plane500 --out scan.ply
