#!/usr/bin/env python3
"""A temporal mask for a sequence the network never saw, from its frames and class masks alone
(no ground truth, no SLAM run), in the format `maskfarm slam --mask` reads (docs/training.md).

  predict.py MODEL.pt SEQUENCE_DIR OUT.txt [--also MODEL2.pt ...] [--members] [--maskfarm BIN] [--draws 3]
             [--smooth 9] [--probabilities P.json]

Each row k is decided from a sample of it as in training (49 earlier rows and k, drawn as the
model was trained: the rows just before k always among them unless it was trained the paper's
way), averaged over `draws` seeded draws of the earlier rows; with `--also`, the median of that
over several models of one class order (an ensemble: networks trained alike from other seeds
disagree on the few rows that decide a scene, docs/training.md). Then each class's decisions are
smoothed by a majority over `smooth` rows (a mask that flickers costs the SLAM more than it
saves). A class of the sequence the model does not know is never masked, and said.
"""
import argparse
import json
import os
import sys

import numpy as np
import torch

import model as tmn
from dataset import age_features, history_rows
from frames import find_maskfarm, load_frames, sequence_frames


def arguments(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("model")
    p.add_argument("sequence")
    p.add_argument("out")
    p.add_argument("--also", action="append", default=[], metavar="MODEL",
                   help="another model of the same classes and draw: each row's probability is the median over the models")
    p.add_argument("--maskfarm", help="the maskfarm binary (default: $MASKFARM, build/maskfarm, PATH)")
    p.add_argument("--draws", type=int, default=3)
    p.add_argument("--smooth", type=int, default=9, help="rows of the majority filter (1: none)")
    p.add_argument("--threshold", type=float, default=0.5)
    p.add_argument("--probabilities", help="also write the per-row probabilities here (JSON)")
    p.add_argument("--members", action="store_true",
                   help="also write each model's own mask, OUT.member<i>.txt (0: MODEL.pt, then the --also ones)")
    args = p.parse_args(argv)
    if args.draws < 1 or args.smooth < 1:
        p.error("--draws and --smooth must be at least 1")
    return args


def probabilities(net, images, stats, stamps, draws):
    """(rows, classes) mean sigmoid over `draws` samples of every row."""
    rows = len(stamps)
    out = np.zeros((rows, len(net.classes)), np.float32)
    with torch.no_grad():
        images_t, stats_t = torch.from_numpy(images), torch.from_numpy(stats)
        for draw in range(draws):
            rng = np.random.default_rng([draw, 7])
            for start in range(0, rows, 64):
                ks = range(start, min(rows, start + 64))
                where = np.stack([history_rows(k, rng, net.recent) for k in ks])
                ages = np.stack([age_features(stamps, w) for w in where])
                logits = net(images_t, stats_t, torch.from_numpy(where), torch.from_numpy(ages))
                out[start:start + len(ks)] += torch.sigmoid(logits).numpy()
    return out / draws


def majority(bits, window):
    if window <= 1:
        return bits
    half = window // 2
    padded = np.pad(bits.astype(np.int32), (half, half), mode="edge")
    sums = np.convolve(padded, np.ones(window, np.int32), mode="valid")
    return (sums * 2 > window).astype(np.uint8)


def load_models(paths):
    """The models of an ensemble; exits with one line if one cannot be used or they differ in what
    they read (classes, how samples are drawn)."""
    nets = []
    for path in paths:
        try:
            net, _ = tmn.load(path)
        except ValueError as unusable:
            sys.exit(f"predict.py: {unusable}")
        if nets and (net.classes != nets[0].classes or net.recent != nets[0].recent):
            sys.exit(f"predict.py: {path}: classes {net.classes} (recent {net.recent}) differ from {paths[0]}'s "
                     f"{nets[0].classes} (recent {nets[0].recent}): not one ensemble")
        nets.append(net)
    return nets


def main(argv):
    args = arguments(argv)
    nets = load_models([args.model] + args.also)
    net = nets[0]
    frames = sequence_frames(find_maskfarm(args.maskfarm), args.sequence, net.classes)
    images, stats, stamps = load_frames(frames["frames"], frames["class_info"], frames.get("camera"))
    # The median over the models: one network sure of a wrong reading on a few rows does not outvote
    # the others (the mean took seed 1's, docs/training.md).
    each = np.stack([probabilities(n, images, stats, stamps, args.draws) for n in nets])
    p = np.median(each, axis=0)
    for name in frames["sequence_classes"]:
        if name not in net.classes:
            print(f"predict.py: {args.sequence}: class {name} is not one the model knows: never masked", file=sys.stderr)
    columns = mask_columns(p, frames["sequence_classes"], net.classes, args)
    write_mask(args.out, columns)
    if args.members:
        for i, member in enumerate(each):
            write_mask(member_path(args.out, i), mask_columns(member, frames["sequence_classes"], net.classes, args))
    if args.probabilities:
        with open(args.probabilities, "w") as f:
            json.dump({"classes": net.classes, "rows": p.round(4).tolist()}, f)
    masked = {n: int(c.sum()) for n, c in zip(frames["sequence_classes"], columns)}
    print(f"predict.py: {args.sequence}: {len(stamps)} rows, masked per class {masked} -> {args.out}", file=sys.stderr)


def mask_columns(p, sequence_classes, model_classes, args):
    """Per class of the sequence (its own order), the smoothed decisions; 0 for a class the model
    does not know."""
    return [majority(p[:, model_classes.index(name)] >= args.threshold, args.smooth) if name in model_classes
            else np.zeros(len(p), np.uint8) for name in sequence_classes]


def write_mask(path, columns):
    with open(path, "w") as f:
        f.write(json.dumps(["".join(str(int(b)) for b in c) for c in columns]) + "\n")


def member_path(out, i):
    """OUT.txt -> OUT.member<i>.txt: model i's own mask (0 is MODEL.pt, then the --also ones)."""
    stem, ext = os.path.splitext(out)
    return f"{stem}.member{i}{ext}"


if __name__ == "__main__":
    main(sys.argv[1:])
