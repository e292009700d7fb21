#!/usr/bin/env bash
# Robustness benchmark: the whole system (sequential, deterministic) on the dev sequences
# with several segmentation seeds (Segmentation.seed: the engine's random samples), scored
# by dymslam_eval. One seed's figures can be luck; the spread over seeds is what a sequence
# we do not have is likely to show. Prints per seed and object: tracked fraction, position
# and rotation RMSE, mask IoU, feature-label precision, false objects; then min and mean.
# Builds nothing: build dymslam_offline and dymslam_eval first (scripts/build.sh). Needs python3.
# Usage: scripts/benchmark_seeds.sh [--seeds "4242 1 2 3 4 5"] [--jobs N] [--set "Key: value"]...
#                                   [sequence_dir...]   (default: ../shared/data/dev_corridor, dev_turntable)
#   e.g. scripts/benchmark_seeds.sh --set "Tracker.focus_cell_px: 12" ../shared/data/dev_turntable
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"
seeds="4242 1 2 3 4 5"
jobs="${JOBS:-$(nproc)}"
sets=()
seqs=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seeds) seeds="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --set) sets+=("$2"); shift 2 ;;
    -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) seqs+=("$1"); shift ;;
  esac
done
data="${DYMSLAM_DATA:-$root/../shared/data}"
[[ ${#seqs[@]} -gt 0 ]] || seqs=("$data/dev_corridor" "$data/dev_turntable")
for b in dymslam_offline dymslam_eval; do
  if [[ ! -x "$build/bin/$b" ]]; then
    echo "benchmark_seeds.sh: $build/bin/$b not found; run scripts/build.sh first" >&2
    exit 1
  fi
done
config="$root/third_party_configs/dev_sequences.yaml"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

run_one() {  # sequence seed
  local seq="$1" seed="$2" name
  name="$(basename "$seq")_$seed"
  cp "$config" "$out/$name.yaml"
  echo "Segmentation.seed: $seed" >> "$out/$name.yaml"
  for kv in "${sets[@]}"; do echo "$kv" >> "$out/$name.yaml"; done
  if "$build/bin/dymslam_offline" --sequential -q --sequence "$seq" --config "$out/$name.yaml" \
       --output "$out/$name" > "$out/$name.log" 2>&1 &&
     "$build/bin/dymslam_eval" -q --json "$out/$name.json" "$seq" "$out/$name" >> "$out/$name.log" 2>&1; then
    :
  else
    echo "benchmark_seeds.sh: $name failed (last lines of its log):" >&2
    tail -3 "$out/$name.log" >&2
  fi
}

for seq in "${seqs[@]}"; do
  [[ -d "$seq" ]] || { echo "benchmark_seeds.sh: no sequence '$seq'" >&2; exit 1; }
  running=0
  for seed in $seeds; do
    run_one "$seq" "$seed" &
    running=$((running + 1))
    if [[ $running -ge $jobs ]]; then wait -n || true; running=$((running - 1)); fi
  done
  wait
done

echo "settings: ${sets[*]:-(defaults)}; seeds: $seeds"
python3 - "$out" "$seeds" "${seqs[@]}" <<'PY'
import json, os, statistics, sys
out, seeds, seqs = sys.argv[1], sys.argv[2].split(), sys.argv[3:]
def f(v, scale=1.0, fmt="%.3f"):
    return "-" if v is None else fmt % (v * scale)
for seq in seqs:
    name = os.path.basename(seq.rstrip("/"))
    runs = {}
    for s in seeds:
        p = os.path.join(out, f"{name}_{s}.json")
        if os.path.exists(p):
            runs[s] = json.load(open(p))
    print(f"\n== {name} ({len(runs)} of {len(seeds)} seeds scored)")
    if not runs:
        continue
    gids = sorted({g for j in runs.values() for g in j["objects"]}, key=int)
    print("  %-6s %-6s %8s %8s %8s %7s %7s" % ("object", "seed", "tracked", "pos[cm]", "rot[deg]", "IoU", "f.prec"))
    for g in gids:
        tr, iou = [], []
        for s, j in runs.items():
            o = j["objects"].get(g, {})
            tr.append(o.get("tracked_fraction") or 0.0)
            iou.append(o.get("mask_iou_mean") or 0.0)
            print("  %-6s %-6s %8s %8s %8s %7s %7s" % (g, s, f(o.get("tracked_fraction")), f(o.get("pos_rmse_m"), 100, "%.1f"),
                  f(o.get("rot_rmse_deg"), 1, "%.1f"), f(o.get("mask_iou_mean")), f(o.get("feature_precision"), 1, "%.2f")))
        print("  %-6s %-6s %8s %8s %8s %7s" % (g, "min", "%.3f" % min(tr), "", "", "%.3f" % min(iou)))
        print("  %-6s %-6s %8s %8s %8s %7s" % (g, "mean", "%.3f" % statistics.mean(tr), "", "", "%.3f" % statistics.mean(iou)))
    false = {s: len(j["false_objects"]) for s, j in runs.items()}
    print("  false objects per seed:", " ".join(f"{s}:{n}" for s, n in false.items()),
          f"(runs with any: {sum(1 for n in false.values() if n)})")
PY
