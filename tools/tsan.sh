#!/usr/bin/env bash
# Builds the concurrency tests with ThreadSanitizer (-DH2RAT_TSAN=ON) and runs them; any report fails the run.
#
#   tools/tsan.sh [BUILD_DIR]      default build-tsan
#
# Runs: tests/reliability's Concurrency.* (8 threads on one Model), core_network's threaded test,
# and every tests/monitor executable (the Monitor's frame and reminder threads), whichever exist in the tree.
# Only these targets are built: the rest of the suite is single-threaded and is covered by tools/sanitize.sh.
# TSAN_OPTIONS: halt_on_error=1 makes the first race fail the test; second_deadlock_stack=1 gives both stacks of
# a lock-order inversion. No suppressions: the code under test calls no uninstrumented threaded library
# (OpenCV and oneDNN are only used by the trunk, which these tests do not run).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-tsan}
jobs=${H2RAT_JOBS:-$(nproc)}
start=$(date +%s)
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DH2RAT_TSAN=ON -DH2RAT_BUILD_BENCH=OFF \
  -DH2RAT_BUILD_SIM=OFF >/dev/null
# Monitor test targets are whatever tests/monitor/CMakeLists.txt defines (executables named monitor_*).
monitor_targets=$(cmake --build "$build" --target help | grep -Eo '^monitor_[A-Za-z0-9_]+' | sort -u || true)
targets="reliability_concurrency reliability_digest core_network $monitor_targets"
cmake --build "$build" -j "$jobs" --target $targets
built=$(date +%s)
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1${TSAN_OPTIONS:+:$TSAN_OPTIONS}"
status=0
run() {
  echo "== $*"
  if ! "$@"; then status=1; echo "tsan.sh: FAILED: $*" >&2; fi
}
# Determinism.* (the digest in separate processes) is not about threads and takes minutes under TSan: skipped.
run "$build/tests/reliability/reliability_concurrency" --gtest_filter='Concurrency.*'
run "$build/tests/core/core_network" --gtest_filter='*Thread*'
for t in $monitor_targets; do
  exe=$(find "$build/tests/monitor" -maxdepth 1 -type f -name "$t" -perm -u+x | head -1)
  [ -n "$exe" ] && run "$exe"
done
end=$(date +%s)
echo "tsan.sh: build $((built - start)) s, tests $((end - built)) s, exit $status"
exit $status
