"""Footage degradations of the paper (Figs. 4 and 16), reproducible from a seed. Pure numpy.

- ``pixels``: 25 % of all pixels replaced by uniform random values;
- ``boxes``: box-shaped occlusions of random size and grey value in every view;
- ``corrupt``: a few consecutive frames stored completely wrong (wrong row stride, like a broken grab);
- ``paper``: the paper's combined test (Fig. 16): pixel noise and boxes in every view, and a corrupted run.
"""

from __future__ import annotations

import numpy as np

NOISES = ("pixels", "boxes", "corrupt", "paper")
PIXEL_FRACTION = 0.25


def _rng(seed: int, camera_index: int, frame: int) -> np.random.Generator:
    return np.random.default_rng([int(seed), int(camera_index), int(frame)])


def replace_pixels(image: np.ndarray, rng: np.random.Generator, fraction: float = PIXEL_FRACTION) -> np.ndarray:
    """(H, W, C) uint8 -> copy with ``fraction`` of its pixels (all channels) set to uniform random values."""
    out = image.copy()
    h, w = image.shape[:2]
    idx = rng.choice(h * w, size=int(round(fraction * h * w)), replace=False)
    flat = out.reshape(h * w, -1)
    flat[idx] = rng.integers(0, 256, size=(idx.size, flat.shape[1]), dtype=np.uint8)
    return out


def add_boxes(image: np.ndarray, rng: np.random.Generator, count: tuple[int, int] = (2, 5)) -> np.ndarray:
    """Copy with 2-5 filled boxes, each 4-22 % of the image width/height, uniform random grey."""
    out = image.copy()
    h, w = image.shape[:2]
    for _ in range(int(rng.integers(count[0], count[1] + 1))):
        bw, bh = int(rng.uniform(0.04, 0.22) * w), int(rng.uniform(0.04, 0.22) * h)
        x, y = int(rng.integers(0, w - bw + 1)), int(rng.integers(0, h - bh + 1))
        out[y:y + bh, x:x + bw] = int(rng.integers(0, 256))
    return out


def corrupt_image(image: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """The same bytes stored with a wrong row stride and a channel swap: a sheared, miscoloured frame."""
    h, w = image.shape[:2]
    shift = int(rng.integers(3, 12)) * (1 if rng.random() < 0.5 else -1)
    flat = image.reshape(-1)
    stride = (w + shift) * image.shape[2]
    n = (flat.size // stride) * stride
    sheared = flat[:n].reshape(-1, w + shift, image.shape[2])
    out = np.zeros_like(image)
    rows = min(h, sheared.shape[0])
    cols = min(w, w + shift)
    out[:rows, :cols] = sheared[:rows, :cols]
    return out[..., ::-1].copy()


def corrupt_frames(frames: range, seed: int, run: tuple[int, int] = (2, 4)) -> list[int]:
    """A run of 2-4 consecutive frame numbers (all views) that are stored wrongly; away from the ends."""
    rng = np.random.default_rng([int(seed), 16])
    n = len(frames)
    length = min(int(rng.integers(run[0], run[1] + 1)), max(1, n - 2))
    lo, hi = (1, n - length) if n > length + 1 else (0, max(1, n - length + 1))
    start = int(rng.integers(lo, max(lo + 1, hi)))
    return [frames[start + i] for i in range(length) if start + i < n]


def degrade(image: np.ndarray, noise: str | None, seed: int, camera_index: int, frame: int,
            corrupted: set[int] = frozenset()) -> np.ndarray:
    """Apply the named degradation to one footage image (uint8 (H, W, 3)); ``None`` returns it unchanged."""
    if noise is None:
        return image
    if noise not in NOISES:
        raise ValueError(f"unknown noise {noise!r}; choose one of {', '.join(NOISES)}")
    rng = _rng(seed, camera_index, frame)
    if noise == "pixels":
        return replace_pixels(image, rng)
    if noise == "boxes":
        return add_boxes(image, rng)
    if frame in corrupted:
        return corrupt_image(image, rng)
    return add_boxes(replace_pixels(image, rng), rng) if noise == "paper" else image
