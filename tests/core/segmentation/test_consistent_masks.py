"""core/segmentation/consistent_masks.py: first-frame masks confirmed in time and across views."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.correspondence import mask_iou
from drapecap.core.segmentation.consistent_masks import capture_volume, carve, hull_masks, temporal_vote

from ..tracker.capsule_scene import capsule_model, ring_cameras


@pytest.fixture(scope="module")
def scene():
    model = capsule_model()
    cams = ring_cameras()
    posed = model.pose(model.chain.rest_pose())
    masks = [model.renderer.render(posed.vertices, c).mask for c in cams]
    return cams, masks


def with_box(mask: np.ndarray, u0: int, v0: int, size: int) -> np.ndarray:
    out = mask.copy()
    out[v0:v0 + size, u0:u0 + size] = True
    return out


class TestCaptureVolume:
    def test_centred_where_the_cameras_look(self, scene):
        cams, _ = scene
        lo, hi = capture_volume(cams)
        np.testing.assert_allclose((lo + hi) / 2, [0, 0, 0.65], atol=1e-6)  # the ring's look-at point
        assert np.all(hi - lo > 4.0)  # 0.7 x 3.6 m either side


class TestCarve:
    def test_hull_contains_the_body_and_stays_near_it(self, scene):
        cams, masks = scene
        lo, hi = capture_volume(cams)
        pts = carve(cams, masks, lo, hi, voxel=0.03, min_views=3)
        assert len(pts) > 100
        assert pts[:, 2].min() > -0.05 and pts[:, 2].max() < 1.15  # the capsule legs span z 0 .. ~1.05
        assert np.abs(pts[:, :2]).max() < 0.5


class TestHullMasks:
    def test_a_box_in_one_view_is_removed_and_the_body_kept(self, scene):
        cams, masks = scene
        noisy = list(masks)
        noisy[1] = with_box(masks[1], 10, 10, 50)  # away from the body in that view
        assert not (masks[1][10:60, 10:60]).any()
        out = hull_masks(cams, noisy)
        assert not out[1][10:60, 10:60].any()
        for clean, cut in zip(masks, out):
            assert mask_iou(clean, cut) > 0.99

    def test_fewer_than_three_views_are_left_alone(self, scene):
        cams, masks = scene
        noisy = [with_box(masks[0], 10, 10, 50), masks[1], None, None]
        out = hull_masks(cams, noisy)
        assert out[0] is noisy[0] and out[2] is None


class TestTemporalVote:
    def test_a_blob_of_one_frame_goes_and_the_subject_stays(self, scene):
        _, masks = scene
        first = [with_box(m, 5, 5, 30) for m in masks]
        shifted = [np.roll(m, 3, axis=1) for m in masks]  # the subject moved 3 px
        out = temporal_vote(first, [shifted, masks])
        for clean, kept in zip(masks, out):
            assert not kept[5:35, 5:35].any()
            assert mask_iou(clean, kept) > 0.999

    def test_a_broken_later_frame_does_not_vote(self, scene):
        _, masks = scene
        first = [with_box(m, 5, 5, 30) for m in masks]
        broken = [np.ones_like(m) for m in masks]  # a corrupted frame: foreground everywhere
        out = temporal_vote(first, [broken])
        for f, kept in zip(first, out):
            np.testing.assert_array_equal(kept, f)


class TestHullMasksEdgeCases:
    def test_parallel_cameras_leave_the_masks_alone(self, scene):
        from drapecap.core.camera import Camera

        cams, masks = scene
        R = np.eye(3)
        parallel = [Camera(f"p{k}", cams[0].K, [], R, [0.3 * k, 0.0, 3.0], cams[0].size) for k in range(4)]
        out = hull_masks(parallel, masks)
        assert all(o is m for o, m in zip(out, masks))

    def test_a_large_room_keeps_the_first_grid_small(self, scene):
        cams, masks = scene
        lo, hi = np.array([-20.0, -20.0, -5.0]), np.array([20.0, 20.0, 5.0])
        pts = carve(cams, masks, lo, hi, voxel=0.03, min_views=3)
        assert len(pts) > 100 and np.abs(pts[:, :2]).max() < 0.5
