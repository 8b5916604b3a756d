#!/usr/bin/env bash
# Builds ORB-SLAM2 from the kit in ../shared/orbslam2 into a cache outside the clone (reused when
# the kit is unchanged: the kit's own stamp), and writes two farm configs that run its rgbd_tum
# through maskfarm's command backend on the farm's sequence views:
#   DEST/maskfarm/masks.json  the kit's masked rgbd_tum given {masks}: features dropped on masks
#                             (undilated, mask_margin 0)
#   DEST/maskfarm/fill.json   the plain rgbd_tum on views whose masked pixels are filled
# Both with time_scale 30 (the examples sleep to the stamps) and the settings of each view's
# calibration. Prints DEST. DEST: $MASKFARM_ORBSLAM2, or ~/.cache/maskfarm/orbslam2.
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
echo "$dest"
