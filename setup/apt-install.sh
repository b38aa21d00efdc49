#!/usr/bin/env bash
# Install the apt packages the package needs, skipping those already installed.
# Uses /opt/ros/noetic when present, Debian's ROS 1 otherwise.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
if [ -f /opt/ros/noetic/setup.bash ]; then list="$here/apt-noetic.txt"; else list="$here/apt-debian12.txt"; fi
mapfile -t wanted < <(grep -vE '^\s*(#|$)' "$list")
missing=()
for pkg in "${wanted[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed' || missing+=("$pkg")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "apt: all ${#wanted[@]} packages from $(basename "$list") already installed"
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "apt: missing ${missing[*]}; run 'make setup' as root (or install them) first" >&2
  exit 1
fi
echo "apt: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q --no-install-recommends "${missing[@]}"
