#!/usr/bin/env bash
# Installs every Debian 12 package h2rat needs to build, test and train. Idempotent; run as root.
# Only Debian packages: nothing is fetched from elsewhere here (the VGG16 trunk is obtained separately by
# third_party_weights/get-vgg16-trunk.sh, which uses pip only to download one pinned wheel).
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive

packages=(
  # build
  build-essential cmake ninja-build pkg-config git ca-certificates
  # engine
  libeigen3-dev nlohmann-json3-dev libopencv-dev libdnnl-dev
  # simulator
  libbullet-dev liburdfdom-dev libassimp-dev libosmesa6-dev
  # apps, tests, benchmarks
  libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev
  # fuzzing and sanitizers (clang's libFuzzer and runtimes)
  clang libclang-rt-14-dev
  # training, export and reference tools (Debian's /usr/bin/python3)
  python3 python3-numpy python3-torch python3-onnx python3-h5py python3-pip python3-venv
  libopenblas0-pthread
  # the Python module (pybind11; its tests: pytest, OpenCV's Python) and the ROS 1 node and its test
  pybind11-dev python3-dev python3-pytest python3-opencv
  libroscpp-dev libstd-msgs-dev libsensor-msgs-dev python3-rospy python3-rosmaster python3-std-msgs python3-sensor-msgs
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
apt-get update -q
apt-get install -y -q --no-install-recommends "${missing[@]}"
