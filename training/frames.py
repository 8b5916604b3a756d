"""Reading the frames a training run or a prediction needs, as small tensors.

A frame becomes its RGB image and one channel per class of the model's class order (1 where the
class is), both at a small size (the network is trained from scratch on a CPU), and per class three
numbers: the class's area and the centre of its pixels, from the full-size mask.
"""
import json
import os
import subprocess

import numpy as np
from PIL import Image

WIDTH, HEIGHT = 64, 48  # the network's input size (the paper's ResNet-50 takes 224 x 224)


def read_mask(path, label_ids):
    """The class's pixels in a mask file: nonzero, or the label ids of a label image."""
    if path is None:
        return None
    image = Image.open(path)
    values = np.array(image)  # a palette PNG gives its indices, as maskfarm reads it
    if values.ndim == 3:
        values = values[..., 0]
    if label_ids:
        return np.isin(values, label_ids)
    return values != 0


def frame_tensors(rgb_path, mask_paths, label_ids):
    """(3 + C, HEIGHT, WIDTH) uint8 and (3 C,) float32 for one frame."""
    rgb = Image.open(rgb_path).convert("RGB")
    small = np.asarray(rgb.resize((WIDTH, HEIGHT), Image.BILINEAR), dtype=np.uint8).transpose(2, 0, 1)
    channels, stats = [small], []
    for path, ids in zip(mask_paths, label_ids):
        mask = read_mask(path, ids)
        if mask is None:
            channels.append(np.zeros((1, HEIGHT, WIDTH), np.uint8))
            stats += [0.0, 0.5, 0.5]
            continue
        resized = Image.fromarray(mask.astype(np.uint8) * 255).resize((WIDTH, HEIGHT), Image.BOX)
        channels.append(np.asarray(resized, dtype=np.uint8)[None])
        ys, xs = np.nonzero(mask)
        area = mask.mean()
        stats += [float(area), float(xs.mean() / mask.shape[1]) if len(xs) else 0.5,
                  float(ys.mean() / mask.shape[0]) if len(ys) else 0.5]
    return np.concatenate(channels, 0), np.asarray(stats, np.float32)


def load_frames(rows, class_info):
    """Every row of a sequence: images (T, 3 + C, H, W) uint8, stats (T, 3 C) float32, stamps (T,)."""
    label_ids = [c.get("label_ids", []) for c in class_info]
    images, stats = [], []
    for row in rows:
        image, stat = frame_tensors(row["rgb"], row["masks"], label_ids)
        images.append(image)
        stats.append(stat)
    stamps = np.asarray([row["stamp"] for row in rows], np.float64)
    return np.stack(images), np.stack(stats), stamps


def sequence_frames(maskfarm, sequence_dir, classes):
    """`maskfarm frames` of a sequence folder, in the given class order."""
    out = subprocess.run([maskfarm, "frames", sequence_dir, "--classes", ",".join(classes)],
                         check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def find_maskfarm(given=None):
    """The maskfarm binary: as given, $MASKFARM, build/maskfarm beside this folder, or on PATH."""
    here = os.path.dirname(os.path.abspath(__file__))
    for candidate in (given, os.environ.get("MASKFARM"), os.path.join(here, "..", "build", "maskfarm")):
        if candidate and os.path.isfile(candidate):
            return candidate
    return "maskfarm"
