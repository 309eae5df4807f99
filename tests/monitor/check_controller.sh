#!/usr/bin/env bash
# h2rat_controller with a script of three reminders: every reminder is answered while the task runs to its
# end, and the latency summary is printed. The fixture head records another trunk, hence the override.
#   bash tests/monitor/check_controller.sh H2RAT_CONTROLLER SOURCE_DIR
set -euo pipefail
controller=$1
src=$2
tmp=$(mktemp -d "${TMPDIR:-/tmp}/h2rat_controller_test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
printf '0.5\tyour fingers will not close around that cup\n2.0\tthe gripper is too high\n# a comment\n3.0\tput it on the plate\n' \
  > "$tmp/script.txt"
"$controller" --scenario kitchen --seed 1 --model "$src/tests/core/fixtures/reference_model.safetensors" \
  --allow-trunk-mismatch --script "$tmp/script.txt" --frame-interval 1.0 --repeats 100 --threads 1 \
  > "$tmp/out.txt" 2> "$tmp/err.txt" || { echo "controller failed:"; cat "$tmp/out.txt" "$tmp/err.txt"; exit 1; }
cat "$tmp/out.txt"
answers=$(grep -c '^  -> wrong_' "$tmp/out.txt" || true)
[ "$answers" = 3 ] || { echo "expected 3 answers, got $answers"; cat "$tmp/err.txt"; exit 1; }
grep -q '^task: ' "$tmp/out.txt" || { echo "no task result"; exit 1; }
grep -q 'reminder -> assessment (frame already encoded): median .* over 303 calls' "$tmp/out.txt" ||
  { echo "no latency summary over 3 x (1 + 100) calls"; exit 1; }
echo "controller test: ok"
