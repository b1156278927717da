"""core/meshcache/pc2.py: the Mesh Cache modifier's .pc2 format, written frame by frame."""

from __future__ import annotations

import struct

import numpy as np
import pytest

from drapecap.core.meshcache import PC2Error, PC2Writer, read_pc2


class TestPC2Writer:
    def test_round_trip(self, tmp_path):
        rng = np.random.default_rng(0)
        frames = rng.normal(size=(5, 7, 3))
        with PC2Writer(tmp_path / "a.pc2", 7, start_frame=25) as w:
            for f in frames:
                w.append(f)
        P, start, rate = read_pc2(tmp_path / "a.pc2")
        assert P.shape == (5, 7, 3) and start == 25.0 and rate == 1.0
        np.testing.assert_allclose(P, frames.astype(np.float32))

    def test_header_bytes(self, tmp_path):
        with PC2Writer(tmp_path / "h.pc2", 2, start_frame=1) as w:
            w.append(np.zeros((2, 3)))
        data = (tmp_path / "h.pc2").read_bytes()
        assert data[:12] == b"POINTCACHE2\0"
        assert struct.unpack("<iiffi", data[12:32]) == (1, 2, 1.0, 1.0, 1)
        assert len(data) == 32 + 2 * 12

    def test_cut_short_file_is_valid(self, tmp_path):
        w = PC2Writer(tmp_path / "c.pc2", 3)
        w.append(np.ones((3, 3)))
        w.append(2 * np.ones((3, 3)))
        # not closed (a cancel or crash): the header already counts both frames
        P, _, _ = read_pc2(tmp_path / "c.pc2")
        assert P.shape == (2, 3, 3) and P[1, 0, 0] == 2.0
        w.close()

    def test_bad_frame_names_file(self, tmp_path):
        with PC2Writer(tmp_path / "b.pc2", 3) as w:
            with pytest.raises(PC2Error, match="b.pc2"):
                w.append(np.zeros((4, 3)))


class TestReadPC2:
    def test_not_a_cache(self, tmp_path):
        (tmp_path / "x.pc2").write_bytes(b"hello world, this is not a point cache at all")
        with pytest.raises(PC2Error, match="x.pc2.*magic"):
            read_pc2(tmp_path / "x.pc2")

    def test_truncated(self, tmp_path):
        with PC2Writer(tmp_path / "t.pc2", 4) as w:
            w.append(np.zeros((4, 3)))
        data = (tmp_path / "t.pc2").read_bytes()
        (tmp_path / "t.pc2").write_bytes(data[:-5])
        with pytest.raises(PC2Error, match="need"):
            read_pc2(tmp_path / "t.pc2")
