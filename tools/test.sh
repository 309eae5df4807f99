#!/usr/bin/env bash
# The README's test command: installs the Debian packages, builds, and runs the whole ctest suite.
# Fails (non-zero) when any step or any test fails.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
bash tools/build.sh
ctest --test-dir "${H2RAT_BUILD_DIR:-build}" --output-on-failure -j "$(nproc)"
