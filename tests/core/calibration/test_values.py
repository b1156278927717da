"""core/calibration/values.py: checked numeric arrays and rotations."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from drapecap.core.calibration import CalibrationError
from drapecap.core.calibration.values import as_array, as_float, rotation_from

P = Path("c.toml")


class TestAsArray:
    def test_shape_and_dtype(self) -> None:
        arr = as_array([[1, 2, 3], [4, 5, 6]], (2, 3), P, "cam", "m")
        assert arr.dtype == np.float64 and arr.tolist() == [[1, 2, 3], [4, 5, 6]]

    def test_any_length(self) -> None:
        assert as_array([1.0, 2.0], (-1,), P, "cam", "d").shape == (2,)

    @pytest.mark.parametrize("value, why", [
        ([[1, 2], [3, 4]], "expected 3x3, got 2x2"),
        ([1, 2, 3], "expected 3x3, got 3 values"),
        ([[1, 2, 3], [4, 5]], "not a regular numeric array"),
        ([[1, 2, "x"], [0, 1, 0], [0, 0, 1]], "non-numeric entry 'x'"),
        ([[1, 2, True], [0, 1, 0], [0, 0, 1]], "non-numeric entry True"),
        ([[1, 2, float("nan")], [0, 1, 0], [0, 0, 1]], "non-finite"),
    ])
    def test_errors(self, value: object, why: str) -> None:
        with pytest.raises(CalibrationError, match=rf"^c\.toml: camera 'cam': matrix: .*{why.split('(')[0]}"):
            as_array(value, (3, 3), P, "cam", "matrix")


class TestAsFloat:
    def test_string_and_number(self) -> None:
        assert as_float("1.5", P, "c", "x") == 1.5 and as_float(2, P, "c", "x") == 2.0

    def test_bad_string(self) -> None:
        with pytest.raises(CalibrationError, match=r"^c\.toml: camera 'c': x: non-numeric entry 'one'$"):
            as_float("one", P, "c", "x")


class TestRotationFrom:
    def test_rodrigues(self) -> None:
        rv = [0.3, -1.2, 2.5]
        np.testing.assert_allclose(rotation_from(rv, P, "c", "r", []), Rotation.from_rotvec(rv).as_matrix(), atol=1e-14)

    def test_matrix_exact_kept(self) -> None:
        R = Rotation.from_rotvec([0.1, 0.2, 0.3]).as_matrix()
        warnings: list[str] = []
        np.testing.assert_array_equal(rotation_from(R.tolist(), P, "c", "r", warnings), R)
        assert warnings == []

    def test_nearly_orthonormal_projected_with_warning(self) -> None:
        R = Rotation.from_rotvec([0.1, 0.2, 0.3]).as_matrix()
        warnings: list[str] = []
        out = rotation_from((R * (1 + 1e-5)).tolist(), P, "c", "r", warnings)
        np.testing.assert_allclose(out @ out.T, np.eye(3), atol=1e-14)
        np.testing.assert_allclose(out, R, atol=1e-12)
        assert len(warnings) == 1 and "re-orthonormalised" in warnings[0]

    def test_reflection_rejected(self) -> None:
        with pytest.raises(CalibrationError, match=r"^c\.toml: camera 'c': r: is not a rotation matrix .*det = -1"):
            rotation_from(np.diag([1.0, 1.0, -1.0]).tolist(), P, "c", "r", [])

    def test_wrong_length(self) -> None:
        with pytest.raises(CalibrationError, match="Rodrigues vector of 3 values or a 3x3 matrix, got 4 values"):
            rotation_from([1.0, 2.0, 3.0, 4.0], P, "c", "r", [])
