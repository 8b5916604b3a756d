#!/usr/bin/env bash
# The main job on the embedded default: installs the build dependencies, builds maskfarm, renders a
# small synthetic dynamic dataset, annotates it with the embedded SLAM on all cores, and prints the
# report: on held-out seeds, on every sequence the label must be at least as good as the better of
# never masking and always masking (within sigma_a), better by 0.02 on late-mover-near and
# two-class, where only switching is best, and near the oracle where it is the best mask
# (scripts/check_demo_report.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" >/dev/null
mf=build/maskfarm
demo=build/demo
mkdir -p "$demo/dataset"

for scenario in inversion static-dominant late-mover late-mover-near two-class; do
  [ -f "$demo/dataset/$scenario/synth.json" ] ||
    $mf synth --out "$demo/dataset/$scenario" --scenario "$scenario" --seed 1 --force
done

# Scaled down from the paper (200 samples x 10 runs) so that it takes minutes on 2 cores. The
# refinement gets twice the samples' runs (the default is as many): on inversion the paper's
# candidates hold nothing near the oracle, and the search from "always" needs about 60 masks to
# get there (a label 0.0066 below the oracle with the default, 0.0017 with this).
cat > "$demo/farm.json" <<'JSON'
{
  "samples": 60,
  "runs": 3,
  "refine_budget": 360,
  "k0": 25,
  "k1": 25,
  "seed": 1
}
JSON
echo "== config (defaults filled in)"
$mf config --check "$demo/farm.json"

rm -f "$demo/labels.sqlite" "$demo/labels.sqlite-wal" "$demo/labels.sqlite-shm"
start=$(date +%s)
$mf annotate "$demo/dataset" --db "$demo/labels.sqlite" --config "$demo/farm.json"
echo "== annotation took $(( $(date +%s) - start )) s on $(nproc) cores"

$mf status --db "$demo/labels.sqlite"
$mf export --db "$demo/labels.sqlite" --out "$demo/labels" --format json
echo "== report (also in $demo/report/report.md, with a picture per sequence)"
$mf report --db "$demo/labels.sqlite" --out "$demo/report"

bash scripts/check_demo_report.sh "$demo/report/report.md"
