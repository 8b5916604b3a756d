#!/usr/bin/env bash
# The paper's loop closed on our scenes (issue 23; the paper's Table 1): renders training scenes
# (all five scenarios, scene seeds 61-64), annotates them with the farm (embedded SLAM), trains
# the Temporal Masking Network on the labels (training/train.py, three networks from train.py
# seeds 0-2, whose median predict.py takes; late-mover-62, static-dominant-62, inversion-64 and
# late-mover-near-64 are the validation split of early stopping, so that every scenario keeps
# three or four training scenes), then on scenes of seeds 71, 72 and 73 that no training or
# validation scene used (73 since the late evening of 2026-12-20, kept aside until then),
# predicts masks from the frames and class masks alone (training/predict.py) and scores them
# with `maskfarm slam --mask` on SLAM seeds 1001-1005, which no annotation used, against never
# mask, always mask, the farm's own label for that scene (annotated as the training scenes are;
# the network never sees it) and the oracle; then each of the three networks alone, in a second
# table (bench/learned_masks_unseen.sh, which judges the same networks on other seeds after the
# fact: bench/learned_masks_unseen.sh OUT_DIR OUT2_DIR JOBS 74 75).
#   bench/learned_masks.sh OUT_DIR [JOBS]
# Writes OUT_DIR/model.pt (+ model.loss.png; the other two networks in model.seed1.pt and
# model.seed2.pt), OUT_DIR/table.md and OUT_DIR/scores.json; prints the table and the time of
# each step. Stopped, run it again: the annotations resume.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out=$1 jobs=${2:-$(nproc)}
mf="$here/build/maskfarm"
py=${MASKFARM_PYTHON:-/usr/bin/python3}
scenarios="inversion static-dominant late-mover late-mover-near two-class"
test_seeds="71 72 73"
mkdir -p "$out/train"
step() { echo "learned_masks: $1 took $(($(date +%s) - $2)) s" >&2; }

start=$(date +%s)
for scenario in $scenarios; do
  for seed in 61 62 63 64; do
    [ -f "$out/train/$scenario-$seed/synth.json" ] ||
      "$mf" synth --out "$out/train/$scenario-$seed" --scenario "$scenario" --seed "$seed" --force >/dev/null 2>&1
  done
done
step "rendering 20 training scenes" "$start"

# The demo's settings, scaled down a little more: labels to learn from, in minutes.
cat > "$out/farm.json" <<'JSON'
{"samples": 30, "runs": 3, "k0": 25, "k1": 25, "seed": 1, "refine_budget": 120}
JSON
start=$(date +%s)
"$mf" annotate "$out/train" --db "$out/train.sqlite" --config "$out/farm.json" --jobs "$jobs" --quiet
step "annotating 20 training scenes" "$start"

start=$(date +%s)
rm -rf "$out/export"
"$mf" export --db "$out/train.sqlite" --out "$out/export" 2>/dev/null
# The paper's 40-60 epochs with early stopping, within a budget of 15 minutes on 2 cores. The
# per-class stats alone (--no-images): with the frame encoder the network learnt the 16 training
# scenes and not the next (docs/training.md, 2026-12-20). Three networks from seeds 0-2, trained
# side by side on one reading of the frames: one network's few decisive rows depend on its seed
# (one of three lost two-class and late-mover-near), and the median of three does not.
"$py" "$here/training/train.py" "$out/export" --out "$out/model.pt" --seeds 0,1,2 \
  --validation late-mover-62,static-dominant-62,inversion-64,late-mover-near-64 \
  --epochs 60 --patience 8 --batch 128 --max-seconds 900 --no-images
step "training" "$start"

# The scenes no training or validation scene used, judged by bench/learned_masks_unseen.sh.
"$here/bench/learned_masks_unseen.sh" "$out" "$out" "$jobs" $test_seeds
