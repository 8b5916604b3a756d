#!/usr/bin/env bash
# ORB-SLAM2 reference scores of our own (issue 25): for every one-class scenario and 5 scene
# seeds, 19 masks (never, always, the oracle, 16 samples of E(120, 20, 20)) run 3 times by the
# kit's ORB-SLAM2 through the farm's server backend (bench/orbslam2_kit.sh builds both), in the
# format of ../shared/refdata/orbslam2_scores/scores.jsonl. Seeds 301-303 of each scenario are the
# tuning half, 304-305 the validation half that no tuning decision may look at
# (build/bench/proxy_fidelity --validation ... reports the halves apart).
#   bench/orbslam2_references.sh OUT_DIR [JOBS] [MODE] [SEEDS]
# MODE rgbd (the default, every seed), or mono or stereo: a subset, seeds 301 (tuning) and 304
# (validation) of every scenario, about 570 runs, through DEST/maskfarm/server-MODE.json (the kit's
# stereo takes no masks: it runs on filled views). SEEDS ("306 307"): those scene seeds instead,
# for sequences kept aside from both halves. Writes OUT_DIR/masks.jsonl (the masks) and
# OUT_DIR/scores.jsonl; stopped, it resumes where it was when run again (OUT_DIR/scores.jsonl.partial
# holds every mask done). About 1,425 runs: an hour on 2 cores. two-class is left out: the format
# holds one class.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out=$1 jobs=${2:-2} mode=${3:-rgbd} chosen_seeds=${4:-}
maskfarm="$here/build/maskfarm"
mkdir -p "$out/render"
dest=$(bash "$here/bench/orbslam2_kit.sh")
frames=120
config="$dest/maskfarm/server.json" seeds="301 304 302 305 303"
case "$mode" in
  rgbd) ;;
  mono | stereo) config="$dest/maskfarm/server-$mode.json" seeds="301 304" ;;
  *) echo "orbslam2_references: $mode: the mode is rgbd, mono or stereo" >&2; exit 2 ;;
esac
[ -z "$chosen_seeds" ] || seeds=$chosen_seeds
: > "$out/masks.jsonl"
# Seeds outer, halves alternating: a run stopped early has whole seeds of every scenario, of both
# halves.
for seed in $seeds; do
  for scenario in inversion static-dominant late-mover late-mover-near static-start; do
    name="$scenario-$seed"
    dir="$out/render/$name"
    [ -f "$dir/synth.json" ] || "$maskfarm" synth --scenario "$scenario" --seed "$seed" --mode "$mode" --frames "$frames" --force --out "$dir" 2>/dev/null
    oracle=$(grep -v '^#' "$dir/oracle.txt" | awk '{ printf "%s", $2 }')
    {
      printf '{"sequence": "%s", "mask_name": "never", "mask": "%s"}\n' "$name" "$(printf '0%.0s' $(seq $frames))"
      printf '{"sequence": "%s", "mask_name": "always", "mask": "%s"}\n' "$name" "$(printf '1%.0s' $(seq $frames))"
      printf '{"sequence": "%s", "mask_name": "oracle", "mask": "%s"}\n' "$name" "$oracle"
      i=0
      "$maskfarm" sample --length $frames --k0 20 --k1 20 --count 16 --seed "$seed" --sequence "$name" |
        while read -r line; do
          mask=$(echo "$line" | tr -d '[]" ')
          printf '{"sequence": "%s", "mask_name": "s%d", "mask": "%s"}\n' "$name" "$i" "$mask"
          i=$((i + 1))
        done
    } >> "$out/masks.jsonl"
  done
done
"$here/build/bench/orbslam2_scores" --config "$config" --masks-from "$out/masks.jsonl" \
  --out "$out/scores.jsonl" --runs 3 --jobs "$jobs" --work "$out/work" --mode "$mode"
echo "$out/scores.jsonl"
