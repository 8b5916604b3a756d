"""How far a class's image motion is from what the camera's own motion gives a still object at its
depth: the "does it move against the scene" a label turns on, measured instead of learnt.

Between two rows the camera moves by a small rotation w and translation t; a still point at inverse
depth p, at normalised image coordinates (x, y), then moves in the image by (the instantaneous
motion field, Longuet-Higgins and Prazdny)
    u = fx (p (-tx + x tz) + x y wx - (1 + x^2) wy + y wz)
    v = fy (p (-ty + y tz) + (1 + y^2) wx - x y wy - x wz),
which is linear in (t, w) once the depth is known. With brightness constancy (the grey-level
change It = -(Ix u + Iy v)) every textured background pixel is one linear equation in the six;
their least-squares solution, refit on the pixels it explains, is the camera's motion, and a
pixel's residual over its gradient is how far (pixels per row, along the gradient) its motion is
from a still surface's. An object that walks with the camera, stands still while the camera turns,
or starts to move gives a residual on its pixels that a still one does not, whatever the camera
does. Without depth (monocular) every pixel is taken at the same depth: rotation and a plane.
"""
import numpy as np
from PIL import Image

MIN_PIXELS = 30  # fewer textured background pixels than this: no fit (residuals 0)
REFITS = 2  # refits on the pixels within KEEP x the median residual
KEEP = 2.5


class EgoMotion:
    """The camera's motion between two rows, fit on the background, and the residual per pixel."""

    def __init__(self, change, gx, gy, strong, inverse_depth, camera, background):
        height, width = change.shape
        scale_x, scale_y = width / camera["width"], height / camera["height"]
        fx, fy = camera["fx"] * scale_x, camera["fy"] * scale_y
        cx, cy = (camera["cx"] + 0.5) * scale_x - 0.5, (camera["cy"] + 0.5) * scale_y - 0.5
        xs, ys = np.meshgrid((np.arange(width) - cx) / fx, (np.arange(height) - cy) / fy)
        self.valid = strong & (inverse_depth > 0)
        fxgx, fygy, p = fx * gx, fy * gy, inverse_depth
        # Per pixel, the grey-level change each unit of (tx, ty, tz, wx, wy, wz) gives.
        basis = np.stack([-p * fxgx, -p * fygy, p * (fxgx * xs + fygy * ys),
                          fxgx * xs * ys + fygy * (1 + ys * ys), -fxgx * (1 + xs * xs) - fygy * xs * ys,
                          fxgx * ys - fygy * xs], -1)
        gradient = np.maximum(np.hypot(gx, gy), 1e-6)
        self.motion = self._fit(basis, change, gradient, self.valid & background)
        self.residual = np.abs(change + basis @ self.motion) / gradient if self.motion is not None else None

    @staticmethod
    def _fit(basis, change, gradient, pixels):
        a = basis[pixels] / gradient[pixels, None]  # rows in normal-flow units, as the residual
        b = -change[pixels] / gradient[pixels]
        keep = np.ones(len(b), bool)
        motion = None
        for _ in range(REFITS + 1):
            if keep.sum() < MIN_PIXELS:
                return motion
            motion = np.linalg.lstsq(a[keep], b[keep], rcond=None)[0]
            error = np.abs(a @ motion - b)
            keep = error <= KEEP * np.median(error[keep]) + 1e-6
        return motion

    def residual_on(self, where):
        """The median residual over `where`'s textured pixels with depth; 0 without a fit."""
        if self.residual is None:
            return 0.0
        pixels = self.valid & where
        if pixels.sum() < MIN_PIXELS:
            return 0.0
        return float(np.median(self.residual[pixels]))


def inverse_depth(path, camera, width, height):
    """1 / depth (1/m) at (width, height), 0 where there is none; 1 everywhere without a file."""
    if path is None:
        return np.ones((height, width), np.float32)
    raw = np.asarray(Image.open(path), np.float32)
    small = np.asarray(Image.fromarray(raw, mode="F").resize((width, height), Image.NEAREST), np.float32)
    metres = small / camera.get("depth_factor", 5000.0)
    return np.where(metres > 0, 1.0 / np.maximum(metres, 1e-6), 0.0).astype(np.float32)
