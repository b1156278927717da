"""Ground-truth silhouettes rendered from truth.blend through calibration.toml vs the stored footage."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

pytest.importorskip("bpy")

from drapecap.core.take import read_manifest  # noqa: E402
from drapecap.sample_scenes.masks import render_coverage, render_masks, render_truth  # noqa: E402

# The recoloured subject (flat green) differs from skin and skirt by >= 27 levels in its darkest interior
# pixels; an edge pixel of coverage a differs by about a times that, so half coverage is ~ 12 levels.
HALF_COVERAGE_LEVELS = 12
ANY_COVERAGE_LEVELS = 2


def footage(take: Path, cam: str, frame: int) -> np.ndarray:
    m = read_manifest(take)
    img = cv2.imread(str(m.footage_path(take, cam, frame)), cv2.IMREAD_COLOR)
    assert img is not None
    return img.astype(np.int32)


def iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / max(1, (a | b).sum()))


class TestRenderCoverage:
    def test_subject_visible_and_inside_every_view(self, tiny_take: Path):
        cov = render_coverage(tiny_take)
        m = read_manifest(tiny_take)
        assert len(cov) == len(m.cameras) * len(m.frames)
        for (cam, f), c in cov.items():
            w, h = c.shape[1], c.shape[0]
            assert (c >= 0.5).sum() > 0.02 * w * h, (cam, f)  # clearly visible
            border = np.concatenate([c[:2].ravel(), c[-2:].ravel(), c[:, :2].ravel(), c[:, -2:].ravel()])
            assert border.max() == 0.0, (cam, f)  # nowhere touches the image edge

    def test_any_coverage_matches_footage_with_distortion(self, tiny_take: Path):
        cov = render_coverage(tiny_take)
        rec = render_truth(tiny_take, "recolour")
        worst = 1.0
        for (cam, f), c in cov.items():
            subject = np.abs(footage(tiny_take, cam, f) - rec[(cam, f)]).max(axis=2) > ANY_COVERAGE_LEVELS
            worst = min(worst, iou(c > 0.1, subject))
        assert worst >= 0.99


class TestRenderTruth:
    def test_footage_mode_reproduces_stored_footage(self, clean_take: Path):
        for (cam, f), img in render_truth(clean_take, "footage").items():
            assert np.abs(footage(clean_take, cam, f) - img).max() <= 1, (cam, f)

    def test_bad_mode(self, clean_take: Path):
        with pytest.raises(ValueError, match="render mode"):
            render_truth(clean_take, "xray")


class TestRenderMasks:
    def test_silhouette_iou_on_clean_take(self, clean_take: Path):
        masks = render_masks(clean_take)
        rec = render_truth(clean_take, "recolour")
        scores = []
        for (cam, f), mask in masks.items():
            subject = np.abs(footage(clean_take, cam, f) - rec[(cam, f)]).max(axis=2) > HALF_COVERAGE_LEVELS
            scores.append(iou(mask, subject))
        assert min(scores) >= 0.99, scores
