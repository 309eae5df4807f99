#!/usr/bin/env bash
# Rebuilds models/h2rat-jaco.safetensors from nothing but this repository: the simulator's dataset, the
# engine's own features, the trainer, the evaluation. The exact commands behind the shipped model (see
# models/README.md for what it is and how it scores).
#
#   bash models/make-h2rat-jaco.sh [DATA_DIR]      # after tools/install-deps.sh and tools/build.sh
#
# Steps and their cost on a 2-core AVX2 machine (measured for the shipped model, see models/README.md):
#   1. h2rat_sim generate: 9,280 episodes of the sixteen cases (580 scene seeds from 1000; odd seeds = test),
#      frames + truth + index in DATA_DIR (default data/sim; about 500 MB). ~18 min.
#   2. tools/train/make_pairs.py: four generated reminders per frame (tools/reminders), seeded. Seconds.
#   3. h2rat_extract: VGG16 pool5 features of every frame with the engine's default trunk backend in fp32,
#      cached as fp16 (1.8 GB). The slow step: ~1.4-1.9 s per frame per core, ~2 h for 9,185 frames on
#      one process (split it in shards to use more cores: models/README.md, "Redo it"). Resumable.
#   4. tools/train/train.py: the head on the train split (15% of its seeds held out for early stopping),
#      with the recipe the model card names, and the layer-2 attention temperature
#      chosen on the held-out seeds (--calibrate). ~36 min on one thread.
#   5. tools/train/correction_table.py: embeds the correction table of h2rat_sim correction-table
#      when models/correction-table.json exists.
#   6. h2rat_eval on the test split (and on the human development reminders when ../shared has them).
# Writes OUT (default models/h2rat-jaco.safetensors; set H2RAT_MODEL_OUT to write elsewhere) and
# OUT.training.json (per-epoch history). Environment: H2RAT_BUILD_DIR (default build).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${H2RAT_BUILD_DIR:-$root/build}
data=${1:-$root/data/sim}
out=${H2RAT_MODEL_OUT:-$root/models/h2rat-jaco.safetensors}
py=/usr/bin/python3
# One BLAS/OpenMP thread beside train.py --threads 1: the shipped run was made so, and the same seed then gives
# the same weights bit for bit (measured: a rerun matched the earlier run's losses epoch for epoch).
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1

# The recipe of the shipped model (models/README.md says why this one).
TRAIN_ARGS=(--kl 1 --seed 1 --threads 1 --context 3 --position --threshold-loss 3 --threshold-form metric
            --select calibrated --calibrate --plateau-decay 0.5 --patience 8 --epochs 50)

"$build/apps/h2rat_sim/h2rat_sim" generate --out "$data" --per-case 580 --seed 1000 || \
  echo "make-h2rat-jaco: some episodes found no reminder moment (see $data/failures.log); going on without them"
$py "$root/tools/train/make_pairs.py" "$data" --per-sample 4
# fp32 features, as the shipped model was trained on: on a CPU with VNNI or AMX the engine's `auto` precision
# is int8 (within one point of fp32, docs/benchmarks.md), which would give a different feature cache.
"$build/apps/h2rat_extract/h2rat_extract" "$data" --precision fp32
tmp_out="$out.untabled.safetensors"
$py "$root/tools/train/train.py" "$data" --out "$tmp_out" "${TRAIN_ARGS[@]}"
if [ -f "$root/models/correction-table.json" ]; then
  $py "$root/tools/train/correction_table.py" "$tmp_out" "$root/models/correction-table.json" --out "$out"
else
  cp "$tmp_out" "$out"
fi
cp "$tmp_out.training.json" "$out.training.json"
"$build/apps/h2rat_eval/h2rat_eval" "$data" --model "$out"
dev="$root/../shared/reference/dev-reminders.tsv"
if [ -f "$dev" ]; then
  "$build/apps/h2rat_eval/h2rat_eval" --reminders "$dev" --model "$out"
fi
