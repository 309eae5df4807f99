#!/usr/bin/env bash
# Obtains the VGG16 trunk (once), configures and builds h2rat into ${H2RAT_BUILD_DIR:-build}.
# Extra arguments go to cmake's configure step, e.g. tools/build.sh -DH2RAT_SANITIZE=ON.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${H2RAT_BUILD_DIR:-build}
if [ -f third_party_weights/get-vgg16-trunk.sh ]; then
  bash third_party_weights/get-vgg16-trunk.sh
fi
cmake -S . -B "$build" -G Ninja "$@"
cmake --build "$build" -j "$(nproc)"
