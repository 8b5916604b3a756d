"""The labels of one or more `maskfarm export` folders as training samples (docs/training.md).

A sample is the paper's: for a row k (a frame the sequence kept), 49 earlier rows and row k, in
time order. The paper draws the 49 from all earlier rows; here, by default, the 16 rows just
before k are always among them and the other 33 are drawn from the rest (`RECENT`; 0 is the
paper's way): drawn from 300 rows, the paper's 49 leave on average one row in six of the last
second, where a switch shows (not shown to help on its own yet: docs/training.md). Its target is
the label of row k, one 0/1 per class ("1: mask the class"), and its weight is 1 for a class
whose label is evidence and 0 for one that is not (absent from the sequence, never present, or no
evidence: the export's `informative`). Rows k < 49 have fewer
earlier rows than 49: all of them, the first repeated in front. With `flip`, half the samples are
mirrored left to right (images, masks, the centres of the classes), as the paper augments. With
`speed` > 1, every batch's motion stats are scaled by one factor drawn log-uniformly from
[1/speed, speed]: as if its scene were filmed by a faster or slower camera (image motion, and the
residual of a still surface, scale with it), so that a network has to go by how a class's motion
stands against its history and the background's rather than by a scene's levels. Measured not
to help on our scenes (docs/training.md); off by default.
"""
import csv
import json
import os
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import torch
from torch.utils.data import Dataset, Sampler

from frames import CENTRE_X, MOTION_STATS, STATS_PER_CLASS, load_frames

HISTORY = 49  # earlier rows per sample; a sample is HISTORY + 1 rows
RECENT = 16  # of them, the rows just before the last, always in (0: the paper's uniform draw)


def read_export(folder):
    """export.json and, per sequence, its metadata and label matrix in the export's class order."""
    with open(os.path.join(folder, "export.json")) as f:
        manifest = json.load(f)
    if manifest.get("format", {}).get("version") != 2:
        raise ValueError(f"{folder}/export.json: not a maskfarm export of version 2 (re-export it)")
    sequences = []
    for entry in manifest["sequences"]:
        name, kind = entry["name"], manifest["label_format"]
        meta_path = os.path.join(folder, name + (".json" if kind == "json" else ".meta.json"))
        with open(meta_path) as f:
            meta = json.load(f)
        if kind == "json":
            labels = np.asarray([[-1 if v is None else v for v in row] for row in meta["labels"]], np.int8)
        elif kind == "npy":
            labels = np.load(os.path.join(folder, name + ".npy")).astype(np.int8)
        else:
            with open(os.path.join(folder, name + ".csv"), newline="") as f:
                rows = list(csv.DictReader(f))
            labels = np.asarray([[int(r["label." + c]) if r["label." + c] != "" else -1 for c in meta["classes"]]
                                 for r in rows], np.int8).reshape(len(rows), len(meta["classes"]))
        if labels.shape != (len(meta["frames"]), len(meta["classes"])):
            raise ValueError(f"{meta_path}: {labels.shape} labels for {len(meta['frames'])} rows")
        sequences.append((meta, labels))
    return manifest, sequences


def history_rows(k, rng, recent=RECENT):
    """The rows of the sample of row k: HISTORY earlier rows (distinct, sorted) and k; the last
    `recent` of them are the rows just before k, the others drawn from the rows before those."""
    if k >= HISTORY:
        far = np.sort(rng.choice(k - recent, HISTORY - recent, replace=False))
        earlier = np.concatenate([far, np.arange(k - recent, k)])
    else:
        earlier = np.concatenate([np.zeros(HISTORY - k, np.int64), np.arange(k)])
    return np.append(earlier, k)


def class_order(meta, classes):
    """Per class of `classes`, its column in the sequence's own order (None: not in it)."""
    return [meta["classes"].index(c) if c in meta["classes"] else None for c in classes]


def info_in_order(meta, classes):
    """The sequence's class info in `classes`' order (a class not in it: not informative)."""
    return [meta["class_info"][i] if i is not None else {"name": c, "informative": False}
            for i, c in zip(class_order(meta, classes), classes)]


def frames_in_order(meta, classes):
    """load_frames' arguments for a sequence: its rows and class info in `classes`' order, its camera."""
    order = class_order(meta, classes)
    rows = [dict(row, masks=[row["masks"][i] if i is not None else None for i in order]) for row in meta["frames"]]
    return rows, info_in_order(meta, classes), meta.get("camera")


def read_frames(loaded, classes):
    """Every sequence's frames, read by a process per core (decoding them is most of the time)."""
    arguments = [frames_in_order(meta, classes) for meta, _ in loaded]
    workers = min(len(arguments), os.cpu_count() or 1)
    if workers < 2:
        return [load_frames(*a) for a in arguments]
    with ProcessPoolExecutor(workers) as pool:
        return list(pool.map(load_frames, *zip(*arguments)))


class SequenceData:
    """One sequence's rows as tensors, in the dataset's class order."""

    def __init__(self, meta, labels, classes, frames):
        self.name = meta["sequence"]
        order = class_order(meta, classes)
        info = info_in_order(meta, classes)
        self.images, self.stats, self.stamps = frames
        rows = len(self.stamps)
        self.targets = np.zeros((rows, len(classes)), np.float32)
        self.weights = np.zeros((rows, len(classes)), np.float32)
        for j, i in enumerate(order):
            if i is None or not info[j]["informative"]:
                continue
            column = labels[:, i]
            self.targets[:, j] = column == 1
            self.weights[:, j] = column >= 0


class LabelDataset(Dataset):
    """Samples of the exports' rows. `classes`: the model's order (default: the exports' classes
    as they first appear); `sequences`: only these names."""

    def __init__(self, folders, classes=None, sequences=None, flip=True, seed=0, recent=RECENT, speed=1.0):
        loaded = []
        order = list(classes or [])
        for folder in folders:
            manifest, seqs = read_export(folder)
            if classes is None:
                order += [c for c in manifest["classes"] if c not in order]
            loaded += [(meta, labels) for meta, labels in seqs if sequences is None or meta["sequence"] in sequences]
        if not loaded:
            raise ValueError(f"{', '.join(folders)}: no labelled sequence to train on")
        self.classes = order
        frames = read_frames(loaded, order)
        self.sequences = [SequenceData(meta, labels, order, f) for (meta, labels), f in zip(loaded, frames)]
        self.items = [(s, k) for s, data in enumerate(self.sequences) for k in range(len(data.stamps))]
        self.flip = flip
        self.seed = seed
        self.recent = recent
        self.speed = speed
        self.epoch = 0

    def subset(self, names, flip, seed=0, speed=1.0):
        """The samples of these sequences only, sharing the frames already read."""
        part = LabelDataset.__new__(LabelDataset)
        part.classes, part.flip, part.seed, part.epoch, part.recent = self.classes, flip, seed, 0, self.recent
        part.speed = speed
        part.sequences = [data for data in self.sequences if data.name in names]
        part.items = [(s, k) for s, data in enumerate(part.sequences) for k in range(len(data.stamps))]
        return part

    def set_epoch(self, epoch):
        """Other earlier rows and flips for every epoch, the same for the same epoch."""
        self.epoch = epoch

    def __len__(self):
        return len(self.items)

    def draw(self, index):
        """The sample's sequence, rows and flip, without its tensors."""
        s, k = self.items[index]
        rng = np.random.default_rng([self.seed, self.epoch, s, k])
        rows = history_rows(k, rng, self.recent)
        flip = bool(self.flip and rng.random() < 0.5)
        return s, rows, flip

    def __getitem__(self, index):
        s, rows, flip = self.draw(index)
        data = self.sequences[s]
        images = torch.from_numpy(data.images[rows])
        stats = torch.from_numpy(data.stats[rows].copy())
        if flip:
            images, stats = mirrored(images, stats)
        k = rows[-1]
        return {"images": images, "stats": stats, "ages": torch.from_numpy(age_features(data.stamps, rows)),
                "target": torch.from_numpy(data.targets[k]), "weight": torch.from_numpy(data.weights[k]),
                "sequence": s, "rows": torch.from_numpy(rows), "flip": flip}


def mirrored(images, stats):
    """Frames flipped left to right: the images, motion and masks, and the centres of the classes."""
    stats = stats.clone()
    stats[:, CENTRE_X::STATS_PER_CLASS] = 1.0 - stats[:, CENTRE_X::STATS_PER_CLASS]
    return torch.flip(images, dims=[3]), stats


def speed_factors(dataset, first, width):
    """(width,) multipliers of a batch's stats: one factor on every class's motion stats, 1 on the
    others; drawn from the epoch and the batch's first sample, so an epoch is the same again."""
    rng = np.random.default_rng([dataset.seed, dataset.epoch, int(first), 7])
    factor = float(np.exp(rng.uniform(-np.log(dataset.speed), np.log(dataset.speed))))
    factors = np.ones(width, np.float32)
    for offset in MOTION_STATS:
        factors[offset::STATS_PER_CLASS] = factor
    return torch.from_numpy(factors)


def age_features(stamps, rows):
    """How long before the sample's last row each row was, seconds (the history is sparse)."""
    return (stamps[rows[-1]] - stamps[rows]).astype(np.float32)[:, None]


class SequenceBatches(Sampler):
    """Batches of samples of one sequence each, so the frame encoder runs once per frame a batch
    holds (at most the sequence's rows) instead of once per sample and row."""

    def __init__(self, dataset, batch_size, shuffle=True, seed=0):
        self.dataset, self.batch_size, self.shuffle, self.seed = dataset, batch_size, shuffle, seed

    def __iter__(self):
        rng = np.random.default_rng([self.seed, self.dataset.epoch])
        by_sequence = {}
        for i, (s, _) in enumerate(self.dataset.items):
            by_sequence.setdefault(s, []).append(i)
        batches = []
        for indices in by_sequence.values():
            indices = rng.permutation(indices) if self.shuffle else np.asarray(indices)
            batches += [indices[i:i + self.batch_size].tolist() for i in range(0, len(indices), self.batch_size)]
        order = rng.permutation(len(batches)) if self.shuffle else range(len(batches))
        return iter([batches[i] for i in order])

    def __len__(self):
        return sum((n + self.batch_size - 1) // self.batch_size
                   for n in np.bincount([s for s, _ in self.dataset.items]))


def collate_unique(dataset, indices):
    """A batch as the network takes it: the distinct frames (with their flips) once, and per
    sample where its rows are among them."""
    draws = [dataset.draw(i) for i in indices]
    keys, where = {}, []
    for s, rows, flip in draws:
        where.append([keys.setdefault((s, int(r), flip), len(keys)) for r in rows])
    images = np.stack([dataset.sequences[s].images[r] for s, r, _ in keys])
    stats = np.stack([dataset.sequences[s].stats[r] for s, r, _ in keys])
    flips = np.asarray([f for _, _, f in keys])
    images = torch.from_numpy(images)
    stats = torch.from_numpy(stats.copy())
    if flips.any():
        images[flips], stats[flips] = mirrored(images[flips], stats[flips])
    if dataset.speed > 1.0:
        stats *= speed_factors(dataset, indices[0], stats.shape[1])
    ages = np.stack([age_features(dataset.sequences[s].stamps, rows) for s, rows, _ in draws])
    targets = np.stack([dataset.sequences[s].targets[rows[-1]] for s, rows, _ in draws])
    weights = np.stack([dataset.sequences[s].weights[rows[-1]] for s, rows, _ in draws])
    return {"images": images, "stats": stats, "where": torch.as_tensor(where), "ages": torch.from_numpy(ages),
            "target": torch.from_numpy(targets), "weight": torch.from_numpy(weights)}
