#!/usr/bin/env bash
# Two ways to give ORB-SLAM2 a temporal mask, measured on the masks of the shared ORB-SLAM2 scores
# (../shared/refdata/orbslam2_scores: 3 sequences x 19 masks, 3 runs each): the kit's masked
# rgbd_tum with {masks} (features dropped, as the paper masks and as the shared scores were made)
# and the plain rgbd_tum on views whose masked pixels are filled. Prints Spearman's rho and the
# regret of each against the other and against the shared scores (bench/orbslam2_scores,
# proxy_fidelity --against). Usage: bench/orbslam2_masking.sh OUT_DIR [JOBS]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out="${1:?usage: bench/orbslam2_masking.sh OUT_DIR [JOBS]}"
jobs="${2:-2}"
build="$here/build"
reference="$here/../shared/refdata/orbslam2_scores/scores.jsonl"
dest=$(bash "$here/bench/orbslam2_kit.sh")
mkdir -p "$out"
for way in masks fill; do
  [ -s "$out/$way.jsonl" ] || "$build/bench/orbslam2_scores" --config "$dest/maskfarm/$way.json" \
      --masks-from "$reference" --out "$out/$way.jsonl" --jobs "$jobs" --work "$out/work-$way"
done
echo "== fill against masks (the kit's masked rgbd_tum)"
"$build/bench/proxy_fidelity" --masks --against "$out/fill.jsonl" "$build/maskfarm" "$out/masks.jsonl"
echo "== masks against the shared scores"
"$build/bench/proxy_fidelity" --against "$out/masks.jsonl" "$build/maskfarm" "$reference"
echo "== fill against the shared scores"
"$build/bench/proxy_fidelity" --against "$out/fill.jsonl" "$build/maskfarm" "$reference"
