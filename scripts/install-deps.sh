#!/usr/bin/env bash
# Installs exactly what maskfarm's build needs, from Debian 12 packages; with --training, also
# what the training reference (training/) runs on: Debian's Python 3 with python3-torch,
# python3-numpy and python3-pil; with --tests, all that and what the tests run for real (a
# single-node Slurm cluster: slurm-wlm and munge). Idempotent: packages
# that are already present are not downloaded again, and apt's index is refreshed only when needed.
set -euo pipefail

packages=(
  cmake g++ make
  libopencv-dev libopencv-contrib-dev
  libeigen3-dev
  libboost-dev libboost-program-options-dev
  libtbb-dev
  nlohmann-json3-dev
  libsqlite3-dev
  catch2
)
training=(python3 python3-torch python3-numpy python3-pil)
case "${1:-}" in
  --tests) packages+=(slurm-wlm munge "${training[@]}") ;;
  --training) packages+=("${training[@]}") ;;
esac

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi

echo "install-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
