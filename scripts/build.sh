#!/usr/bin/env bash
# Configures (Release, Ninja) and builds DymSLAM into build/ (programs in build/bin/).
# Usage: scripts/build.sh [target...]      (no target: everything, tests included)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
jobs="${JOBS:-$(nproc)}"
[ -f "$here/build/build.ninja" ] || cmake -S "$here" -B "$here/build" -G Ninja -DCMAKE_BUILD_TYPE=Release
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build "$here/build" -j "$jobs" "${targets[@]}"
