#!/usr/bin/env bash
# Quick start 2: set up, build and run the whole test suite (ctest prints its summary).
# Extra arguments go to ctest, e.g. scripts/test.sh -L unit
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
fringe_build -DBUILD_TESTING=ON
cd "$FRINGE_BUILD"
# The sanitizer run (label sanitize: the suite again under ASan/UBSan/LSan) only when asked for.
exclude=(-LE sanitize)
for a in "$@"; do [[ $a == sanitize ]] && exclude=(); done
exec ctest --output-on-failure -j "$(nproc)" --timeout 600 "${exclude[@]}" "$@"
