#!/usr/bin/env bash
# Dense-stage benchmark: per keyframe dense matching / SLIC / label assignment / fusion (ms)
# at 672x376, static-map size (points, MB), SGBM accuracy, ghosts, mask IoU with/without the
# projected-mask rule. Times are thread CPU time (robust to other load; DYMSLAM_WALL_CLOCK=1: wall).
# Then the dense stage inside the whole pipeline (a sequential dymslam_offline run, wall ms per
# keyframe: stereo, labels, motion check, fusion; per frame: labels between keyframes).
# Usage: scripts/benchmark_dense.sh [sequence_dir] [extra dense_benchmark args]
#   e.g. scripts/benchmark_dense.sh /work/shared/data/dev_turntable --set slic_iterations=5 --out /tmp/dense
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${DYMSLAM_BUILD_DIR:-$root/build-dense}"
seq="${1:-$root/../shared/data/dev_corridor}"
shift || true
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
ninja -C "$build" dense_benchmark dymslam_offline >/dev/null
"$build/bin/dense_benchmark" "$seq" "$@"
echo
echo "dense stage in the pipeline (sequential run of $(basename "$seq")):"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
"$build/bin/dymslam_offline" --sequential --sequence "$seq" --output "$out/run" 2>&1 >/dev/null |
  grep -E '^(stage|dense)' || true
