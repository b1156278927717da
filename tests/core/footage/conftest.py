"""Fixtures for the footage tests: small videos and image sequences whose pixels encode the frame number."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import cv2
import numpy as np
import pytest

BITS = 10
BLOCK = 16
WIDTH, HEIGHT = BITS * BLOCK, 64  # (160, 64) pixels


def encode_frame(number: int) -> np.ndarray:
    """(64, 160, 3) uint8 BGR: top rows = ``number`` in 10 black/white 16 px blocks (MSB first);
    bottom rows pure red, to check the reader returns RGB."""
    image = np.zeros((HEIGHT, WIDTH, 3), np.uint8)
    for bit in range(BITS):
        if (number >> (BITS - 1 - bit)) & 1:
            image[:BLOCK, bit * BLOCK:(bit + 1) * BLOCK] = 255
    image[2 * BLOCK:, :] = (0, 0, 255)  # BGR red
    return image


def decode_frame(rgb: np.ndarray) -> int:
    """The frame number encoded by :func:`encode_frame` in an (64, 160, 3) RGB frame."""
    number = 0
    for bit in range(BITS):
        block = rgb[4:BLOCK - 4, bit * BLOCK + 4:(bit + 1) * BLOCK - 4]
        number = (number << 1) | int(block.mean() > 127)
    return number


@pytest.fixture
def frame_number() -> Callable[[np.ndarray], int]:
    """Decoder of the frame number in a test frame."""
    return decode_frame


@pytest.fixture
def encoded_frame() -> Callable[[int], np.ndarray]:
    """Encoder of a frame number into a BGR test frame."""
    return encode_frame


@pytest.fixture
def make_video(tmp_path: Path) -> Callable[..., Path]:
    """Writer of a test video: ``make_video(name, count, fps=25.0, fourcc="MJPG")`` -> path."""
    def write(name: str, count: int, fps: float = 25.0, fourcc: str = "MJPG") -> Path:
        path = tmp_path / name
        writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*fourcc), fps, (WIDTH, HEIGHT))
        assert writer.isOpened(), f"this OpenCV build cannot write {fourcc} to {path.suffix}"
        for number in range(count):
            writer.write(encode_frame(number))
        writer.release()
        return path
    return write


@pytest.fixture
def make_sequence(tmp_path: Path) -> Callable[..., Path]:
    """Writer of a test image sequence: ``make_sequence(folder, numbers, name="{}.png")`` writes frame
    number n (encoded) to ``name.format(n)`` for each n; returns the folder."""
    def write(folder: str, numbers: list[int], name: str = "{}.png") -> Path:
        path = tmp_path / folder
        path.mkdir(parents=True, exist_ok=True)
        for number in numbers:
            assert cv2.imwrite(str(path / name.format(number)), encode_frame(number))
        return path
    return write
