#!/usr/bin/env bash
# Builds h2rat with AddressSanitizer + UndefinedBehaviorSanitizer (-DH2RAT_SANITIZE=ON) and runs the ctest suite.
#
#   tools/sanitize.sh [BUILD_DIR] [extra ctest args...]
#     BUILD_DIR  default build-asan
#     H2RAT_SANITIZE_LABELS  ctest -LE regex of labels to skip (default "slow"; empty: none, the whole suite, as
#                            tools/test.sh runs it in CI. The slow tests are end-to-end
#                            runs of code the fast tests already cover, and under ASan they take minutes each)
#
# Why the ASAN_OPTIONS below:
#   detect_leaks=0      OpenCV's dnn/imgcodecs and oneDNN keep process-lifetime caches (kernels, thread pools,
#                       codec registries) that LeakSanitizer reports at exit; they are not ours. Our own code's
#                       leaks are covered by the fuzz targets, which run with detect_leaks=1 on the engine alone.
#   abort_on_error=1, halt_on_error (UBSan: -fno-sanitize-recover) make any report fail its test.
#   Python-driven tests (tools/*, tests/train) run Debian's python3, which is not instrumented: they run as is.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-asan}
shift $(( $# > 0 ? 1 : 0 ))
skip=${H2RAT_SANITIZE_LABELS-slow}
jobs=${H2RAT_JOBS:-$(nproc)}
if [ -f third_party_weights/get-vgg16-trunk.sh ]; then
  bash third_party_weights/get-vgg16-trunk.sh
fi
start=$(date +%s)
# -O1 -g1 rather than RelWithDebInfo's -O2 -g: what ASan's own documentation recommends, it keeps file:line in
# every report, and it compiles the heavy header-only libraries (CLI11 above all) about 3x faster under
# ASan + UBSan, which is most of this stage's time (docs/errors.md has the measurements).
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DH2RAT_SANITIZE=ON -DH2RAT_BUILD_BENCH=OFF \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" >/dev/null
cmake --build "$build" -j "$jobs"
built=$(date +%s)
export ASAN_OPTIONS="detect_leaks=0:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=0${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
# Projects that tests configure themselves (tests/install's consumer of the installed package, label slow) link
# the sanitized libh2rat, so they need the sanitizer runtimes too; CMake reads these on their first configure.
export CXXFLAGS="${CXXFLAGS:-} -fsanitize=address,undefined" LDFLAGS="${LDFLAGS:-} -fsanitize=address,undefined"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
set +e
ctest --test-dir "$build" --output-on-failure -j "$jobs" ${skip:+-LE "$skip"} "$@"
rc=$?
set -e
end=$(date +%s)
echo "sanitize.sh: build $((built - start)) s, ctest $((end - built)) s (labels skipped: ${skip:-none}), exit $rc"
exit $rc
