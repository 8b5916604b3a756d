#!/usr/bin/env bash
# The training tests' export: two small scenes (late-mover and two-class, 90 frames at 320x240)
# annotated by the farm with the embedded SLAM at a tiny scale, exported as JSON.
#   make_export.sh MASKFARM OUT_DIR
set -euo pipefail
mf=$1 out=$2
rm -rf "$out"
mkdir -p "$out/dataset"
for scenario in late-mover two-class; do
  "$mf" synth --out "$out/dataset/$scenario" --scenario "$scenario" --seed 2 --frames 90 --size 320x240 --force >/dev/null
done
echo '{"samples": 8, "runs": 2, "k0": 10, "k1": 10, "seed": 3}' > "$out/farm.json"
"$mf" annotate "$out/dataset" --db "$out/labels.sqlite" --config "$out/farm.json" --jobs 2 --quiet
"$mf" export --db "$out/labels.sqlite" --out "$out/export" --training-index
