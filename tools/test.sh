#!/usr/bin/env bash
# The README's test command: installs the Debian packages, builds, and runs the whole ctest suite; then the
# reliability checks of docs/errors.md:
#   1. the whole suite again, built with AddressSanitizer + UndefinedBehaviorSanitizer (tools/sanitize.sh);
#   2. the threaded tests built with ThreadSanitizer (tools/tsan.sh);
#   3. a short libFuzzer run of every fuzz target from its committed corpus (fuzz/build-and-run.sh).
# Fails (non-zero) when any step or any test fails; every stage runs even if an earlier one failed, and a
# summary with each stage's time is printed at the end.
#
#   H2RAT_TEST_RELIABILITY=0   stop after the plain suite (a developer's quick loop; CI runs everything)
#   H2RAT_FUZZ_SECONDS=N       seconds per fuzz target (default 30)
set -uo pipefail
cd "$(dirname "$0")/.."
build=${H2RAT_BUILD_DIR:-build}
summary=()
failed=0

stage() {  # stage NAME COMMAND...: runs it, records its time and status
  local name=$1 start rc
  shift
  echo "== tools/test.sh: $name"
  start=$(date +%s)
  "$@"
  rc=$?
  summary+=("$(printf '%-34s %s  %5d s' "$name" "$([ $rc -eq 0 ] && echo ok '    ' || echo "FAILED")" $(( $(date +%s) - start )))")
  [ $rc -eq 0 ] || failed=1
  return $rc
}

stage "install Debian packages" bash tools/install-deps.sh || { printf '%s\n' "${summary[@]}"; exit 1; }
if stage "build ($build)" bash tools/build.sh; then
  stage "ctest (whole suite)" ctest --test-dir "$build" --output-on-failure -j "$(nproc)" \
    --output-junit ctest-junit.xml  # written in the build directory
  # CI provides every prerequisite (packages, trunk, model, ../shared): only a missing CPU feature may skip.
  stage "no test skipped but for the CPU" /usr/bin/python3 tools/check_skips.py "$build/ctest-junit.xml"
fi
if [ "${H2RAT_TEST_RELIABILITY:-1}" != 0 ]; then
  # The whole suite, slow tests included, under ASan + UBSan.
  stage "ASan+UBSan: build + whole suite" env H2RAT_SANITIZE_LABELS= bash tools/sanitize.sh build-asan \
    --output-junit ctest-junit.xml
  stage "ASan+UBSan: no skip but for the CPU" /usr/bin/python3 tools/check_skips.py build-asan/ctest-junit.xml
  stage "TSan: threaded tests" bash tools/tsan.sh build-tsan
  stage "fuzz: every target" bash fuzz/build-and-run.sh build-fuzz "${H2RAT_FUZZ_SECONDS:-30}"
fi
echo "== tools/test.sh summary"
printf '%s\n' "${summary[@]}"
exit $failed
