#!/usr/bin/env bash
# Makes a long sequence for the long-run benchmark without copying images: a KITTI-layout
# directory whose image_2/image_3 (or image_0/image_1) entries are symbolic links to the frames
# of SEQUENCE played forward, backward, forward... (ping-pong, the turning frames not repeated)
# up to N frames, with times.txt at the sequence's frame rate, calib.txt copied and poses.txt
# (ground truth: the camera's poses in the same order) when the sequence has one.
# Usage: scripts/make_long_sequence.sh SEQUENCE OUT_DIR [N]   (N: 9000, 10 minutes at 15 Hz)
set -euo pipefail
if [[ $# -lt 2 || "$1" == -h || "$1" == --help ]]; then
  sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'
  [[ $# -ge 2 ]] && exit 0 || exit 2
fi
src="$(cd "$1" && pwd)" || { echo "make_long_sequence.sh: no sequence '$1'" >&2; exit 2; }
out="$2"
n="${3:-9000}"
[[ "$n" =~ ^[0-9]+$ && "$n" -ge 1 ]] || { echo "make_long_sequence.sh: N must be a positive integer, not '$n'" >&2; exit 2; }
cams=()
for c in image_2 image_3 image_0 image_1; do [[ -d "$src/$c" ]] && cams+=("$c"); done
[[ ${#cams[@]} -ge 2 ]] || { echo "make_long_sequence.sh: '$src' has no image_2/image_3 or image_0/image_1" >&2; exit 2; }
[[ -f "$src/calib.txt" && -f "$src/times.txt" ]] || { echo "make_long_sequence.sh: '$src' lacks calib.txt or times.txt" >&2; exit 2; }
mapfile -t names < <(cd "$src/${cams[0]}" && ls | sort)
m=${#names[@]}
[[ $m -ge 2 ]] || { echo "make_long_sequence.sh: '$src' has fewer than 2 frames" >&2; exit 2; }
mapfile -t times < "$src/times.txt"
dt=$(awk -v a="${times[0]}" -v b="${times[$((m - 1))]}" -v m="$m" 'BEGIN { printf "%.9f", (b - a) / (m - 1) }')
poses=()
[[ -f "$src/poses.txt" ]] && mapfile -t poses < "$src/poses.txt"

rm -rf "$out"
mkdir -p "$out"
for c in "${cams[@]}"; do mkdir -p "$out/$c"; done
cp "$src/calib.txt" "$out/"
ext="${names[0]##*.}"
period=$((2 * (m - 1)))
[[ ${#poses[@]} -eq $m ]] && : > "$out/poses.txt"
for ((i = 0; i < n; i++)); do
  k=$((i % period))
  [[ $k -ge $m ]] && k=$((period - k))
  dst=$(printf "%06d.%s" "$i" "$ext")
  for c in "${cams[@]}"; do ln -s "$src/$c/${names[$k]}" "$out/$c/$dst"; done
  [[ ${#poses[@]} -eq $m ]] && echo "${poses[$k]}" >> "$out/poses.txt"
done
awk -v n="$n" -v dt="$dt" 'BEGIN { for (i = 0; i < n; i++) printf "%.6f\n", i * dt }' > "$out/times.txt"
echo "make_long_sequence.sh: $n frames ($(awk -v n="$n" -v dt="$dt" 'BEGIN { printf "%.0f", n * dt }') s) of $src in $out"
