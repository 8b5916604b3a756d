#!/usr/bin/env bash
# The judging half of bench/learned_masks.sh, on its own: renders the five scenarios with the
# given scene seeds, annotates them with MODELS_DIR's farm.json (the farm's own label, which the
# networks never see), predicts masks with MODELS_DIR's three networks (model.pt, model.seed1.pt,
# model.seed2.pt; training/predict.py, their median) and scores them with `maskfarm slam --mask`
# on SLAM seeds 1001-1005, which no annotation used, against never mask, always mask, the farm's
# label and the oracle; then each network alone, in a second table. So scenes kept aside can judge
# a trained bench's networks after the fact without training again.
#   bench/learned_masks_unseen.sh MODELS_DIR OUT_DIR JOBS SEED [SEED ...]
# Writes OUT_DIR/table.md and OUT_DIR/scores.json (OUT_DIR may be MODELS_DIR: the bench's own
# scenes go to OUT_DIR/test); prints the table and the time of each step. Stopped, run it again:
# the annotation resumes.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
[ $# -ge 4 ] || { echo "usage: bench/learned_masks_unseen.sh MODELS_DIR OUT_DIR JOBS SEED [SEED ...]" >&2; exit 2; }
models_dir=$1 out=$2 jobs=$3
shift 3
seeds="$*"
mf="$here/build/maskfarm"
py=${MASKFARM_PYTHON:-/usr/bin/python3}
scenarios="inversion static-dominant late-mover late-mover-near two-class"
models=("$models_dir/model.pt" "$models_dir/model.seed1.pt" "$models_dir/model.seed2.pt")
for file in "$models_dir/farm.json" "${models[@]}"; do
  [ -f "$file" ] || { echo "learned_masks_unseen: $file: missing (run bench/learned_masks.sh first)" >&2; exit 1; }
done
mkdir -p "$out/test" "$out/masks"
step() { echo "learned_masks: $1 took $(($(date +%s) - $2)) s" >&2; }

start=$(date +%s)
for scenario in $scenarios; do
  for seed in $seeds; do
    [ -f "$out/test/$scenario-$seed/synth.json" ] ||
      "$mf" synth --out "$out/test/$scenario-$seed" --scenario "$scenario" --seed "$seed" --force >/dev/null 2>&1
  done
done
"$mf" annotate "$out/test" --db "$out/test.sqlite" --config "$models_dir/farm.json" --jobs "$jobs" --quiet
rm -rf "$out/test-export"
"$mf" export --db "$out/test.sqlite" --out "$out/test-export" 2>/dev/null
step "rendering and annotating the unseen scenes" "$start"

start=$(date +%s)
args=()
scenes=0
for seed in $seeds; do
  for scenario in $scenarios; do
    scene="$scenario-$seed" dir="$out/test/$scenario-$seed"
    "$py" "$here/training/predict.py" "${models[0]}" "$dir" "$out/masks/$scene.predicted.txt" --maskfarm "$mf" \
      --also "${models[1]}" --also "${models[2]}" --members
    "$py" "$here/training/label_files.py" export "$out/test-export" "$scene" "$out/masks/$scene.label.txt"
    "$py" "$here/training/label_files.py" oracle "$dir" "$out/masks/$scene.oracle.txt"
    "$py" "$here/training/label_files.py" constant "$dir" 0 "$out/masks/$scene.never.txt"
    "$py" "$here/training/label_files.py" constant "$dir" 1 "$out/masks/$scene.always.txt"
    args+=(--scene "$scene=$dir")
    for what in never always label predicted oracle; do
      name=$what
      [ "$what" = label ] && name="farm label"
      args+=(--mask "$scene:$name=$out/masks/$scene.$what.txt")
    done
    # Each network alone, after the table: what the median changes.
    for member in 0 1 2; do
      args+=(--mask "$scene:seed $member alone=$out/masks/$scene.predicted.member$member.txt")
    done
    scenes=$((scenes + 1))
  done
done
"$py" "$here/training/score_masks.py" --maskfarm "$mf" --seeds 1001,1002,1003,1004,1005 --cache-dir "$out/masks" \
  --json "$out/scores.json" "${args[@]}" | tee "$out/table.md"
step "predicting and scoring $scenes unseen scenes" "$start"
