#!/bin/bash
# Figures: dymslam_live vs the fake ZED serving a sequence (default dev_corridor) as 1344x376 YUYV at 30 fps.
set -u
B=${B:-$(cd "$(dirname "$0")/.." && pwd)/build}  # build dir with dymslam_live, dymslam_offline, dymslam_eval, lib/libfake_v4l2.so
SEQ=${SEQ:-$(cd "$(dirname "$0")/.." && pwd)/../shared/data/dev_corridor}
O=${O:-/tmp/live_fig}
N=$(ls $SEQ/image_2 | wc -l)
rm -rf $O; mkdir -p $O
export LD_PRELOAD=$B/lib/libfake_v4l2.so FAKE_V4L2_DEVICE=/dev/video42 FAKE_V4L2_SEQUENCE=$SEQ
$B/bin/dymslam_live --device /dev/video42 --resolution vga --fps 30 --calib $SEQ/calib.txt --output $O/live --frames $N ${CONFIG:+--config $CONFIG} 2> $O/live.log
echo "live rc=$?"; unset LD_PRELOAD
tail -6 $O/live.log
$B/bin/dymslam_offline --sequence $SEQ --output $O/off --sequential -q 2> $O/off.log; echo "offline rc=$?"
# live stamps (CLOCK_MONOTONIC) -> sequence times via the camera index
mkdir -p $O/live_seq $O/off_gt
awk 'NR==FNR{t[NR-1]=$1; next} FILENAME==ARGV[2]{ if($1!~/^#/) idx[$2]=$1; next} { i=idx[$1]; $1=sprintf("%.9f", t[i]); print }' \
  $SEQ/times.txt $O/live/capture_frames.txt $O/live/camera_tum.txt > $O/live_seq/camera_tum.txt
cp $SEQ/times.txt $O/off_gt/times.txt; cp $O/off/camera_kitti.txt $O/off_gt/poses.txt
echo "== live vs offline"; $B/bin/dymslam_eval $O/off_gt $O/live_seq 2>&1 | grep -iE "ate|matched|path" | head -5
echo "== live vs GT"; $B/bin/dymslam_eval $SEQ $O/live_seq 2>&1 | grep -iE "ate|matched" | head -3
echo "== offline vs GT"; $B/bin/dymslam_eval $SEQ $O/off 2>&1 | grep -iE "ate|matched" | head -3
cat $O/live/capture.json
