import numpy as np

from drapecap.core.segmentation.region_of_interest import mask_roi


class TestMaskRoi:
    def test_margin_and_clipping(self):
        m = np.zeros((100, 200), bool)
        m[40:60, 10:30] = True
        assert mask_roi(m, 15) == (0, 25, 45, 75)

    def test_fraction(self):
        m = np.zeros((100, 200), bool)
        m[40:60, 100:140] = True
        assert mask_roi(m, 2, 0.5) == (80, 30, 160, 70)

    def test_empty(self):
        assert mask_roi(np.zeros((4, 4), bool), 3) is None
