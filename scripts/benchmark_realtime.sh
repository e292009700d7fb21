#!/usr/bin/env bash
# Real-time benchmark (information, not a test): one table of what the 2-core budget asks for
# and where the system stands, with the accuracy beside the speed.
#   - threaded, all stages: frames/s on dev_corridor, dev_turntable and kitti_odom06_first51,
#     per-stage median / p95 (tracking, segmentation, local mapping, dense), camera ATE;
#   - sequential: tracking per frame (median) at 672x376 and 1226x370;
#   - live: dymslam_live against the fake ZED serving dev_loop (240 frames) as 1344x376 YUYV at
#     30 fps: frames processed / dropped, capture-to-pose latencies (median, p95);
#   - LONG=1: the 10-minute run (dev_corridor played forward and backward to 9000 frames,
#     scripts/make_long_sequence.sh): frames/s in the first and the last minute, peak resident
#     memory, static map points at the end (about 11 minutes more).
# Builds nothing: build dymslam_offline, dymslam_live, dymslam_eval and fake_v4l2 first
# (scripts/build.sh). Time it on a quiet machine. Needs python3 and ../shared/data.
# Usage: scripts/benchmark_realtime.sh [OUT_DIR]      (LONG=1 for the long run)
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"
data="${DYMSLAM_DATA:-$root/../shared/data}"
[[ "${1:-}" == -h || "${1:-}" == --help ]] && { sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0; }
out="${1:-$(mktemp -d)}"
for b in bin/dymslam_offline bin/dymslam_live bin/dymslam_eval lib/libfake_v4l2.so; do
  [[ -e "$build/$b" ]] || { echo "benchmark_realtime.sh: $build/$b not found; run scripts/build.sh first" >&2; exit 1; }
done
for s in dev_corridor dev_turntable dev_loop real/kitti_odom06_first51; do
  [[ -d "$data/$s" ]] || { echo "benchmark_realtime.sh: no $data/$s" >&2; exit 1; }
done
mkdir -p "$out"
dev_cfg="$root/third_party_configs/dev_sequences.yaml"
kitti_cfg="$root/third_party_configs/KITTI04-12.yaml"

run() {  # name sequence config [extra args]
  local name="$1" seq="$2" cfg="$3"; shift 3
  "$build/bin/dymslam_offline" -q --sequence "$seq" --config "$cfg" --output "$out/$name" "$@" > "$out/$name.log" 2>&1 ||
    echo "benchmark_realtime.sh: $name failed (see $out/$name.log)" >&2
  "$build/bin/dymslam_eval" -q --json "$out/$name/eval.json" "$seq" "$out/$name" >> "$out/$name.log" 2>&1 || true
}
echo "== threaded runs" >&2
run corridor "$data/dev_corridor" "$dev_cfg"
run turntable "$data/dev_turntable" "$dev_cfg"
run kitti "$data/real/kitti_odom06_first51" "$kitti_cfg"
echo "== sequential tracking" >&2
printf 'System.segmentation: 0\nSystem.local_mapping: 0\nSystem.dense: 0\n' > "$out/tracking_only.yaml"
cat "$dev_cfg" "$out/tracking_only.yaml" > "$out/dev_tracking.yaml"
cat "$kitti_cfg" "$out/tracking_only.yaml" > "$out/kitti_tracking.yaml"
run corridor_track "$data/dev_corridor" "$out/dev_tracking.yaml" --sequential
run kitti_track "$data/real/kitti_odom06_first51" "$out/kitti_tracking.yaml" --sequential

echo "== live (fake ZED, 30 fps)" >&2
loop="$data/dev_loop"
n_loop=$(ls "$loop/image_2" | wc -l)
LD_PRELOAD="$build/lib/libfake_v4l2.so" FAKE_V4L2_DEVICE=/dev/video42 FAKE_V4L2_SEQUENCE="$loop" \
  "$build/bin/dymslam_live" --device /dev/video42 --resolution vga --fps 30 --calib "$loop/calib.txt" \
  --config "$dev_cfg" --output "$out/live" --frames "$n_loop" > "$out/live.log" 2>&1 ||
  echo "benchmark_realtime.sh: live run failed (see $out/live.log)" >&2

if [[ "${LONG:-0}" == 1 ]]; then
  echo "== 10-minute run" >&2
  bash "$root/scripts/make_long_sequence.sh" "$data/dev_corridor" "$out/long_seq" 9000 > /dev/null
  "$build/bin/dymslam_offline" -q --sequence "$out/long_seq" --config "$dev_cfg" --output "$out/long" > "$out/long.log" 2>&1 &
  pid=$!
  t0=$(date +%s.%N)
  : > "$out/long_samples.txt"  # seconds since start, resident kB, frames written
  while kill -0 "$pid" 2>/dev/null; do
    rss=$(awk '/VmRSS/ {print $2}' "/proc/$pid/status" 2>/dev/null || echo 0)
    n=0
    [[ -f "$out/long/camera_tum.txt" ]] && n=$(wc -l < "$out/long/camera_tum.txt")
    echo "$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { print b - a }') ${rss:-0} ${n:-0}" >> "$out/long_samples.txt"
    sleep 5
  done
  wait "$pid" || echo "benchmark_realtime.sh: the long run failed (see $out/long.log)" >&2
fi

python3 - "$out" <<'PY'
import json, os, re, sys
out = sys.argv[1]
def load(p):
    try:
        return json.load(open(p))
    except Exception:
        return None
def stage(t, name, key):
    s = (t or {}).get("stages", {}).get(name)
    return s.get(key) if s else None
def f(v, fmt="%.1f"):
    return "-" if v is None else fmt % v
rows = []
for name, label, need in (("corridor", "threaded, dev_corridor 672x376", 30), ("turntable", "threaded, dev_turntable 672x376", 30),
                          ("kitti", "threaded, kitti_odom06 1226x370", 20)):
    t = load(f"{out}/{name}/timing.json")
    e = load(f"{out}/{name}/eval.json") or {}
    ate = (e.get("camera") or {}).get("ate_rmse_m")
    rows.append((label + " [frames/s]", f((t or {}).get("fps")), f">= {need}", "ATE %s cm" % f(None if ate is None else ate * 100, "%.2f")))
for name, label, need in (("corridor_track", "tracking alone, 672x376 [ms, median]", 5), ("kitti_track", "tracking alone, 1226x370 [ms, median]", 10)):
    t = load(f"{out}/{name}/timing.json")
    rows.append((label, f(stage(t, "track.total", "median_ms")), f"<= {need}", "p95 %s ms" % f(stage(t, "track.total", "p95_ms"))))
live = load(f"{out}/live/summary.json") or {}
lt = load(f"{out}/live/timing.json")
cap = load(f"{out}/live/capture.json") or {}
rows.append(("live 30 fps VGA: processed / dropped", "%s / %s" % (live.get("frames_processed", "-"), live.get("frames_dropped", "-")),
             "240 / 0", "dense skipped %s" % live.get("dense_frames_dropped", "-")))
rows.append(("live: capture -> camera pose [ms]", "%s / %s" % (f(stage(lt, "latency.capture_to_camera_pose", "median_ms")),
             f(stage(lt, "latency.capture_to_camera_pose", "p95_ms"))), "<= 33 / 50", "median / p95"))
rows.append(("live: capture -> pose with objects [ms]", f(stage(lt, "latency.capture_to_pose", "median_ms")), "<= 66", "median"))
if os.path.exists(f"{out}/long_samples.txt"):
    s = [tuple(map(float, l.split())) for l in open(f"{out}/long_samples.txt") if len(l.split()) == 3]
    def rate(a, b):
        pa = min(s, key=lambda r: abs(r[0] - a)); pb = min(s, key=lambda r: abs(r[0] - b))
        return (pb[2] - pa[2]) / (pb[0] - pa[0]) if pb[0] > pa[0] else None
    T = s[-1][0] if s else 0
    first, last = rate(0, 60), rate(T - 60, T)
    rows.append(("10-minute run: frames/s first / last minute", "%s / %s" % (f(first), f(last)), "within 10 %", ""))
    rows.append(("10-minute run: peak resident memory [MB]", f(max(r[1] for r in s) / 1024, "%.0f"), "<= 1536", ""))
    def points(ply):
        if not os.path.exists(ply):
            return "-"
        m = re.search(r"element vertex (\d+)", open(ply, "rb").read(400).decode("latin-1"))
        return m.group(1) if m else "-"
    rows.append(("10-minute run: static map points", points(f"{out}/long/static_map.ply"), "grows with space",
                 "one pass: %s" % points(f"{out}/corridor/static_map.ply")))
print("\n%-46s %18s %14s   %s" % ("figure", "now", "needed", "beside it"))
for r in rows:
    print("%-46s %18s %14s   %s" % r)
print("\nper-stage median / p95 ms (threaded):")
for name in ("corridor", "turntable", "kitti"):
    t = load(f"{out}/{name}/timing.json")
    print("  %-10s" % name + "".join("  %s %s/%s" % (st, f(stage(t, st, "median_ms")), f(stage(t, st, "p95_ms")))
                                     for st in ("track.total", "segmentation", "local_mapping", "dense")))
print(f"\n(outputs in {out})")
PY
