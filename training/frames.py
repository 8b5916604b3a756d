"""Reading the frames a training run or a prediction needs, as small tensors.

A frame becomes its RGB image, its motion (how much each pixel changed since the row before) and
one channel per class of the model's class order (1 where the class is), all at a small size (the
network is trained from scratch on a CPU), and per class five numbers: the class's area and the
centre of its pixels, from the full-size mask, and how fast the image moves on the class's pixels
and off them (the median normal flow, pixels per row at the motion's size: the change of a pixel
over its gradient, where the gradient is strong enough to say; texture-rich and plain surfaces
moving alike give alike figures, where the change alone would not).

Why the motion: what decides a label is whether a class moves against the scene, and a single
frame cannot show that. An object that walks with the camera stays put in the image while the room
behind it slides by; one that stands still slides with the room. The paper's network sees frames
one at a time through a pretrained ResNet-50 and must infer this from its features over time; a
small CNN trained from scratch on a few scenes did not (docs/training.md), so each frame carries
its difference to the row before, as two-stream action networks carry optical flow.
"""
import json
import os
import subprocess

import numpy as np
from PIL import Image, ImageFilter

from ego_motion import EgoMotion, inverse_depth

WIDTH, HEIGHT = 64, 48  # the network's input size (the paper's ResNet-50 takes 224 x 224)
MOTION_WIDTH, MOTION_HEIGHT = 160, 120  # where the motion is measured: fine enough for texture
MOTION_GAIN = 4.0  # grey-level change x gain, clipped to 255, in the motion channel
IMAGE_CHANNELS = 4  # RGB and motion, before the class channels
# area, centre x, centre y, motion on the class, motion off it, and how far the motion on the class
# and off every class is from a still surface's (ego_motion.py)
STATS_PER_CLASS = 7
CENTRE_X = 1  # the offset of centre x within a class's stats (mirrored by flips)
AGAINST_STILL = 5  # the offset of the motion on the class against a still surface's
MOTION_STATS = (3, 4, 5, 6)  # the offsets of the stats that scale with the camera's speed
STRONG_GRADIENT = 2.0  # grey levels per pixel: weaker gradients say nothing of the flow
FLOW_PIXELS = 20  # fewer strong pixels than this: no flow (0)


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


def grey(rgb):
    """The grey image at the motion's size, a little blurred (the flow is a derivative), float32."""
    small = rgb.convert("L").resize((MOTION_WIDTH, MOTION_HEIGHT), Image.BOX)
    return np.asarray(small.filter(ImageFilter.GaussianBlur(1.0)), np.float32)


class Motion:
    """What changed between a row and the one before it (nothing, for a first row)."""

    def __init__(self, current, previous):
        if previous is None:
            previous = current
        self.change = current - previous
        self.gy, self.gx = np.gradient((current + previous) / 2)
        self.gradient = np.hypot(self.gx, self.gy)
        self.strong = self.gradient > STRONG_GRADIENT

    def channel(self):
        """|change| x gain at the network's size, uint8 (1, HEIGHT, WIDTH)."""
        scaled = np.minimum(np.abs(self.change) * MOTION_GAIN, 255).astype(np.uint8)
        return np.asarray(Image.fromarray(scaled).resize((WIDTH, HEIGHT), Image.BOX), np.uint8)[None]

    def flow(self, where):
        """The median normal flow over `where`'s strong pixels, pixels per row."""
        pixels = self.strong & where
        if pixels.sum() < FLOW_PIXELS:
            return 0.0
        return float(np.median(np.abs(self.change[pixels]) / self.gradient[pixels]))


def frame_tensors(rgb_path, depth_path, mask_paths, label_ids, camera, previous_grey):
    """(IMAGE_CHANNELS + C, HEIGHT, WIDTH) uint8, (STATS_PER_CLASS C,) float32 and the frame's grey
    image (the next row's previous) for one frame."""
    rgb = Image.open(rgb_path).convert("RGB")
    small = np.asarray(rgb.resize((WIDTH, HEIGHT), Image.BILINEAR), dtype=np.uint8).transpose(2, 0, 1)
    current = grey(rgb)
    motion = Motion(current, previous_grey)
    masks = [read_mask(path, ids) for path, ids in zip(mask_paths, label_ids)]
    mask_images = [Image.fromarray(m.astype(np.uint8) * 255) if m is not None else None for m in masks]
    # Each class's share of every motion-size pixel, once per class.
    shares = [np.asarray(i.resize((MOTION_WIDTH, MOTION_HEIGHT), Image.BOX)) if i is not None else None for i in mask_images]
    # The camera's motion is fit off every class, and off their borders (a pixel partly a class).
    touched = [share > 0 for share in shares if share is not None]
    off_every_class = ~np.logical_or.reduce(touched) if touched else np.ones(current.shape, bool)
    ego = None
    if camera is not None:
        depth = inverse_depth(depth_path, camera, MOTION_WIDTH, MOTION_HEIGHT)
        ego = EgoMotion(motion.change, motion.gx, motion.gy, motion.strong, depth, camera, off_every_class)
    against_still_off = ego.residual_on(off_every_class) if ego else 0.0
    channels, stats = [small, motion.channel()], []
    for mask, image, share in zip(masks, mask_images, shares):
        if mask is None:
            channels.append(np.zeros((1, HEIGHT, WIDTH), np.uint8))
            stats += [0.0, 0.5, 0.5, 0.0, motion.flow(np.ones(current.shape, bool)), 0.0, against_still_off]
            continue
        channels.append(np.asarray(image.resize((WIDTH, HEIGHT), Image.BOX), dtype=np.uint8)[None])
        on = share >= 128  # mostly the class
        ys, xs = np.nonzero(mask)
        stats += [float(mask.mean()), float(xs.mean() / mask.shape[1]) if len(xs) else 0.5,
                  float(ys.mean() / mask.shape[0]) if len(ys) else 0.5,
                  motion.flow(on), motion.flow(~on),
                  ego.residual_on(on) if ego else 0.0, against_still_off]
    return np.concatenate(channels, 0), np.asarray(stats, np.float32), current


def load_frames(rows, class_info, camera=None):
    """Every row of a sequence, in order (the motion is to the row before): images
    (T, IMAGE_CHANNELS + C, H, W) uint8, stats (T, STATS_PER_CLASS C) float32, stamps (T,).
    `camera`: the export's, for the motion against a still surface (none: those stats are 0)."""
    label_ids = [c.get("label_ids", []) for c in class_info]
    images, stats, previous = [], [], None
    for row in rows:
        image, stat, previous = frame_tensors(row["rgb"], row.get("depth"), row["masks"], label_ids, camera, previous)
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
