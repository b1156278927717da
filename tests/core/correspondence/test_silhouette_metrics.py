import numpy as np
import pytest

from drapecap.core.correspondence.silhouette_metrics import mask_iou, mean_contour_distance, silhouette_error


def box(x0, y0, x1, y1, shape=(50, 60)):
    m = np.zeros(shape, bool)
    m[y0:y1, x0:x1] = True
    return m


class TestMaskIou:
    def test_values(self):
        assert mask_iou(box(0, 0, 10, 10), box(5, 0, 15, 10)) == pytest.approx(50 / 150)
        assert mask_iou(box(0, 0, 10, 10), box(0, 0, 10, 10)) == 1.0
        assert mask_iou(np.zeros((3, 3), bool), np.zeros((3, 3), bool)) == 1.0

    def test_shape_mismatch(self):
        with pytest.raises(ValueError, match="shapes differ"):
            mask_iou(np.zeros((3, 3), bool), np.zeros((3, 4), bool))


class TestSilhouetteError:
    def test_pooled_over_views(self):
        a, b = box(0, 0, 10, 10), box(5, 0, 15, 10)
        assert silhouette_error([a], [b]) == pytest.approx(1 - mask_iou(a, b))
        assert silhouette_error([a, a], [b, a]) == pytest.approx(100 / 250)

    def test_bad_counts(self):
        with pytest.raises(ValueError, match="same non-zero number"):
            silhouette_error([box(0, 0, 1, 1)], [])


class TestMeanContourDistance:
    def test_concentric_circles(self):
        t = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
        c10 = 10 * np.stack([np.cos(t), np.sin(t)], 1)
        assert mean_contour_distance(c10, 1.2 * c10) == pytest.approx(2.0, abs=1e-3)
        assert mean_contour_distance(c10, np.zeros((0, 2))) == float("inf")
