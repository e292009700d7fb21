#!/usr/bin/env bash
# Soak test (a script, not in ctest): dymslam_live for DURATION seconds (default 600) against the
# fake ZED (build/lib/libfake_v4l2.so) looping a dev sequence at 30 fps VGA, with faults injected:
# an errored buffer (EIO) every 97 frames, a 300 ms sensor stall every 211 frames (shorter than
# the 3 s stall timeout), a slow consumer (two CPU burners) through the middle fifth of the run,
# and the camera unplugged at the end. Prints resident memory every 30 s and at the end: frames
# delivered / processed / dropped, RSS first / peak / last and its growth, and whether every
# output file is valid (exit status 1 for the unplug, trajectories parse, reports are JSON, the
# PLY's size matches its header).
# Usage: scripts/soak_live.sh [DURATION_S] [OUT_DIR]   (BUILD_DIR=..., SEQ=... to override)
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
B="${BUILD_DIR:-$root/build}"
SEQ="${SEQ:-$root/../shared/data/dev_corridor}"
[ -d "$SEQ" ] || SEQ="$root/Examples/data/corridor_short"
DURATION="${1:-600}"
O="${2:-/tmp/dymslam_soak}"
case "$DURATION" in ''|*[!0-9]*) echo "soak_live.sh: DURATION must be whole seconds" >&2; exit 2 ;; esac
for f in "$B/bin/dymslam_live" "$B/lib/libfake_v4l2.so"; do
  [ -e "$f" ] || { echo "soak_live.sh: $f not found; build first (scripts/build.sh)" >&2; exit 2; }
done
command -v python3 >/dev/null || { echo "soak_live.sh: needs python3" >&2; exit 2; }
rm -rf "$O"; mkdir -p "$O"
frames=$((DURATION * 30))
echo "soak: $DURATION s live from the fake ZED ($SEQ looped), EIO every 97, 300 ms stall every 211, unplug after $frames frames"
LD_PRELOAD="$B/lib/libfake_v4l2.so" FAKE_V4L2_DEVICE=/dev/video42 FAKE_V4L2_SEQUENCE="$SEQ" FAKE_V4L2_LOOP=1 \
  FAKE_V4L2_EIO_EVERY=97 FAKE_V4L2_STALL_EVERY=211 FAKE_V4L2_STALL_MS=300 FAKE_V4L2_UNPLUG_AFTER=$frames \
  "$B/bin/dymslam_live" --device /dev/video42 --resolution vga --fps 30 --calib "$SEQ/calib.txt" \
  --output "$O/live" -q 2> "$O/live.log" &
pid=$!
rss_log="$O/rss.txt"; : > "$rss_log"
t0=$(date +%s); burners=()
while kill -0 $pid 2>/dev/null; do
  t=$(( $(date +%s) - t0 ))
  rss=$(awk '/VmRSS/ {print $2}' /proc/$pid/status 2>/dev/null)
  [ -n "$rss" ] && echo "$t $rss" >> "$rss_log"
  [ $((t % 30)) -eq 0 ] && [ -n "$rss" ] && echo "  t=${t}s RSS $((rss / 1024)) MB"
  if [ ${#burners[@]} -eq 0 ] && [ $t -ge $((DURATION * 2 / 5)) ] && [ $t -lt $((DURATION * 3 / 5)) ]; then
    for i in 1 2; do (timeout $((DURATION / 5)) sh -c 'while :; do :; done') & burners+=($!); done
    echo "  t=${t}s slow consumer: two CPU burners for $((DURATION / 5)) s"
  fi
  sleep 1
done
wait $pid; rc=$?
for b in "${burners[@]}"; do kill "$b" 2>/dev/null; done
echo "dymslam_live exit $rc (1 expected: the camera was unplugged)"
tail -3 "$O/live.log"
python3 - "$O/live" "$rss_log" "$rc" <<'PY'
import json, os, sys
out, rss_path, rc = sys.argv[1], sys.argv[2], int(sys.argv[3])
ok = rc == 1
def check(name, good, detail=""):
    global ok
    ok &= bool(good)
    print(f"  {'ok ' if good else 'BAD'} {name} {detail}")
for rep in ("summary.json", "timing.json", "capture.json"):
    p = os.path.join(out, rep)
    try:
        j = json.load(open(p)); check(rep, True)
    except Exception as e:
        check(rep, False, str(e)); j = {}
    if rep == "summary.json" and j:
        print("     frames", {k: v for k, v in j.items() if k.startswith("frames") or k in ("keyframes_fused", "dense_skipped")})
for traj in ("camera_tum.txt",):
    p = os.path.join(out, traj)
    try:
        rows = [l.split() for l in open(p) if l.strip() and not l.startswith("#")]
        bad = [r for r in rows if len(r) != 8 or any(x.lower() in ("nan", "inf") for x in r)]
        [[float(x) for x in r] for r in rows]
        check(traj, rows and not bad, f"{len(rows)} poses")
    except Exception as e:
        check(traj, False, str(e))
p = os.path.join(out, "static_map.ply")
if os.path.exists(p):
    head = open(p, "rb").read(512).split(b"end_header\n")[0].decode(errors="replace")
    n = int([l for l in head.splitlines() if l.startswith("element vertex")][0].split()[2])
    size = os.path.getsize(p); body = size - (len(head) + len("end_header\n"))
    check("static_map.ply", body == n * 15, f"{n} points, {size} bytes")
else:
    check("static_map.ply", False, "missing")
rss = [tuple(map(int, l.split())) for l in open(rss_path) if l.strip()]
if rss:
    first = next((r for t, r in rss if t >= 30), rss[0][1]); last = rss[-1][1]; peak = max(r for _, r in rss)
    print(f"  RSS after 30 s {first // 1024} MB, peak {peak // 1024} MB, last {last // 1024} MB, growth {(last - first) // 1024} MB")
print("soak:", "all outputs valid" if ok else "PROBLEMS (see above)")
sys.exit(0 if ok else 1)
PY
