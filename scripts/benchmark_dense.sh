#!/usr/bin/env bash
# Dense-stage benchmark: per keyframe dense matching / SLIC / label assignment / fusion (ms)
# at 672x376, static-map size (points, MB), SGBM accuracy, ghosts, mask IoU with/without the
# projected-mask rule. Times are thread CPU time (robust to other load; DYMSLAM_WALL_CLOCK=1: wall).
# Usage: scripts/benchmark_dense.sh [sequence_dir] [extra dense_benchmark args]
#   e.g. scripts/benchmark_dense.sh /work/shared/data/dev_turntable --set slic_iterations=5 --out /tmp/dense
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${DYMSLAM_BUILD_DIR:-$root/build-dense}"
seq="${1:-$root/../shared/data/dev_corridor}"
shift || true
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
ninja -C "$build" dense_benchmark >/dev/null
exec "$build/bin/dense_benchmark" "$seq" "$@"
