"""Degradations: exact fractions, reproducible from the seed, corrupted runs."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.sample_scenes.degrade import _rng, add_boxes, corrupt_frames, degrade, replace_pixels


def image() -> np.ndarray:
    return np.full((120, 160, 3), 100, dtype=np.uint8)


class TestReplacePixels:
    def test_quarter_of_all_pixels(self):
        out = replace_pixels(image(), np.random.default_rng(0))
        changed = np.any(out != 100, axis=2).sum()
        assert 0.24 * 160 * 120 < changed <= 0.25 * 160 * 120  # a few random values equal 100


class TestAddBoxes:
    def test_boxes_are_uniform_grey(self):
        out = add_boxes(image(), np.random.default_rng(1))
        diff = np.any(out != 100, axis=2)
        assert diff.any()
        assert np.all(out[diff][:, 0] == out[diff][:, 1])  # grey: R = G = B


class TestCorruptFrames:
    def test_consecutive_run_inside_the_take(self):
        frames = corrupt_frames(range(61, 301), seed=3)
        assert 2 <= len(frames) <= 4 and np.all(np.diff(frames) == 1)
        assert 61 < frames[0] and frames[-1] < 300
        assert corrupt_frames(range(61, 301), seed=3) == frames


class TestDegrade:
    def test_seeded_and_per_view(self):
        a = degrade(image(), "pixels", 7, 0, 10)
        assert np.array_equal(a, degrade(image(), "pixels", 7, 0, 10))
        assert not np.array_equal(a, degrade(image(), "pixels", 7, 1, 10))

    def test_corrupt_only_listed_frames(self):
        img = np.random.default_rng(0).integers(0, 255, (120, 160, 3), dtype=np.uint8)
        assert degrade(img, "corrupt", 0, 0, 5, {6}) is img
        assert np.abs(degrade(img, "corrupt", 0, 0, 6, {6}).astype(int) - img).mean() > 20

    def test_paper_is_noise_and_boxes_then_corrupt_runs(self):
        img = np.full((120, 160, 3), 128, np.uint8)
        out = degrade(img, "paper", 3, 0, 5, {9})
        rng = _rng(3, 0, 5)
        assert np.array_equal(out, add_boxes(replace_pixels(img, rng), rng))
        changed = np.any(out != 128, axis=2).mean()
        assert 0.25 <= changed <= 0.25 + 0.22 * 0.22 * 5 + 0.01
        assert np.abs(degrade(img, "paper", 3, 0, 9, {9}).astype(int) - img).mean() > 0

    def test_unknown(self):
        with pytest.raises(ValueError, match="unknown noise"):
            degrade(image(), "snow", 0, 0, 0)
