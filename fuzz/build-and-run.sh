#!/usr/bin/env bash
# Builds h2rat's libFuzzer targets with clang-14 (-fsanitize=fuzzer,address,undefined) and runs each one.
#
#   fuzz/build-and-run.sh [BUILD_DIR] [SECONDS] [TARGET...]
#     BUILD_DIR  default /work/main/build-fuzz, or $H2RAT_FUZZ_BUILD_DIR
#     SECONDS    per target, default 60 (CI: a short run; benchmarks: long enough for millions of runs)
#     TARGET     tokenizer, safetensors, model_loader (default: all)
#
# Each target starts from its committed seed corpus fuzz/corpus/<target>/ and works in a scratch copy
# (BUILD_DIR/corpus/<target>), so the repository is never modified. Crashes, leaks, sanitizer reports or a
# violated invariant stop the run; the reproducer is written to BUILD_DIR/findings/<target>/ and the script
# exits non-zero. The last line per target gives the number of executions, e.g.
#   fuzz_tokenizer: 1234567 runs in 60 s, no finding
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
build="${1:-${H2RAT_FUZZ_BUILD_DIR:-/work/main/build-fuzz}}"
seconds="${2:-60}"
shift $(( $# > 2 ? 2 : $# )) || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then targets=(tokenizer safetensors model_loader); fi

if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [ "$seconds" -lt 1 ]; then
  echo "error: SECONDS must be a positive integer, got '$seconds'" >&2
  exit 2
fi
for t in "${targets[@]}"; do
  if [ ! -f "$here/fuzz_$t.cpp" ]; then
    echo "error: unknown target '$t' (have: $(cd "$here" && ls fuzz_*.cpp | sed 's/fuzz_//; s/\.cpp//' | xargs))" >&2
    exit 2
  fi
done
for tool in clang++-14 cmake; do
  command -v "$tool" >/dev/null || { echo "error: $tool not found (tools/install-deps.sh installs it)" >&2; exit 2; }
done

generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
cmake -S "$here" -B "$build" "${generator[@]}" -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build" -j "${H2RAT_FUZZ_JOBS:-2}" --target $(printf 'fuzz_%s ' "${targets[@]}")

status=0
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t"
  findings="$build/findings/$t"
  mkdir -p "$corpus" "$findings"
  cp -n "$here/corpus/$t/"* "$corpus/" 2>/dev/null || true
  log="$build/fuzz_$t.log"
  echo "== fuzz_$t: $seconds s (log: $log)"
  set +e
  # -rss_limit_mb bounds memory per process; -max_len keeps inputs in the size range the target is about.
  # (reminders are short: 1 KiB already covers truncation at 32 tokens and cut words; models need more).
  max_len=1024
  [ "$t" = tokenizer ] || max_len=65536
  ASAN_OPTIONS="detect_leaks=1:abort_on_error=1" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    "$build/fuzz_$t" -max_total_time="$seconds" -max_len="$max_len" -rss_limit_mb=2048 -timeout=10 \
    -print_final_stats=1 -artifact_prefix="$findings/" "$corpus" >"$log" 2>&1
  rc=$?
  set -e
  runs="$(grep -Eo 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -Eo '[0-9]+$' | tail -1)"
  if [ $rc -ne 0 ]; then
    echo "fuzz_$t: FINDING (exit $rc) after ${runs:-?} runs; reproducer in $findings/, log tail:" >&2
    tail -n 40 "$log" >&2
    status=1
  else
    echo "fuzz_$t: ${runs:-?} runs in $seconds s, no finding (corpus: $(ls "$corpus" | wc -l) inputs)"
  fi
done
exit $status
