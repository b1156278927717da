import numpy as np
import pytest

from drapecap.core.correspondence.silhouette_metrics import mask_iou, silhouette_error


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
    def test_one_minus_the_mean_iou_of_the_views_with_a_segmentation(self):
        assert silhouette_error(np.array([0.5, np.nan, 0.7])) == pytest.approx(0.4)
        assert silhouette_error(np.array([np.nan, np.nan])) == 1.0
