"""truth/skirt_vertices.npz round trip and shape checks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from drapecap.core.take import TakeError, read_skirt_vertices, write_skirt_vertices


class TestWriteSkirtVertices:
    def test_shape_checked(self, tmp_path: Path):
        with pytest.raises(ValueError, match="rings x columns"):
            write_skirt_vertices(tmp_path / "s.npz", [1], np.zeros((1, 5, 3)), np.zeros((0, 4)), 2, 3)


class TestReadSkirtVertices:
    def test_round_trip(self, tmp_path: Path):
        p = tmp_path / "s.npz"
        v = np.random.default_rng(0).normal(size=(3, 6, 3)).astype(np.float32)
        write_skirt_vertices(p, [1, 2, 3], v, [[0, 1, 4, 3]], 2, 3)
        out = read_skirt_vertices(p)
        np.testing.assert_array_equal(out["vertices"], v)
        assert int(out["rings"]) == 2 and int(out["columns"]) == 3 and out["faces"].shape == (1, 4)
        assert [q.name for q in tmp_path.iterdir()] == ["s.npz"]

    def test_not_an_npz(self, tmp_path: Path):
        p = tmp_path / "s.npz"
        p.write_text("nope")
        with pytest.raises(TakeError, match="s.npz"):
            read_skirt_vertices(p)
