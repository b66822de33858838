#!/usr/bin/env bash
# Installs what pose6d needs from Debian 12 (bookworm) packages and builds it in ./build.
#   scripts/setup.sh          build dependencies, then configure and build (Release)
#   scripts/setup.sh --bench  also the peers the comparison scripts run against (Open3D, PCL)
# Uses sudo when not run as root. Packages already installed are not fetched again.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake pkg-config libeigen3-dev libopencv-dev libnanoflann-dev libcli11-dev
          nlohmann-json3-dev libgtest-dev libgmock-dev libbenchmark-dev
          python3 python3-dev pybind11-dev python3-numpy python3-pytest python3-open3d  # the Python module and its tests
          python3-dask python3-distributed  # pose6d.dask and its test
          libtorch-dev  # the learn stage (PointNet, CPU libtorch 1.13)
          # pose6d_node (ros1/, docs/ros.md): Debian's ROS 1 development packages and the master its tests start
          libroscpp-dev libtf2-ros-dev libmessage-filters-dev libsensor-msgs-dev libgeometry-msgs-dev
          libvisualization-msgs-dev libstd-msgs-dev python3-rosmaster python3-roslaunch
          libnodeletlib-dev libnodeletlib-tools)  # the nodelet pose6d/PoseNodelet and the loader its test runs
if [[ "${1:-}" == "--bench" ]]; then
  packages+=(libpcl-dev)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if (( ${#missing[@]} > 0 )); then
  sudo=""
  [[ "$(id -u)" -ne 0 ]] && sudo="sudo"
  echo "setup: installing ${missing[*]}"
  $sudo apt-get update -q
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
