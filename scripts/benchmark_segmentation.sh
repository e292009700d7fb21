#!/usr/bin/env bash
# Segmentation benchmark: engine time per call as N (correspondences) and M (hypotheses)
# grow, misclassification on synthetic multi-motion frames, and the MotionSegmenter with
# the camera prior. Builds nothing: build the target `segmentation_bench` first, e.g.
#   ninja -C build segmentation_bench
# With ../shared/data and the segmentation_eval target built it also runs the real dev sequences.
# Usage: scripts/benchmark_segmentation.sh [build_dir] [repeats]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-${BUILD_DIR:-$root/build}}"
reps="${2:-3}"
bin="$build/bin/segmentation_bench"
if [[ ! -x "$bin" ]]; then
  echo "benchmark_segmentation.sh: $bin not found; build the segmentation_bench target in $build first" >&2
  exit 1
fi
"$bin" "$reps"
# On the dev sequences when they are there (and segmentation_eval is built): tracker +
# segmentation + object tracking frame by frame, time per call at the N used, objects found.
eval_bin="$build/bin/segmentation_eval"
data="${DYMSLAM_DATA:-$root/../shared/data}"
if [[ -x "$eval_bin" ]]; then
  for s in dev_corridor dev_turntable; do
    [[ -d "$data/$s" ]] || continue
    echo
    echo "== $s (segmentation_eval)"
    "$eval_bin" "$data/$s" 1000 --quiet 2>/dev/null | grep -E "frames, mean N|object tracking|^est " || true
  done
fi
