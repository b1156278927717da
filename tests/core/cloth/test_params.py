"""core/cloth/params.py: draping settings and their validation."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.cloth.params import DrapeParams


class TestDrapeParams:
    def test_paper_defaults(self) -> None:
        p = DrapeParams()
        assert p.step_deg == 2.0 and p.iterations == 50  # paper §3
        assert p.step == pytest.approx(np.deg2rad(2.0))
        np.testing.assert_array_equal(p.up, [0, 0, 1])

    @pytest.mark.parametrize("kwargs, field", [({"threshold": 0.0}, "threshold"), ({"step_deg": -1}, "step_deg"),
                                               ({"max_stretch": 0.9}, "max_stretch"),
                                               ({"margin": 0.02}, "margin"), ({"up": (0, 0, 0)}, "up"),
                                               ({"iterations": -1}, "iteration"),
                                               ({"reconstrain_relaxation": 2.0}, "reconstrain_relaxation"),
                                               ({"reconstrain_relaxation": 0.0}, "reconstrain_relaxation"),
                                               ({"contact_slide": 1.5}, "contact_slide"),
                                               ({"contact_slide": -0.1}, "contact_slide"),
                                               ({"reconstrain_momentum": 1.0}, "reconstrain_momentum"),
                                               ({"reconstrain_momentum": -0.1}, "reconstrain_momentum"),
                                               ({"reconstrain_momentum_above": 0.5}, "reconstrain_momentum_above")])
    def test_rejects(self, kwargs, field) -> None:
        with pytest.raises(ValueError, match=field):
            DrapeParams(**kwargs)

    def test_up_is_normalised(self) -> None:
        np.testing.assert_allclose(DrapeParams(up=(0, 0, 2.0)).up, [0, 0, 1])
