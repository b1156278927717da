import numpy as np
import pytest

from drapecap.core.correspondence.contour_points import level_set_contour, level_set_contour_normals, mask_contour
from drapecap.core.segmentation.signed_distance import signed_distance
from drapecap.core.correspondence.rim_matching import (Correspondences, MatchParams, match_rim_to_contour,
                                                       nearest_on_contour)


def square_mask(x0, y0, x1, y1, shape=(300, 400)):
    m = np.zeros(shape, bool)
    m[y0:y1, x0:x1] = True
    return m


def square_outline_points(x0, y0, x1, y1, step=1.3, offset=0.37):
    """Points on the outline of the pixel square [x0, x1) x [y0, y1) (pixel edges at -0.5)."""
    xs = np.arange(x0 - 0.5 + offset, x1 - 0.5, step)
    ys = np.arange(y0 - 0.5 + offset, y1 - 0.5, step)
    left = np.stack([np.full_like(ys, x0 - 0.5), ys], 1)
    right = np.stack([np.full_like(ys, x1 - 0.5), ys], 1)
    top = np.stack([xs, np.full_like(xs, y0 - 0.5)], 1)
    bottom = np.stack([xs, np.full_like(xs, y1 - 0.5)], 1)
    return np.concatenate([left, right, top, bottom])


class TestNearestOnContour:
    def test_projects_between_samples(self):
        contour = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
        np.testing.assert_allclose(nearest_on_contour(np.array([[0.7, 3.0]]), contour), [[0.7, 0.0]])

    def test_far_samples_not_interpolated(self):
        contour = np.array([[0.0, 0.0], [10.0, 0.0]])
        np.testing.assert_allclose(nearest_on_contour(np.array([[3.0, 1.0]]), contour), [[0.0, 0.0]])


class TestMatchRimToContour:
    def test_shifted_contour_gives_the_shift(self):
        rim = square_outline_points(100, 80, 200, 180)
        shift = np.array([3.0, 0.0])
        contour = mask_contour(square_mask(103, 80, 203, 180))
        c = match_rim_to_contour(np.arange(len(rim)), rim, contour, camera_index=2)
        fwd = c.subset(c.direction == 0)
        assert len(fwd) == len(rim) and (c.camera == 2).all()
        vertical = (np.isclose(rim[:, 0] % 100, 99.5)) & (rim[:, 1] > 80 + 6) & (rim[:, 1] < 180 - 6)
        assert vertical.sum() > 100
        np.testing.assert_allclose(fwd.target_uv[vertical] - rim[vertical], np.tile(shift, (vertical.sum(), 1)),
                                   atol=1e-9)
        assert (fwd.weights[vertical] > 0.9).all()

    def test_far_spurious_blob_gets_zero_weight(self):
        rim = square_outline_points(100, 80, 200, 180)
        target = square_mask(101, 81, 201, 181) | square_mask(330, 200, 360, 230)   # blob ≥ 120 px away
        contour = mask_contour(target)
        c = match_rim_to_contour(np.arange(len(rim)), rim, contour, params=MatchParams(balance_directions=False))
        back = c.subset(c.direction == 1)
        in_blob = back.target_uv[:, 0] > 320
        assert in_blob.sum() == 120
        assert (back.weights[in_blob] == 0).all()
        assert (back.weights[~in_blob] > 0.9).all()
        assert (c.subset(c.direction == 0).target_uv[:, 0] < 210).all()   # the blob attracts no rim point

    def test_model_protrusion_gets_zero_weight(self):
        rim = np.concatenate([square_outline_points(100, 80, 200, 180), [[290.0, 130.0]]])   # 90 px out
        contour = mask_contour(square_mask(100, 80, 200, 180))
        c = match_rim_to_contour(np.arange(len(rim)), rim, contour, params=MatchParams(symmetric=False))
        assert len(c) == len(rim)
        assert c.weights[-1] == 0 and (c.weights[:-1] > 0.99).all()

    def test_symmetric_pairs_cover_uncovered_contour(self):
        rim = square_outline_points(100, 80, 200, 180)
        arm = square_mask(200, 120, 210, 140)                      # 10 px the model does not cover
        contour = mask_contour(square_mask(100, 80, 200, 180) | arm)
        c = match_rim_to_contour(np.arange(len(rim)), rim, contour)
        back = c.subset(c.direction == 1)
        tip = back.target_uv[:, 0] > 205
        assert tip.sum() >= 20
        assert (back.weights[tip] > 0).all()
        np.testing.assert_allclose(back.distance[tip], np.linalg.norm(back.target_uv[tip] - back.model_uv[tip], axis=1))
        only_fwd = match_rim_to_contour(np.arange(len(rim)), rim, contour, params=MatchParams(symmetric=False))
        assert not (only_fwd.target_uv[:, 0] > 205).any()

    def test_point_to_line_symmetric_pairs(self):
        rim = square_outline_points(100, 80, 200, 180, step=4.0)      # sparse rim points
        phi = signed_distance(square_mask(100, 80, 200, 180) | square_mask(200, 120, 210, 140)
                              | square_mask(330, 200, 360, 230))
        contour, normals = level_set_contour(phi), level_set_contour_normals(phi)
        c = match_rim_to_contour(np.arange(len(rim)), rim, contour, contour_normals=normals,
                                 params=MatchParams(balance_directions=False))
        back = c.subset(c.direction == 1)
        step = back.target_uv - back.model_uv
        # the target moves the rim point along the contour normal only
        assert np.abs(step[:, 0] * normals[:, 1] - step[:, 1] * normals[:, 0]).max() < 1e-9
        np.testing.assert_allclose(back.distance, np.linalg.norm(step, axis=1), atol=1e-12)
        tip = (contour[:, 0] > 205) & (contour[:, 0] < 300)
        end = np.isclose(contour[:, 0], 209.5) & (contour[:, 1] > 122) & (contour[:, 1] < 138)
        assert end.sum() >= 10
        np.testing.assert_allclose(step[end], np.tile([10.0, 0.0], (end.sum(), 1)), atol=1e-9)  # arm end
        assert (back.weights[tip] > 0).all()
        assert (back.weights[contour[:, 0] > 320] == 0).all()        # far blob: gated by the point gap
        # along the model's own sides the residual is the normal offset: 0 despite sparse rim points
        sides = np.isclose(contour[:, 0], 99.5) & (contour[:, 1] > 85) & (contour[:, 1] < 175)
        assert np.abs(back.distance[sides]).max() < 1e-9 and (back.weights[sides] == 1.0).all()

    def test_directions_balanced(self):
        rim = square_outline_points(100, 80, 200, 180, step=4.0)
        contour = mask_contour(square_mask(101, 80, 201, 180))
        a = match_rim_to_contour(np.arange(len(rim)), rim, contour)
        b = match_rim_to_contour(np.arange(len(rim)), rim, contour, params=MatchParams(balance_directions=False))
        wa, wb = a.weights[a.direction == 1], b.weights[b.direction == 1]
        assert len(contour) > 3 * len(rim)
        np.testing.assert_allclose(wa, wb * len(rim) / len(contour))
        np.testing.assert_array_equal(a.weights[a.direction == 0], b.weights[b.direction == 0])

    def test_normals_count_mismatch(self):
        with pytest.raises(ValueError, match="camera 1.*2 contour normals for 3"):
            match_rim_to_contour(np.arange(1), np.zeros((1, 2)), np.ones((3, 2)), 1, contour_normals=np.ones((2, 2)))

    def test_vertex_ids_follow_pairs(self):
        rim = np.array([[10.0, 10.0], [50.0, 10.0]])
        c = match_rim_to_contour(np.array([7, 9]), rim, np.array([[10.0, 12.0], [51.0, 10.0]]))
        fwd = c.subset(c.direction == 0)
        np.testing.assert_array_equal(fwd.vertex_ids, [7, 9])
        back = c.subset(c.direction == 1)
        np.testing.assert_array_equal(back.vertex_ids, [7, 9])

    def test_empty_and_mismatch(self):
        assert len(match_rim_to_contour(np.zeros(0, int), np.zeros((0, 2)), np.ones((3, 2)))) == 0
        with pytest.raises(ValueError, match="camera 4.*2 vertex ids for 3"):
            match_rim_to_contour(np.arange(2), np.zeros((3, 2)), np.ones((3, 2)), camera_index=4)


class TestCorrespondences:
    def test_concatenate_subset_active(self):
        a = match_rim_to_contour(np.array([1]), np.array([[0.0, 0.0]]), np.array([[0.0, 1.0]]), 0,
                                 MatchParams(symmetric=False))
        b = match_rim_to_contour(np.array([2]), np.array([[0.0, 0.0]]), np.array([[0.0, 99.0]]), 1,
                                 MatchParams(symmetric=False))
        c = Correspondences.concatenate([a, b])
        assert len(c) == 2 and list(c.camera) == [0, 1]
        act = c.active()
        assert list(act.vertex_ids) == [1]
        assert len(Correspondences.concatenate([])) == 0


class TestMatchParams:
    @pytest.mark.parametrize("field,value", [("robust", "l1"), ("tuning", 0.0), ("symmetric_weight", -1.0)])
    def test_rejects(self, field, value):
        with pytest.raises(ValueError, match=field):
            MatchParams(**{field: value})
