#!/usr/bin/env bash
# The main job on the embedded default: installs the build dependencies, builds maskfarm, renders a
# small synthetic dynamic dataset, annotates it with the embedded SLAM on all cores, and prints the
# report: on every sequence the label must be at least as good as the better of never masking and
# always masking, and strictly better on late-mover and two-class.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" >/dev/null
mf=build/maskfarm
demo=build/demo
mkdir -p "$demo/dataset"

for scenario in inversion static-dominant late-mover two-class; do
  [ -f "$demo/dataset/$scenario/synth.json" ] ||
    $mf synth --out "$demo/dataset/$scenario" --scenario "$scenario" --seed 1 --force
done

# Scaled down from the paper (200 samples x 10 runs) so that it takes minutes on 2 cores.
cat > "$demo/farm.json" <<'JSON'
{
  "samples": 60,
  "runs": 3,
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

# The label against the better baseline, per sequence.
status=0
while read -r sequence margin; do
  case "$sequence" in
    late-mover|two-class) need="> 0" ; ok=$(awk -v m="$margin" 'BEGIN{print (m > 0)}') ;;
    *) need=">= 0"; ok=$(awk -v m="$margin" 'BEGIN{print (m >= 0)}') ;;
  esac
  if [ "$ok" = 1 ]; then echo "PASS $sequence: label - best baseline = $margin ($need)";
  else echo "FAIL $sequence: label - best baseline = $margin (needs $need)"; status=1; fi
done < <(awk '/^## /{s=$2} /^label - best baseline:/{print s, $5}' "$demo/report/report.md")
exit $status
