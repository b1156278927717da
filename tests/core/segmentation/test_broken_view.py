"""core/segmentation/broken_view.py: which views are too broken to use."""

from __future__ import annotations

import numpy as np

from drapecap.core.segmentation.broken_view import broken_view, structure_changed

from ..tracker.capsule_scene import backgrounds, ring_cameras


class TestBrokenView:
    def plate(self):
        return backgrounds(ring_cameras())[0]

    def test_the_plate_itself_is_fine(self):
        p = self.plate()
        assert not broken_view(p, p, 0.5)

    def test_a_subject_and_impulse_noise_are_fine(self):
        p = self.plate()
        img = p.copy()
        img[60:200, 120:180] = [200, 40, 40]  # a subject: 11 % of the image
        rng = np.random.default_rng(0)
        idx = rng.random(img.shape[:2]) < 0.25
        img[idx] = rng.integers(0, 256, (int(idx.sum()), 3))
        assert not broken_view(img, p, 0.5)

    def test_a_covered_lens_is_broken(self):
        p = self.plate()
        assert broken_view(np.zeros_like(p), p, 0.5)
        assert broken_view(np.full_like(p, 255), p, 0.5)

    def test_a_wrong_row_stride_is_broken(self):
        p = self.plate()
        img = p.copy()
        img[60:200, 120:180] = [200, 40, 40]
        h, w = img.shape[:2]
        flat = img.reshape(-1)
        stride = (w + 7) * 3  # the bytes read with a row stride 7 px too long: the scene sheared
        sheared = flat[: (flat.size // stride) * stride].reshape(-1, stride)[:, : w * 3].reshape(-1, w, 3)
        img = np.zeros_like(p)
        img[: sheared.shape[0]] = sheared
        assert structure_changed(img, p) > 0.8
        assert broken_view(img, p, 0.5)

    def test_an_exposure_change_is_fine(self):
        p = self.plate()
        img = np.clip(p.astype(float) * 0.7 + 25, 0, 255).astype(np.uint8)  # darker, lifted blacks
        img[60:200, 120:180] = [200, 40, 40]
        assert structure_changed(img, p) < 0.3
        assert not broken_view(img, p, 0.5)

    def test_a_textureless_plate_changes_no_structure(self):
        flat = np.full((40, 50, 3), 90, np.uint8)
        assert structure_changed(np.zeros_like(flat), flat) == 0.0
        assert broken_view(np.zeros_like(flat), flat, 0.5)  # judged on the difference instead

    def test_without_a_plate_nothing_is_judged(self):
        assert not broken_view(np.zeros((10, 10, 3), np.uint8), None, 0.5)


class TestPlateStatisticsCache:
    def test_cached_plate_gives_what_a_fresh_copy_gives(self):
        p = backgrounds(ring_cameras())[0]
        img = p.copy()
        img[60:200, 120:180] = [200, 40, 40]
        first = structure_changed(img, p)
        assert structure_changed(img, p) == first == structure_changed(img, p.copy())
        assert 0.0 < first < 0.3

    def test_another_plate_array_is_not_mistaken_for_a_cached_one(self):
        p = backgrounds(ring_cameras())[0]
        img = p.copy()
        assert structure_changed(img, p) < 0.05
        other = np.ascontiguousarray(p[:, ::-1])  # a different scene of the same size
        assert structure_changed(img, other) > 0.5
