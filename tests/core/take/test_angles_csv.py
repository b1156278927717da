"""truth/angles.csv: header conventions, exact round trip, errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from drapecap.core.angles import ANGLE_COLUMNS
from drapecap.core.take import TakeError, read_angles_csv, write_angles_csv


def values(n: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(3)
    return {c: rng.normal(size=n) * 40 for c in ANGLE_COLUMNS}


class TestWriteAnglesCsv:
    def test_header_states_conventions(self, tmp_path: Path):
        p = tmp_path / "angles.csv"
        write_angles_csv(p, np.arange(1, 4), 60.0, values(3))
        text = p.read_text()
        assert "knee_flexion = +a" in text and "degrees" in text
        header = [ln for ln in text.splitlines() if not ln.startswith("#")][0]
        assert header.split(",") == ["frame", "time_s", *ANGLE_COLUMNS]

    def test_missing_column(self, tmp_path: Path):
        v = values(2)
        del v["knee_flexion_R"]
        with pytest.raises(KeyError, match="knee_flexion_R"):
            write_angles_csv(tmp_path / "a.csv", np.arange(2), 60.0, v)


class TestReadAnglesCsv:
    def test_exact_round_trip(self, tmp_path: Path):
        p = tmp_path / "angles.csv"
        v = values(5)
        write_angles_csv(p, np.arange(10, 15), 60.0, v)
        frames, back = read_angles_csv(p)
        np.testing.assert_array_equal(frames, np.arange(10, 15))
        np.testing.assert_array_equal(back["time_s"], np.arange(5) / 60.0)
        for c in ANGLE_COLUMNS:
            np.testing.assert_array_equal(back[c], v[c])

    def test_ragged_row_named(self, tmp_path: Path):
        p = tmp_path / "angles.csv"
        p.write_text("frame,time_s,x\n1,0,2\n2,0.1\n")
        with pytest.raises(TakeError, match="data row 2"):
            read_angles_csv(p)
