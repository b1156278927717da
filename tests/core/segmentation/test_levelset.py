"""Level-set segmentation on synthetic person-like scenes (see conftest.py)."""

import cv2
import numpy as np
import pytest

from drapecap.core.correspondence.silhouette_metrics import mask_iou as iou
from drapecap.core.segmentation.levelset import segment
from drapecap.core.segmentation.params import LevelSetParams

from .conftest import blob_mask, shifted_dilated


def perimeter(mask: np.ndarray) -> float:
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_LIST, cv2.CHAIN_APPROX_NONE)
    return float(sum(cv2.arcLength(c, True) for c in contours))


class TestSegment:
    def test_clean_scene_from_shifted_dilated_prior(self, clean_scene):
        s = clean_scene
        r = segment(s.image, s.prior)
        score = iou(r.mask, s.truth)
        print(f"\nclean: IoU {score:.4f} (prior {iou(s.prior, s.truth):.3f}), {r.diagnostics.time_ms:.1f} ms, "
              f"{r.diagnostics.iterations} steps, scale {r.diagnostics.scale:.2f}")
        assert iou(s.prior, s.truth) < 0.8
        assert score >= 0.95
        assert r.diagnostics.converged
        assert ((r.phi > 0) == r.mask).all()

    def test_shape_term_pulls_towards_prior(self, clean_scene):
        s = clean_scene
        free = segment(s.image, s.prior, LevelSetParams(shape_weight=0.0)).mask
        mid = segment(s.image, s.prior, LevelSetParams(shape_weight=0.3)).mask
        pinned = segment(s.image, s.prior, LevelSetParams(shape_weight=3.0)).mask
        a, b, c = (iou(m, s.prior) for m in (free, mid, pinned))
        assert a < b - 0.03 < c - 0.06
        assert c >= 0.97
        assert iou(free, s.truth) > iou(mid, s.truth) > iou(pinned, s.truth)

    def test_no_image_evidence_keeps_prior(self, clean_scene):
        flat = np.full_like(clean_scene.image, 100)
        r = segment(flat, clean_scene.prior, LevelSetParams(nu=0.0))
        assert (r.mask == clean_scene.prior).all()

    def test_larger_nu_gives_smoother_contour(self, noisy_scene):
        s = noisy_scene
        rough = segment(s.image, s.prior, LevelSetParams(nu=0.3, median_filter=0)).mask
        smooth = segment(s.image, s.prior, LevelSetParams(nu=3.0, median_filter=0)).mask
        assert perimeter(smooth) < 0.6 * perimeter(rough)

    def test_impulse_noise_and_occlusion_with_prior_and_plate(self, noisy_scene):
        s = noisy_scene
        r = segment(s.image, s.prior, plate=s.plate)
        bare = segment(s.image, s.prior, LevelSetParams(median_filter=0, shape_weight=0.0))
        score = iou(r.mask, s.truth)
        print(f"\nnoisy: IoU {score:.4f} with prior+plate ({r.diagnostics.time_ms:.1f} ms); "
              f"{iou(bare.mask, s.truth):.4f} without median, shape term or plate")
        assert score >= 0.9

    def test_plate_helps_on_camouflaged_background(self, striped_scene):
        s = striped_scene
        without = iou(segment(s.image, s.prior).mask, s.truth)
        r = segment(s.image, s.prior, plate=s.plate)
        with_plate = iou(r.mask, s.truth)
        print(f"\nstripes: IoU {without:.4f} without plate, {with_plate:.4f} with plate "
              f"({r.diagnostics.time_ms:.1f} ms, plate sigma {r.diagnostics.plate_sigma:.2f}, "
              f"share {r.diagnostics.plate_share:.2f})")
        assert with_plate > without + 0.03
        assert with_plate >= 0.93

    def test_downscaled_matches_full_resolution(self, clean_scene):
        s = clean_scene
        full = segment(s.image, s.prior, LevelSetParams(max_pixels=10 ** 7))
        small = segment(s.image, s.prior, LevelSetParams(max_pixels=20000))
        assert full.diagnostics.scale == 1.0 and small.diagnostics.scale < 0.7
        assert iou(full.mask, small.mask) >= 0.98

    def test_roi_and_outside_fill(self, clean_scene):
        s = clean_scene
        r = segment(s.image, s.prior)
        x0, y0, x1, y1 = r.diagnostics.roi
        ys, xs = np.nonzero(s.prior)
        assert x0 < xs.min() and y0 < ys.min() and x1 > xs.max() and (y1 > ys.max() or y1 == 480)
        assert r.phi[0, 0] == -LevelSetParams().margin

    def test_empty_prior(self, clean_scene):
        r = segment(clean_scene.image, np.zeros((480, 640), bool))
        assert not r.mask.any() and r.diagnostics.roi is None

    def test_bad_inputs_name_the_view(self, clean_scene):
        with pytest.raises(ValueError, match="cam3.*prior_mask"):
            segment(clean_scene.image, np.zeros((10, 10), bool), name="cam3")
        with pytest.raises(ValueError, match="cam3.*image"):
            segment(clean_scene.image[..., 0], clean_scene.prior, name="cam3")
        with pytest.raises(ValueError, match="cam3.*plate"):
            segment(clean_scene.image, clean_scene.prior, plate=clean_scene.image[:10], name="cam3")

    def test_prior_at_image_corner(self, clean_scene):
        s = clean_scene
        truth = np.roll(s.truth, (-200, -240), axis=(0, 1))     # blob cut by the top-left corner
        img = np.roll(s.image, (-200, -240), axis=(0, 1))
        prior = np.roll(s.prior, (-200, -240), axis=(0, 1))
        r = segment(img, prior)
        assert r.diagnostics.roi[:2] == (0, 0)
        assert iou(r.mask, truth) >= 0.95

    def test_prior_covering_the_image(self, clean_scene):
        r = segment(clean_scene.image, np.ones((480, 640), bool))
        assert r.mask.all() and r.diagnostics.converged

    def test_limb_outside_prior_is_captured(self, clean_scene):
        s = clean_scene
        arm = np.zeros((480, 640), np.uint8)
        cv2.rectangle(arm, (380, 180), (420, 195), 1, -1)          # 30 px beyond the prior's torso
        arm = arm.astype(bool) & ~s.truth
        img = s.image.copy()
        img[arm] = np.clip(img[arm].astype(float) - [120, 110, 100] + [150, 100, 85], 0, 255).astype(np.uint8)
        r = segment(img, s.truth)
        covered = np.count_nonzero(r.mask & arm) / np.count_nonzero(arm)
        assert covered >= 0.85
        assert r.diagnostics.front_speed < LevelSetParams().tolerance

    def test_dim_subject_on_dark_background_with_plate(self):
        """Low-key footage (the synthetic takes' studio): the subject's shaded side is as dark as the tiled
        background and often differs from the clean plate by only ~10 colour units while the sensor noise is ~1;
        the plate term must then be sharper than the histograms' 8-unit bins (a noise floor of 8 lost the shaded
        side: IoU 0.91 against the rendered truth masks of the skirt takes, 0.96 with the floor of 2)."""
        rng = np.random.default_rng(4)
        truth = blob_mask()
        tiles = rng.uniform(30.0, 70.0, (480 // 40, 640 // 40))  # a tiled studio: as dark as the shaded side
        plate = np.repeat(np.repeat(tiles, 40, axis=0), 40, axis=1)[..., None] * np.array([1.0, 1.0, 1.1])
        img = plate.copy()
        xs = np.nonzero(truth)[1]
        # lit on the left, shaded on the right
        shade = 45.0 - 35.0 * (xs - xs.min()) / (xs.max() - xs.min())
        img[truth] = 40.0 + shade[:, None] * np.array([1.0, 0.8, 0.7])[None, :]
        img = np.clip(img + rng.normal(0.0, 1.0, img.shape), 0, 255).astype(np.uint8)
        plate8 = np.clip(plate + rng.normal(0.0, 0.3, plate.shape), 0, 255).astype(np.uint8)
        prior = shifted_dilated(truth)
        r = segment(img, prior, plate=plate8)
        coarse = segment(img, prior, LevelSetParams(plate_sigma_min=8.0), plate=plate8)
        score, score8 = iou(r.mask, truth), iou(coarse.mask, truth)
        print(f"\ndim: IoU {score:.4f} (plate sigma {r.diagnostics.plate_sigma:.2f}), {score8:.4f} with a floor of 8")
        assert score >= 0.97
        assert score > score8 + 0.02
