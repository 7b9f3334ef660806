#!/usr/bin/env bash
# Screenshots of the studio after a virtual scan (every map tab and the 3D view), under Xvfb.
# Usage: scripts/screenshots.sh [OUT_DIR]   (default docs/screenshots)
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
fringe_build
out=${1:-$FRINGE_ROOT/docs/screenshots}
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d)}
xvfb-run -a -s "-screen 0 1600x1000x24" "$FRINGE_BUILD/app/studio/fringe-studio" --screenshots "$out"
ls -1 "$out"
