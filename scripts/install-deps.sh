#!/usr/bin/env bash
# Installs exactly the Debian 12 packages xsect needs that are missing (idempotent; quiet
# when all is there). Run as root (or with sudo available).
set -euo pipefail
PKGS=(build-essential cmake pkg-config
      libcgal-dev libgmp-dev libmpfr-dev libboost-dev libeigen3-dev libtbb-dev libjemalloc-dev
      nlohmann-json3-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev
      libvtk9-dev libinsighttoolkit5-dev
      libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
      xvfb xauth)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "xsect: installing ${#missing[@]} missing Debian packages: ${missing[*]}" >&2
SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
