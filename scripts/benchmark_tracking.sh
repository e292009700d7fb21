#!/usr/bin/env bash
# Benchmark (information, not a test): per-stage time per frame and frames/s of
# dymslam_offline on the dev sequences, threaded and sequential, plus accuracy
# from dymslam_eval. Usage: scripts/benchmark_tracking.sh [DATA_DIR] [OUT_DIR]
# CONFIG=settings.yaml overrides the default settings, which turn dense fusion off
# (System.dense: 0) so that the figures are those of tracking, segmentation and local
# mapping; CONFIG=none runs the full system.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
data="${1:-$here/../shared/data}"
out="${2:-$here/build/bench}"
bin="$here/build/bin"
[ -x "$bin/dymslam_offline" ] || { echo "build first: scripts/build.sh" >&2; exit 1; }
mkdir -p "$out"
config="${CONFIG:-$out/benchmark_tracking.yaml}"
if [ -z "${CONFIG:-}" ]; then printf '%%YAML:1.0\nSystem.dense: 0\n' > "$config"; fi
cfg_flag=(--config "$config"); [ "$config" = none ] && cfg_flag=()
for seq in dev_corridor dev_turntable; do
  [ -d "$data/$seq" ] || { echo "skip $seq (not in $data)"; continue; }
  for mode in threaded sequential; do
    flag=""; [ "$mode" = sequential ] && flag="--sequential"
    run="$out/$seq-$mode"
    "$bin/dymslam_offline" --sequence "$data/$seq" --output "$run" $flag "${cfg_flag[@]}" -q 2>"$run.log" || true
    "$bin/dymslam_eval" "$data/$seq" "$run" --json "$run/eval.json" >/dev/null 2>&1 || true
    python3 - "$seq" "$mode" "$run" <<'PY'
import json, sys
seq, mode, run = sys.argv[1:4]
t = json.load(open(run + "/timing.json"))
try:
    e = json.load(open(run + "/eval.json"))["camera"]
    acc = "ATE %.2f cm, rot %.3f deg, RPE rot %.4f deg" % (e["ate_rmse_m"] * 100, e["rot_rmse_deg"], e["rpe_rot_rmse_deg"])
except Exception as ex:
    acc = "no eval (%s)" % ex
print("%-14s %-10s %6.1f frames/s  %s" % (seq, mode, t["fps"], acc))
for name, s in t["stages"].items():
    print("    %-18s median %7.2f ms  p95 %7.2f ms  mean %7.2f ms  (n=%d)" % (name, s["median_ms"], s["p95_ms"], s["mean_ms"], s["count"]))
PY
  done
done
