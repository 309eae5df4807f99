#!/usr/bin/env bash
# The README's main job: render a kitchen case in the simulator, ask h2rat about it with a reminder, print the
# answer and write the attention overlay.
#
#   bash tools/demo.sh            # after tools/install-deps.sh and tools/build.sh
#
# Writes into out/ (git-ignored): frame.png (the robot camera's 448x448 frame at the moment a person would
# speak), truth.json (where the person looks, from the simulator), labels.json + labels.ids.png (what each pixel
# shows, as the robot's own perception would know it: h2rat_infer names the attended thing and the correction
# from them), overlay.png (frame + attention + focus box + legend), answer.txt. Environment: H2RAT_BUILD_DIR (default build/; H2RAT_SIM, H2RAT_INFER name the two
# binaries directly), H2RAT_MODEL (default
# models/h2rat-jaco.safetensors), H2RAT_DEMO_CASE (K-P1: the hand comes down rotated, its fingers cannot close
# round the cup), H2RAT_DEMO_SEED (1), H2RAT_DEMO_REMINDER.
# Without a trained model it says so, renders the frame and encodes its VGG16 features (out/features.npy),
# and exits 4: it never makes up an answer.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
build=${H2RAT_BUILD_DIR:-$root/build}
out=$root/out
model=${H2RAT_MODEL:-$root/models/h2rat-jaco.safetensors}
case_id=${H2RAT_DEMO_CASE:-K-P1}
seed=${H2RAT_DEMO_SEED:-1}
reminder=${H2RAT_DEMO_REMINDER:-"your fingers won't close around that cup"}
sim=${H2RAT_SIM:-$build/apps/h2rat_sim/h2rat_sim}
infer=${H2RAT_INFER:-$build/apps/h2rat_infer/h2rat_infer}

say() { echo "demo: $*"; }
die() { echo "demo: error: $*" >&2; exit 1; }

[ -x "$infer" ] || die "$infer not found: build first (bash tools/build.sh, or set H2RAT_BUILD_DIR)"
[ -x "$sim" ] || die "$sim not found: the demo needs the simulator (configure with -DH2RAT_BUILD_SIM=ON)"
mkdir -p "$out"

# 1. The frame: the case run in physics up to the moment a person would speak (h2rat_sim render); a plain
#    scene at its start when this build's simulator has no cases yet.
if "$sim" render --help > /dev/null 2>&1; then
  say "rendering case $case_id (seed $seed) to its reminder moment..."
  "$sim" render --case "$case_id" --seed "$seed" --out "$out/frame.png" --truth "$out/truth.json" \
    --labels "$out/labels.json" > "$out/render.json"
  say "frame: $out/frame.png; where a person looks: $out/truth.json; what each pixel shows: $out/labels.json"
else
  say "this simulator has no 'render --case'; rendering the kitchen scene at its start instead"
  "$sim" scene --scenario kitchen --seed "$seed" --out "$out/frame.png" --labels "$out/labels.json" > "$out/legend.json"
fi

# 2. The answer, or an honest statement that there is no model to give one.
if [ ! -f "$model" ]; then
  echo
  say "NO TRAINED MODEL at $model, so the reminder \"$reminder\" cannot be assessed."
  say "Train one (tools/train/train.py ... --out models/h2rat-jaco.safetensors) or set H2RAT_MODEL."
  say "Doing what can be done without it: encoding the frame with the VGG16 trunk..."
  "$infer" --image "$out/frame.png" --dump-features "$out/features.npy"
  say "features: $out/features.npy (14x14x512 float32). No answer and no overlay were produced."
  exit 4
fi
say "reminder: \"$reminder\""
echo
"$infer" --image "$out/frame.png" --reminder "$reminder" --labels "$out/labels.json" --model "$model" \
  --overlay "$out/overlay.png" | tee "$out/answer.txt"
echo
# The recommendation in one line, with what it is about (from the answer above).
correction=$(sed -n 's/^correction: //p' "$out/answer.txt")
about=$(sed -n 's/^ *about the \([^ ]*\).*/\1/p' "$out/answer.txt")
if [ -n "$correction" ]; then
  say "recommended correction: ${correction}${about:+ (about the $about)}"
fi
say "answer: $out/answer.txt; picture: $out/overlay.png"
