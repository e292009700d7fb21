#!/usr/bin/env bash
# The README's first command: installs the dependencies, builds, and runs the
# main job (dymslam_offline) on the short sequence shipped in Examples/data.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/install_deps.sh"
"$here/scripts/build.sh" dymslam_offline dymslam_eval_app
seq="$here/Examples/data/corridor_short"
out="$here/build/runs/corridor_short"
"$here/build/bin/dymslam_offline" --sequence "$seq" --output "$out"
"$here/build/bin/dymslam_eval" "$seq" "$out" --json "$out/eval.json" --plot "$out/eval.png"
echo
echo "Results are in $out:"
ls -1 "$out"
