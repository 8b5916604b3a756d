#!/usr/bin/env bash
# Labels made with ORB-SLAM2 itself (issue 25): the farm annotates late-mover-near, two-class and
# inversion (scene seed 9191, 120 frames; no reference, tuning or test scene uses that seed) with
# the kit's ORB-SLAM2 behind the server backend (bench/orbslam2_kit.sh builds both), with the
# paper's 10 runs per mask, and prints per scene the held-out median USM of never / always / the
# label / the oracle, the label's margin over the better baseline and its gap to the best of them.
#   bench/orbslam2_labels.sh OUT_DIR [JOBS] [SAMPLES] [SCENES]
# SCENES: a quoted list of scenarios (default "late-mover-near two-class inversion").
# Stopped, it resumes where it was when run again (the farm's database is OUT_DIR/labels.sqlite).
# About 1,300 runs of 120 frames: an hour on 2 cores.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out=$1 jobs=${2:-2} samples=${3:-20} scenes=${4:-late-mover-near two-class inversion}
mf="$here/build/maskfarm"
dest=$(bash "$here/bench/orbslam2_kit.sh")
mkdir -p "$out/dataset"
for scenario in $scenes; do
  dir="$out/dataset/$scenario-9191"
  [ -f "$dir/synth.json" ] ||
    "$mf" synth --scenario "$scenario" --seed 9191 --frames 120 --force --out "$dir" >/dev/null 2>&1
done
# The server config of the kit, with the farm's settings: k0 = k1 = 20 on 120 frames (as the
# references' samples), a refinement budget of half the samples' runs.
python3 - "$dest/maskfarm/server.json" "$samples" > "$out/farm.json" <<'PY'
import json, sys
config = json.load(open(sys.argv[1]))
samples = int(sys.argv[2])
config.update({"samples": samples, "runs": 10, "k0": 20, "k1": 20, "seed": 1,
               "refine_budget": samples * 10 // 2})
print(json.dumps(config, indent=2))
PY
start=$(date +%s)
"$mf" annotate "$out/dataset" --db "$out/labels.sqlite" --config "$out/farm.json" --jobs "$jobs" --quiet
echo "orbslam2_labels: annotation took $(($(date +%s) - start)) s with $jobs workers" >&2
"$mf" report --db "$out/labels.sqlite" --out "$out/report" >/dev/null

row() { awk -v s="$2" -v r="$3" -F'|' '/^## /{cur=substr($0, 4)} cur == s && $2 == " " r " " {print $3+0}' "$1"; }
runs() { awk -v s="$2" '/^## /{cur=substr($0, 4)}
  cur == s && /^SLAM runs per stage:/ {n = 0; for (i = 5; i <= NF; i += 2) n += $(i + 1); print n}' "$1"; }
report=$out/report/report.md
printf '| scene | never | always | label | oracle | label - better baseline | label - best | runs |\n'
printf '|---|---|---|---|---|---|---|---|\n'
for scenario in $scenes; do
  s=$scenario-9191
  never=$(row "$report" "$s" "never mask") always=$(row "$report" "$s" "always mask")
  label=$(row "$report" "$s" label) oracle=$(row "$report" "$s" oracle)
  awk -v s="$s" -v n="$never" -v a="$always" -v l="$label" -v o="$oracle" -v r="$(runs "$report" "$s")" 'BEGIN {
    b = n > a ? n : a; best = b > o ? b : o; best = best > l ? best : l
    printf "| %s | %.3f | %.3f | %.3f | %.3f | %+.3f | %+.3f | %s |\n", s, n, a, l, o, l - b, l - best, r }'
done
