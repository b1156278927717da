import pytest

from drapecap.core.segmentation.params import LevelSetParams


class TestLevelSetParams:
    def test_defaults(self):
        p = LevelSetParams()
        assert (p.bins, p.heaviside, p.nu, p.shape_weight, p.median_filter) == (32, "erf", 1.0, 0.05, 3)

    @pytest.mark.parametrize("field,value", [("colour_space", "hsv"), ("heaviside", "tanh"), ("epsilon", 0.0),
                                             ("nu", -1.0), ("plate_weight", 1.0), ("max_iterations", 0),
                                             ("median_filter", 4)])
    def test_rejects(self, field, value):
        with pytest.raises(ValueError, match=field):
            LevelSetParams(**{field: value})
