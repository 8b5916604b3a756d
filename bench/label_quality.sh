#!/usr/bin/env bash
# Label quality on scenes no test uses: renders the five scenarios at scene seeds 31 and 32,
# annotates each with the paper's method and with the default (refined), and prints per sequence
# the held-out median USM of never / always / paper label / refined label / oracle, the refined
# label's frame agreement with the oracle, and the SLAM runs each method spent.
#
# Settings: the paper's (200 samples x 10 runs, k0 = k1 = 25) scaled to minutes per sequence on 2
# cores: 60 samples x 3 runs, k0 = k1 = 25, 300 frames at 640x480, refine_budget = samples x runs
# (the default), eval_runs = runs (the default).
#
# usage: bench/label_quality.sh [build-dir] [work-dir]
set -euo pipefail
build=${1:-build}
work=${2:-$build/label_quality}
mf=$build/maskfarm
mkdir -p "$work/dataset"
for seed in 31 32; do
  for scenario in inversion static-dominant late-mover two-class static-start; do
    out="$work/dataset/$scenario-$seed"
    [ -f "$out/synth.json" ] || $mf synth --out "$out" --scenario "$scenario" --seed "$seed" --force >/dev/null
  done
done
for method in paper refined; do
  printf '{"samples": 60, "runs": 3, "k0": 25, "k1": 25, "seed": 1, "method": "%s"}\n' "$method" \
    > "$work/$method.json"
  start=$(date +%s)
  # A sequence the farm refuses is a row of the table without figures, not the end of the bench.
  $mf annotate "$work/dataset" --db "$work/$method.sqlite" --config "$work/$method.json" --quiet ||
    echo "$method: some sequences failed (maskfarm status --db $work/$method.sqlite says why)" >&2
  echo "$method: annotation took $(( $(date +%s) - start )) s on $(nproc) cores" >&2
  $mf report --db "$work/$method.sqlite" --out "$work/report-$method" >/dev/null
done

# One figure of a report: the held-out USM of a table row, or the number on a line.
row() { awk -v s="$2" -v r="$3" -F'|' '/^## /{cur=substr($0, 4)} cur == s && $2 == " " r " " {print $3+0}' "$1"; }
line() { awk -v s="$2" -v p="$3" -v f="$4" '/^## /{cur=substr($0, 4)} cur == s && index($0, p) == 1 {print $f}' "$1"; }
runs() { awk -v s="$2" '/^## /{cur=substr($0, 4)}
  cur == s && /^SLAM runs per stage:/ {n = 0; for (i = 5; i <= NF; i += 2) n += $(i + 1); print n}' "$1"; }

paper=$work/report-paper/report.md
refined=$work/report-refined/report.md
printf '| sequence | never | always | paper label | refined label | oracle | refined - oracle | agreement | runs paper | runs refined |\n'
printf '|---|---|---|---|---|---|---|---|---|---|\n'
for seed in 31 32; do
  for scenario in inversion static-dominant late-mover two-class static-start; do
    s=$scenario-$seed
    printf '| %s | %s | %s | %s | %s | %s | %s | %s %% | %s | %s |\n' "$s" \
      "$(row "$refined" "$s" "never mask")" "$(row "$refined" "$s" "always mask")" \
      "$(row "$paper" "$s" label)" "$(row "$refined" "$s" label)" "$(row "$refined" "$s" oracle)" \
      "$(line "$refined" "$s" "held-out label - oracle:" 5)" \
      "$(line "$refined" "$s" "label agrees with the oracle on" 7)" \
      "$(runs "$paper" "$s")" "$(runs "$refined" "$s")"
  done
done
