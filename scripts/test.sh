#!/usr/bin/env bash
# Installs the build and test dependencies, builds maskfarm (Release) into build/, starts a
# single-node Slurm cluster for the tests of `maskfarm slurm` (MASKFARM_SLURM=1 tells them it is
# up; without it they are skipped, or fail under CI=true) and runs the test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh --tests
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
as_root=()
if [ "$(id -u)" -ne 0 ] && command -v sudo >/dev/null; then as_root=(sudo -n); fi
if "${as_root[@]}" bash scripts/start-slurm.sh; then
  export MASKFARM_SLURM=1
else
  echo "test: no Slurm cluster here; the Slurm tests will say so" >&2
fi
ctest --test-dir build --output-on-failure -j"$(nproc)"
