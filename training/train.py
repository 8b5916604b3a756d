#!/usr/bin/env python3
"""Trains the Temporal Masking Network on `maskfarm export` folders (docs/training.md).

  train.py EXPORT [EXPORT ...] --out MODEL.pt [--validation NAME,NAME] [--epochs 60] [--patience 8]
           [--batch 64] [--max-seconds S] [--recent 16] [--lr-patience 2] [--speed 1]
           [--seed 0 | --seeds 0,1,2]

Sequences are split, never rows: the validation sequences (default: every fifth by name, at least
one) only judge the epochs, and the best epoch's weights are saved (early stopping). Progress on
stderr; MODEL.pt holds the weights, the class order and the loss curves; MODEL.loss.png draws them.
With --seeds, one network per seed from one reading of the frames, trained side by side in as many
processes (one torch thread each unless --threads says otherwise: the small LSTM gains little from
a second thread, and three side by side on 2 cores took 14.5 s an epoch where one alone took 11 s):
MODEL.pt for the first seed, MODEL.seedN.pt for the others; predict.py --also takes their median.
"""
import argparse
import json
import multiprocessing
import os
import sys
import time

import torch
from torch import nn

import model as tmn
from dataset import HISTORY, RECENT, LabelDataset, SequenceBatches, collate_unique
from plot import plot_curves


def arguments(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("exports", nargs="+", help="maskfarm export folders (with export.json)")
    p.add_argument("--out", required=True, help="the model file to write")
    p.add_argument("--classes", help="the model's class order, comma-separated (default: the exports')")
    p.add_argument("--validation", help="sequences that only judge epochs, comma-separated")
    p.add_argument("--epochs", type=int, default=60)
    p.add_argument("--patience", type=int, default=8, help="epochs without a better validation loss")
    p.add_argument("--batch", type=int, default=64)
    p.add_argument("--lr", type=float, default=2e-3)
    p.add_argument("--lr-patience", type=int, default=2,
                   help="epochs without a better validation loss before the learning rate halves (0: never)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--seeds", help="several networks, one per seed, comma-separated (an ensemble for predict.py)")
    p.add_argument("--recent", type=int, default=RECENT,
                   help="rows just before a sample's last always in its history (0: the paper's uniform draw)")
    p.add_argument("--speed", type=float, default=1.0,
                   help="scale each training batch's motion stats by a factor within [1/S, S] (1: never)")
    p.add_argument("--no-images", action="store_true",
                   help="the per-class stats alone, no frame encoder (docs/training.md)")
    p.add_argument("--threads", type=int, default=0, help="torch threads (default: all cores)")
    p.add_argument("--max-seconds", type=float, default=0, help="no epoch starts after this many seconds of training")
    p.add_argument("--max-steps", type=int, default=0, help="stop after this many steps (tests)")
    args = p.parse_args(argv)
    for name in ("epochs", "patience", "batch"):
        if getattr(args, name) < 1:
            p.error(f"--{name} must be at least 1")
    if args.speed < 1.0:
        p.error("--speed must be at least 1")
    if not 0 <= args.recent <= HISTORY:
        p.error(f"--recent must be within 0..{HISTORY}")
    try:
        args.seed_list = [int(v) for v in args.seeds.split(",")] if args.seeds else [args.seed]
    except ValueError:
        p.error(f"--seeds: {args.seeds}: not comma-separated integers")
    if len(set(args.seed_list)) != len(args.seed_list):
        p.error(f"--seeds: {args.seeds}: a seed twice")
    return args


def model_path(out, seeds, seed):
    """MODEL.pt for the first seed, MODEL.seedN.pt for the others."""
    if seed == seeds[0]:
        return out
    stem, ext = os.path.splitext(out)
    return f"{stem}.seed{seed}{ext}"


def split(folders, classes, validation, recent):
    """Every sequence read once, and the names of the training and the validation sequences."""
    everything = LabelDataset(folders, classes=classes, flip=False, recent=recent)
    names = sorted(s.name for s in everything.sequences)
    if validation:
        held = validation.split(",")
        unknown = [n for n in held if n not in names]
        if unknown:
            raise SystemExit(f"train.py: --validation: no sequence {unknown[0]} in the exports")
    else:
        held = names[::5] if len(names) > 1 else []
    kept = [n for n in names if n not in held]
    if not kept:
        raise SystemExit("train.py: every sequence is a validation sequence: nothing to train on")
    return everything, kept, held


def weighted_loss(logits, batch):
    loss = nn.functional.binary_cross_entropy_with_logits(logits, batch["target"], reduction="none")
    weight = batch["weight"]
    return (loss * weight).sum() / weight.sum().clamp(min=1.0), weight.sum()


def run_epoch(net, dataset, optimiser, epoch, batch_size, seed, max_steps):
    dataset.set_epoch(epoch)
    batches = SequenceBatches(dataset, batch_size, shuffle=optimiser is not None, seed=seed)
    net.train(optimiser is not None)
    total, count, steps = 0.0, 0.0, 0
    with torch.set_grad_enabled(optimiser is not None):
        for indices in batches:
            batch = collate_unique(dataset, indices)
            logits = net(batch["images"], batch["stats"], batch["where"], batch["ages"])
            loss, weight = weighted_loss(logits, batch)
            if optimiser is not None:
                optimiser.zero_grad()
                loss.backward()
                optimiser.step()
            total += float(loss) * float(weight)
            count += float(weight)
            steps += 1
            if max_steps and steps >= max_steps:
                break
    return total / max(count, 1.0), steps


def fit(args, everything, kept, held, seed, out, tag=""):
    """Trains one network (torch's seed `seed`) with early stopping and saves its best epoch (the
    model's `seconds`: this training's, without the reading of the frames)."""
    torch.manual_seed(seed)
    if args.threads:
        torch.set_num_threads(args.threads)
    train = everything.subset(set(kept), flip=True, seed=seed, speed=args.speed)
    valid = everything.subset(set(held), flip=False, seed=seed) if held else None
    net = tmn.TemporalMaskingNet(train.classes, recent=args.recent, images=not args.no_images)
    optimiser = torch.optim.Adam(net.parameters(), lr=args.lr)
    # One sequence per batch makes the steps noisy (the validation loss jumped by 2x between
    # epochs at a fixed rate): halving the rate when it stops improving lets the last epochs settle.
    schedule = (torch.optim.lr_scheduler.ReduceLROnPlateau(optimiser, factor=0.5, patience=args.lr_patience)
                if args.lr_patience else None)
    curves = {"train": [], "validation": []}
    best, best_epoch, best_state = float("inf"), -1, None
    started = time.time()
    for epoch in range(args.epochs):
        train_loss, steps = run_epoch(net, train, optimiser, epoch, args.batch, seed, args.max_steps)
        valid_loss = run_epoch(net, valid, None, 0, args.batch, seed, 0)[0] if valid else train_loss
        if schedule:
            schedule.step(valid_loss)
        curves["train"].append(train_loss)
        curves["validation"].append(valid_loss)
        if valid_loss < best:
            best, best_epoch = valid_loss, epoch
            best_state = {k: v.clone() for k, v in net.state_dict().items()}
        rate = (time.time() - started) / (epoch + 1)
        print(f"train.py: {tag}epoch {epoch + 1}/{args.epochs}: train loss {train_loss:.4f}, validation {valid_loss:.4f}"
              f" (best {best:.4f} at {best_epoch + 1}), rate {optimiser.param_groups[0]['lr']:.1e}; {rate:.1f} s/epoch, ETA {rate * (args.epochs - epoch - 1):.0f} s",
              file=sys.stderr)
        if args.max_steps or epoch - best_epoch >= args.patience:
            break
        if args.max_seconds and time.time() - started + rate > args.max_seconds:
            print(f"train.py: {tag}stopped after epoch {epoch + 1}: the next would end past --max-seconds "
                  f"{args.max_seconds:.0f}", file=sys.stderr)
            break
    net.load_state_dict(best_state)
    seconds = time.time() - started
    tmn.save(net, out, {"curves": curves, "best_epoch": best_epoch, "seconds": seconds, "seed": seed, "speed": args.speed,
                        "train_sequences": kept, "validation_sequences": held, "exports": args.exports})
    plot_curves(curves, best_epoch, os.path.splitext(out)[0] + ".loss.png")
    print(json.dumps({"model": out, "seed": seed, "epochs": len(curves["train"]), "best_epoch": best_epoch + 1,
                      "validation_loss": best, "seconds": round(seconds, 1)}), flush=True)


def main(argv):
    args = arguments(argv)
    start = time.time()
    everything, kept, held = split(args.exports, args.classes.split(",") if args.classes else None,
                                   args.validation, args.recent)
    samples = len(everything.subset(set(kept), flip=False))
    print(f"train.py: {samples} samples of {len(kept)} sequences, validation {len(held)} sequences "
          f"({', '.join(held) or 'none'}), classes {everything.classes}; frames read in {time.time() - start:.0f} s",
          file=sys.stderr)
    seeds = args.seed_list
    if len(seeds) == 1:
        fit(args, everything, kept, held, seeds[0], args.out)
        return
    # Forked after the frames are read (numpy only: no torch thread pool exists yet to be copied
    # into a child), so every network shares them.
    if not args.threads:
        args.threads = 1
    context = multiprocessing.get_context("fork")
    workers = [context.Process(target=fit, args=(args, everything, kept, held, seed,
                                                 model_path(args.out, seeds, seed), f"seed {seed}: "))
               for seed in seeds]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join()
    failed = [seed for seed, worker in zip(seeds, workers) if worker.exitcode != 0]
    if failed:
        raise SystemExit(f"train.py: the network of seed {failed[0]} failed (exit {workers[seeds.index(failed[0])].exitcode})")


if __name__ == "__main__":
    main(sys.argv[1:])
