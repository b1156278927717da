"""Synthetic segmentation scenes: a person-like blob (torso ellipse + two legs) on a close-coloured
background with a darker shadow, Gaussian noise, and optional background stripes, impulse noise and a
box occlusion. All images are (480, 640, 3) uint8 RGB."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import pytest

H, W = 480, 640
FG = np.array([150.0, 100.0, 85.0])
BG = np.array([120.0, 110.0, 100.0])


@dataclass
class Scene:
    image: np.ndarray        # (H, W, 3) uint8
    truth: np.ndarray        # (H, W) bool true object
    plate: np.ndarray        # (H, W, 3) uint8 clean background plate (noise σ/3: an averaged plate)
    prior: np.ndarray        # (H, W) bool truth shifted by (10, 10) px and dilated by 3 px


def blob_mask() -> np.ndarray:
    m = np.zeros((H, W), np.uint8)
    cv2.ellipse(m, (320, 220), (70, 110), 0, 0, 360, 1, -1)
    cv2.rectangle(m, (280, 300), (305, 420), 1, -1)
    cv2.rectangle(m, (335, 300), (360, 420), 1, -1)
    return m.astype(bool)


def shifted_dilated(mask: np.ndarray, shift: int = 10, grow: int = 3) -> np.ndarray:
    m = np.roll(mask, (shift, shift), axis=(0, 1)).astype(np.uint8)
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * grow + 1, 2 * grow + 1))
    return cv2.dilate(m, k).astype(bool)


def make_scene(seed: int = 0, noise: float = 6.0, stripes: bool = False, impulse: float = 0.0,
               occlusion: bool = False) -> Scene:
    rng = np.random.default_rng(seed)
    truth = blob_mask()
    plate = np.empty((H, W, 3))
    plate[:] = BG
    plate += np.linspace(-10.0, 10.0, W)[None, :, None]
    if stripes:  # background stripes of nearly the object's colour
        for x in range(150, 500, 36):
            plate[:, x:x + 12] = FG + np.array([-4.0, 3.0, 3.0])
    img = plate.copy()
    shadow = np.zeros((H, W), np.uint8)
    cv2.ellipse(shadow, (380, 430), (90, 25), 0, 0, 360, 1, -1)
    img[shadow.astype(bool) & ~truth] *= 0.6
    img[truth] = FG
    img += rng.normal(0.0, noise, img.shape)
    img = np.clip(img, 0, 255).astype(np.uint8)
    if impulse > 0:
        hit = rng.random((H, W)) < impulse
        img[hit] = rng.integers(0, 256, (int(hit.sum()), 3), dtype=np.uint8)
    if occlusion:
        img[160:240, 290:370] = 90
    plate_img = np.clip(plate + rng.normal(0.0, noise / 3.0, plate.shape), 0, 255).astype(np.uint8)
    return Scene(img, truth, plate_img, shifted_dilated(truth))


@pytest.fixture(scope="module")
def clean_scene() -> Scene:
    return make_scene(seed=1)


@pytest.fixture(scope="module")
def striped_scene() -> Scene:
    return make_scene(seed=2, stripes=True)


@pytest.fixture(scope="module")
def noisy_scene() -> Scene:
    return make_scene(seed=3, impulse=0.25, occlusion=True)
