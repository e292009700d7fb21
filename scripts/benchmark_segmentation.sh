#!/usr/bin/env bash
# Segmentation benchmark: engine time per call as N (correspondences) and M (hypotheses)
# grow, misclassification on synthetic multi-motion frames, and the MotionSegmenter with
# the camera prior. Builds nothing: build the target `segmentation_bench` first, e.g.
#   ninja -C build segmentation_bench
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
exec "$bin" "$reps"
