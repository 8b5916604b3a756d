#!/usr/bin/env bash
# Renders the synthetic sequences the tests read (once per build tree; existing ones are kept).
set -euo pipefail
maskfarm=$1
out=$2
mkdir -p "$out"
make_one() {  # scenario mode|euroc
  local dir="$out/$1-$2" how=(--mode "$2")
  [ "$2" = euroc ] && how=(--layout euroc --degrade)
  [ -f "$dir/synth.json" ] || "$maskfarm" synth --out "$dir" --scenario "$1" "${how[@]}" --seed 1 --force 2>/dev/null
}
# The short sequences of the farm tests (test_data.h, SmallSequence): rendered here so that no
# two tests running in parallel render the same one.
make_small() {  # scenario
  local dir="$out/small/$1"
  [ -f "$dir/synth.json" ] || "$maskfarm" synth --out "$dir" --scenario "$1" --seed 2 --frames 90 \
                                --size 320x240 --force 2>/dev/null
}
jobs=()
for spec in "static rgbd" "static stereo" "static mono" "inversion rgbd" "static-dominant rgbd" \
            "late-mover rgbd" "late-mover-near rgbd" "two-class rgbd" "static euroc"; do
  make_one $spec &
  jobs+=($!)
  # Two at a time: each already renders in parallel.
  if [ ${#jobs[@]} -ge 2 ]; then wait "${jobs[0]}"; jobs=("${jobs[@]:1}"); fi
done
wait
for scenario in late-mover two-class inversion; do make_small "$scenario" & done
wait
# A short EuRoC-layout sequence for the farm's stereo path (test_data.h, SmallEurocSequence).
[ -f "$out/small/late-mover-euroc/synth.json" ] ||
  "$maskfarm" synth --out "$out/small/late-mover-euroc" --scenario late-mover --seed 2 --frames 90 --size 320x240 \
                    --layout euroc --force 2>/dev/null
