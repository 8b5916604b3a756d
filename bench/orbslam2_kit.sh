#!/usr/bin/env bash
# Builds ORB-SLAM2 from the kit in ../shared/orbslam2 into a cache outside the clone (reused when
# the kit is unchanged: the kit's own stamp), and writes two farm configs that run its rgbd_tum
# through maskfarm's command backend on the farm's sequence views:
#   DEST/maskfarm/masks.json  the kit's masked rgbd_tum given {masks}: features dropped on masks
#                             (undilated, mask_margin 0)
#   DEST/maskfarm/fill.json   the plain rgbd_tum on views whose masked pixels are filled
# Both with time_scale 30 (the examples sleep to the stamps) and the settings of each view's
# calibration. It also builds the server adapter (adapters/orbslam2, GPLv3) against that build,
# into DEST/adapter-<hash of its sources>/, and writes
#   DEST/maskfarm/server.json the adapter as the farm's server backend (masks as files, undilated),
#                             and server-mono.json, server-stereo.json for the other sensors
# Prints DEST. DEST: $MASKFARM_ORBSLAM2, or ~/.cache/maskfarm/orbslam2.
# ORB-SLAM2 is GPLv3: it is built and run here, never copied into the project.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
kit="$here/../shared/orbslam2"
dest="${MASKFARM_ORBSLAM2:-$HOME/.cache/maskfarm/orbslam2}"
[ -f "$kit/build.sh" ] || { echo "orbslam2_kit: $kit/build.sh: no ORB-SLAM2 kit here" >&2; exit 1; }
bash "$kit/build.sh" "$dest" >&2
mkdir -p "$dest/maskfarm"
vocabulary="$dest/vocab/ORBvoc_small_k10L5.txt"
settings="python3 $dest/bin/calib_to_yaml.py {sequence}/calibration.json > settings.yaml"
for way in masks fill; do
  # masks: undilated, as the shared ORB-SLAM2 scores were made (a 4-pixel dilation loses 6 of
  # late-mover-102's 16 sampled masks entirely, docs/orbslam2.md); the kit's own dilation 0.
  # fill: the farm's default margin, so that no corner appears on the filled outline.
  masks="" margin=4
  [ "$way" = masks ] && masks=" {masks} 0" margin=0
  cat > "$dest/maskfarm/$way.json" <<JSON
{
  "backend": {
    "type": "command",
    "command": "cd {workdir} && $settings && $dest/bin/rgbd_tum $vocabulary settings.yaml {sequence} {list}$masks > /dev/null && mv CameraTrajectory.txt {output}",
    "time_scale": 30,
    "mask_margin": $margin
  },
  "run_timeout": 300
}
JSON
done
# The adapter, built once per version of its sources (a clone's and another's may differ).
sources=$(cat "$here/adapters/orbslam2/CMakeLists.txt" "$here/adapters/orbslam2/orbslam2_server.cc" | sha256sum | cut -c1-12)
adapter="$dest/adapter-$sources"
if [ ! -x "$adapter/orbslam2_server" ]; then
  cmake -S "$here/adapters/orbslam2" -B "$adapter.partial" -DORB_SLAM2_ROOT="$dest" -DCMAKE_BUILD_TYPE=Release > "$dest/logs/adapter-$sources.log" 2>&1 &&
    cmake --build "$adapter.partial" -j"$(nproc)" >> "$dest/logs/adapter-$sources.log" 2>&1 ||
    { echo "orbslam2_kit: the adapter did not build: $dest/logs/adapter-$sources.log" >&2; exit 1; }
  rm -rf "$adapter" && mv "$adapter.partial" "$adapter"
fi
# RGB-D and monocular take the masks as files (features dropped, undilated); the kit's stereo
# takes none, so it runs on filled views with the farm's default margin, as fill.json does.
for mode in rgbd mono stereo; do
  name=server-$mode files=true margin=0
  [ "$mode" = rgbd ] && name=server
  [ "$mode" = stereo ] && files=false margin=4
  cat > "$dest/maskfarm/$name.json" <<JSON
{
  "backend": {
    "type": "server",
    "command": "$adapter/orbslam2_server $vocabulary auto $mode",
    "mask_files": $files,
    "mask_margin": $margin
  },
  "run_timeout": 300
}
JSON
done
echo "$dest"
