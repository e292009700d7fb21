#!/usr/bin/env bash
# Installs DymSLAM's build and run dependencies from Debian's archive
# (the list and tested versions: third_party_configs/debian-packages.txt).
# Usage: sudo scripts/install_deps.sh      (root needed for apt-get)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
list="$here/third_party_configs/debian-packages.txt"

sudo_cmd=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null; then sudo_cmd="sudo"; else
    echo "install_deps.sh: needs root (or sudo) to run apt-get" >&2; exit 1
  fi
fi

mapfile -t pkgs < <(grep -v '^\s*#' "$list" | awk 'NF {print $1}')
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "Installing: ${missing[*]}"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "All ${#pkgs[@]} packages already installed."
fi

# Report versions that differ from the tested ones (information, not an error).
grep -v '^\s*#' "$list" | awk 'NF && $2 != "-" {print $1, $2}' | while read -r p v; do
  have=$(dpkg-query -W -f='${Version}' "$p" 2>/dev/null || echo none)
  [ "$have" = "$v" ] || echo "note: $p is $have (tested with $v)"
done
