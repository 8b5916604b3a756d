#!/usr/bin/env python3
"""Held-out scores of temporal masks on scenes: every mask file of a scene run by `maskfarm slam`
on SLAM seeds no annotation used, median USM per mask; prints the table of docs/training.md (WHAT:
never, always, farm label, predicted, oracle), then any other WHAT (the bench's networks alone) in
a second table.

  score_masks.py --maskfarm BIN --seeds 1001,1002,... --scene NAME=DIR --mask NAME:WHAT=FILE ... [--json OUT]
"""
import argparse
import json
import statistics
import subprocess
import sys


def score(maskfarm, sequence, mask, seed, cache):
    out = subprocess.run([maskfarm, "slam", "--sequence", sequence, "--mask", mask, "--seed", str(seed),
                          "--out", "/dev/null", "--json", "--cache", cache], capture_output=True, text=True)
    if out.returncode != 0:
        raise SystemExit(f"score_masks.py: {sequence} with {mask}: maskfarm slam failed: {out.stderr.strip()}")
    return json.loads(out.stdout.splitlines()[-1]).get("usm") or 0.0


def print_others(table, columns):
    """Masks besides the table's five (an ensemble's members, say): their USM per scene and their
    mean - farm label."""
    others = [w for w in dict.fromkeys(w for row in table.values() for w in row) if w not in columns]
    if not others:
        return
    print("\n| scene | " + " | ".join(others) + " |")
    print("|---" * (len(others) + 1) + "|")
    for scene, row in table.items():
        print(f"| {scene} | " + " | ".join(f"{row[w]['usm']:.3f}" if w in row else "-" for w in others) + " |")
    for w in others:
        print_mean_gap(table, w)


def print_mean_gap(table, what):
    gaps = [row[what]["usm"] - row["farm label"]["usm"] for row in table.values() if what in row]
    print(f"mean {what} - farm label: {statistics.mean(gaps):+.3f} over {len(gaps)} scenes")


def main(argv):
    p = argparse.ArgumentParser()
    p.add_argument("--maskfarm", required=True)
    p.add_argument("--seeds", required=True)
    p.add_argument("--scene", action="append", default=[], help="NAME=SEQUENCE_DIR")
    p.add_argument("--mask", action="append", default=[], help="SCENE:WHAT=MASK_FILE")
    p.add_argument("--cache-dir", default="/tmp")
    p.add_argument("--json")
    args = p.parse_args(argv)
    seeds = [int(s) for s in args.seeds.split(",")]
    scenes = dict(s.split("=", 1) for s in args.scene)
    table = {}
    for entry in args.mask:
        key, path = entry.split("=", 1)
        scene, what = key.split(":", 1)
        cache = f"{args.cache_dir}/{scene}.cache"
        usms = [score(args.maskfarm, scenes[scene], path, seed, cache) for seed in seeds]
        table.setdefault(scene, {})[what] = {"usm": statistics.median(usms), "runs": usms}
        print(f"score_masks.py: {scene} {what}: {statistics.median(usms):.3f}", file=sys.stderr)
    columns = ["never", "always", "farm label", "predicted", "oracle"]
    print("| scene | " + " | ".join(columns) + " | predicted - better baseline | predicted - farm label |")
    print("|---" * (len(columns) + 3) + "|")
    for scene, row in table.items():
        v = {c: row[c]["usm"] for c in columns if c in row}
        base = max(v["never"], v["always"])
        cells = " | ".join(f"{v[c]:.3f}" if c in v else "-" for c in columns)
        print(f"| {scene} | {cells} | {v['predicted'] - base:+.3f} | {v['predicted'] - v['farm label']:+.3f} |")
    print()
    print_mean_gap(table, "predicted")
    print_others(table, columns)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(table, f, indent=1)


if __name__ == "__main__":
    main(sys.argv[1:])
