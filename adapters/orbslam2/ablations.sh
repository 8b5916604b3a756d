#!/usr/bin/env bash
# ablations.sh DEST OUT: ORB-SLAM2 with switches that skip one of its steps each, to measure which
# of them its ranking of masks depends on (docs/orbslam2.md, "What ORB-SLAM2's ranking rests on").
# GPLv3, like the ORB-SLAM2 it edits: it lives beside the adapter and is never part of maskfarm.
#
# DEST is the kit's build folder with the adapter built (bench/orbslam2_kit.sh). OUT gets a copy of
# libORB_SLAM2.so whose LocalMapping.cc and Tracking.cc read ORBSLAM2_ABLATE, a comma-separated
# list of:
#   mpculling  LocalMapping::MapPointCulling        newpoints  LocalMapping::CreateNewMapPoints
#   fusion     LocalMapping::SearchInNeighbors      localba    Optimizer::LocalBundleAdjustment
#   kfculling  LocalMapping::KeyFrameCulling
#   outliers   the pose optimisation's outliers dropped from the frame before the keyframe
#              decision (ORB-SLAM2 keeps them in an RGB-D keyframe for bundle adjustment)
# and OUT/server-NAME.json, a farm config per switch (and "none", and "orbvo-like": the four steps
# orbvo leaves out, all at once) that runs DEST's adapter on that library: the adapter finds it
# first through LD_LIBRARY_PATH (its RUNPATH yields to it). The other objects are DEST's own, so
# with ORBSLAM2_ABLATE unset it is the kit's ORB-SLAM2. OUT/server-features-950.json and
# -1050.json run the kit's ORB-SLAM2 with 5 % fewer or more features (ORBSLAM2_SERVER_FEATURES):
# how far its ranking moves under a change that leaves every step in place.
#   build/bench/orbslam2_scores --config OUT/server-fusion.json --masks-from REF.jsonl --out F.jsonl
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: ablations.sh DEST OUT" >&2; exit 2; }
dest=$(cd "$1" && pwd)
mkdir -p "$2/obj" "$2/lib"
out=$(cd "$2" && pwd)
orb="$dest/src/ORB_SLAM2"
build="$orb/build/CMakeFiles/ORB_SLAM2.dir"
server=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["backend"]["command"])' \
         "$dest/maskfarm/server.json" 2>/dev/null || true)
[ -f "$build/link.txt" ] && [ -n "$server" ] ||
  { echo "ablations.sh: $dest: no ORB-SLAM2 build or server.json (run bench/orbslam2_kit.sh first)" >&2; exit 1; }

python3 - "$orb/src" "$out/obj" <<'PY'
import sys
src_dir, out_dir = sys.argv[1], sys.argv[2]
switch = '''#include <cstdlib>
#include <string>
namespace ORB_SLAM2
{
// maskfarm's ablation switches (adapters/orbslam2/ablations.sh), not ORB-SLAM2's.
static bool Ablated(const char* step)
{
    const char* list = getenv("ORBSLAM2_ABLATE");
    if(!list) return false;
    return (std::string(",") + list + ",").find(std::string(",") + step + ",") != std::string::npos;
}
'''
edits = {
    'LocalMapping.cc': [
        ('            MapPointCulling();', '            if(!Ablated("mpculling")) MapPointCulling();'),
        ('            CreateNewMapPoints();', '            if(!Ablated("newpoints")) CreateNewMapPoints();'),
        ('                SearchInNeighbors();', '                if(!Ablated("fusion")) SearchInNeighbors();'),
        ('                if(mpMap->KeyFramesInMap()>2)', '                if(mpMap->KeyFramesInMap()>2 && !Ablated("localba"))'),
        ('                KeyFrameCulling();', '                if(!Ablated("kfculling")) KeyFrameCulling();'),
    ],
    'Tracking.cc': [
        ('            // Check if we need to insert a new keyframe\n',
         '            if(Ablated("outliers"))\n'
         '                for(int i=0; i<mCurrentFrame.N; i++)\n'
         '                    if(mCurrentFrame.mvpMapPoints[i] && mCurrentFrame.mvbOutlier[i])\n'
         '                        mCurrentFrame.mvpMapPoints[i]=static_cast<MapPoint*>(NULL);\n'
         '            // Check if we need to insert a new keyframe\n'),
    ],
}
for name, pairs in edits.items():
    text = open(f'{src_dir}/{name}').read()
    for old, new in [('namespace ORB_SLAM2\n{\n', switch)] + pairs:
        if text.count(old) != 1:
            sys.exit(f'ablations.sh: {src_dir}/{name}: expected one "{old.strip()}", found {text.count(old)}')
        text = text.replace(old, new)
    open(f'{out_dir}/{name}', 'w').write(text)
PY

# Compiled and linked as DEST's library was (its CMake flags and link line), with the two objects
# replaced.
flags=$(sed -n 's/^CXX_DEFINES = //p; s/^CXX_INCLUDES = //p; s/^CXX_FLAGS = //p' "$build/flags.make" | tr '\n' ' ')
: > "$out/build.log"
pids=()
for name in LocalMapping Tracking; do
  # shellcheck disable=SC2086
  c++ $flags -c "$out/obj/$name.cc" -o "$out/obj/$name.cc.o" 2>> "$out/build.log" & pids+=($!)
done
for pid in "${pids[@]}"; do
  wait "$pid" || { echo "ablations.sh: the edited sources did not compile: $out/build.log" >&2; exit 1; }
done
link=$(sed "s#-o [^ ]*libORB_SLAM2.so#-o $out/lib/libORB_SLAM2.so#;
            s#CMakeFiles/ORB_SLAM2.dir/src/LocalMapping.cc.o#$out/obj/LocalMapping.cc.o#;
            s#CMakeFiles/ORB_SLAM2.dir/src/Tracking.cc.o#$out/obj/Tracking.cc.o#" "$build/link.txt")
(cd "$orb/build" && eval "$link") 2>> "$out/build.log" ||
  { echo "ablations.sh: the library did not link: $out/build.log" >&2; exit 1; }

for name in none mpculling newpoints fusion localba kfculling outliers orbvo-like features-950 features-1050; do
  setting="ORBSLAM2_ABLATE=$name"
  [ "$name" = orbvo-like ] && setting=ORBSLAM2_ABLATE=fusion,mpculling,kfculling,outliers
  [ "${name%-*}" = features ] && setting="ORBSLAM2_SERVER_FEATURES=${name#features-}"
  cat > "$out/server-$name.json" <<JSON
{
  "backend": {
    "type": "server",
    "command": "env LD_LIBRARY_PATH=$out/lib $setting $server",
    "mask_files": true,
    "mask_margin": 0
  },
  "run_timeout": 300
}
JSON
done
echo "$out"
