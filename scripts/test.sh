#!/usr/bin/env bash
# The README's second command: builds DymSLAM with its tests and runs them (ctest).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/install_deps.sh"
"$here/scripts/build.sh"
cd "$here/build"
ctest --output-on-failure -j "${JOBS:-$(nproc)}" "$@"
