#!/usr/bin/env bash
# The worked example of docs/dataset.md, "Bring your own data": turns a render of `maskfarm synth`
# into a sequence as a user brings it, in TUM RGB-D layout:
#   - files named by their stamps on the recording's own clock (seconds since 1970, as a
#     RealSense or ROS bag gives them), the ground truth on the same clock;
#   - a calibration.json with the camera's keys only;
#   - masks as a segmentation network writes them, one binary PNG per class and frame, named as
#     the frame's rgb file: masks/<class>/<rgb file name>;
#   - no oracle.txt or synth.json: nothing the farm could only know from a render.
# usage: render_as_user_data.sh RENDER OUT [CLOCK_OFFSET_SECONDS]
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 RENDER OUT [CLOCK_OFFSET_SECONDS]" >&2; exit 2; }
render=$1 out=$2 offset=${3:-1700000000}
[ -f "$render/rgb.txt" ] && [ -d "$render/masks" ] || { echo "$render: not a maskfarm synth render (TUM layout)" >&2; exit 1; }
[ ! -e "$out" ] || { echo "$out: exists; give a new folder" >&2; exit 1; }
mkdir -p "$out/rgb" "$out/depth"

# A list `stamp file` moved to the new clock, its files copied under their new names into
# DIR/; prints `old_stem new_stem` per frame for the masks.
relist() {  # relist LIST DIR HEADER
  local list=$1 dir=$2 header=$3
  printf '# %s\n# timestamp filename\n' "$header" > "$out/$list"
  grep -v '^#' "$render/$list" | while read -r stamp file; do
    local new
    new=$(awk -v s="$stamp" -v o="$offset" 'BEGIN { printf "%.6f", s + o }')
    cp "$render/$file" "$out/$dir/$new.png"
    echo "$new $dir/$new.png" >> "$out/$list"
    echo "$(basename "$file" .png) $new"
  done
}
relist rgb.txt rgb "color images" > "$out/.stems"
relist depth.txt depth "depth maps" > /dev/null

awk -v o="$offset" '/^#/ { print; next } { $1 = sprintf("%.6f", $1 + o); print }' \
  "$render/groundtruth.txt" > "$out/groundtruth.txt"

for class_dir in "$render"/masks/*/; do
  class=$(basename "$class_dir")
  mkdir -p "$out/masks/$class"
  while read -r old new; do
    [ -f "$class_dir/$old.png" ] && cp "$class_dir/$old.png" "$out/masks/$class/$new.png"
  done < "$out/.stems"
done
rm "$out/.stems"

# The camera's keys only (the render's "mode" and "fps" are left out: the files say RGB-D).
python3 - "$render/calibration.json" "$out/calibration.json" <<'PY'
import json, sys
calibration = json.load(open(sys.argv[1]))
keys = ["fx", "fy", "cx", "cy", "width", "height", "depth_factor"]
json.dump({k: calibration[k] for k in keys}, open(sys.argv[2], "w"), indent=2)
PY
echo "render_as_user_data: $render -> $out (clock +$offset s)"
