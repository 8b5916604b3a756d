#!/usr/bin/env bash
# The main job on the embedded default. Installs the build dependencies, builds maskfarm, then
# shows what exists today: the size of the paper's sample space, masks drawn from it for a
# sequence of 2,000 frames and two classes, and the sampler benchmark.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" >/dev/null
mf=build/annotator/maskfarm

echo "== |E(7, 2, 3)| (the paper's example)"
$mf count --length 7 --k0 2 --k1 3
echo "== |E(2000, 25, 25)| (a 2,000-frame sequence, the paper's k0 = k1 = 25)"
$mf count --length 2000 --k0 25 --k1 25
echo "== three temporal masks of 2,000 frames x 2 classes (first 100 frames shown)"
$mf sample --length 2000 --k0 25 --k1 25 --classes 2 --count 3 --seed 1 --sequence demo |
  sed -E 's/"([01]{100})[01]*"/"\1..."/g'
echo "== sampler and R-matrix benchmarks"
build/bench/sampler_bench
build/bench/r_matrix_bench
