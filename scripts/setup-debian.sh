#!/usr/bin/env bash
# Installs every build and test dependency of sylva from Debian 12 packages.
# Idempotent and non-interactive: packages already present are left as they are.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git ccache
  libopencv-dev libopencv-contrib-dev
  libeigen3-dev libtbb-dev
  nlohmann-json3-dev libyaml-cpp-dev libcli11-dev
  libsvm-dev libnanoflann-dev
  libgtest-dev libgmock-dev libbenchmark-dev zlib1g-dev
  python3-dev pybind11-dev python3-numpy python3-pytest
  chromium
  clang
  # ROS 1 (Debian's Noetic-era 1.15 packages): the ros/ adapter — sylva bag, map --bag, sylva_ros.
  # libament-index-cpp-dev: rosbag/bag.h includes Debian's (ROS 2) pluginlib, which needs it.
  libroscpp-dev librosbag-dev libmessage-filters-dev libsensor-msgs-dev libstd-msgs-dev libgeometry-msgs-dev
  libament-index-cpp-dev python3-rosmaster
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup-debian: all ${#packages[@]} packages already installed"
  exit 0
fi

sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
echo "setup-debian: installing ${missing[*]}"
$sudo env DEBIAN_FRONTEND=noninteractive apt-get update -qq
$sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
