"""BVH reader: structure, channel order, forward kinematics, errors, real files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from drapecap.core.bvh import BvhError, read_bvh

SMALL = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT Knee
  {
    OFFSET 0 -2 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 -3 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.5
1 2 3 0 0 0 0 0 0
0 0 0 90 0 0 0 90 0
"""


def write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "m.bvh"
    p.write_text(text)
    return p


class TestReadBvh:
    def test_structure(self, tmp_path):
        b = read_bvh(write(tmp_path, SMALL))
        assert b.names == ["Hips", "Knee"] and list(b.parents) == [-1, 0]
        assert b.channels[1] == ["Zrotation", "Xrotation", "Yrotation"]
        assert b.fps == 2.0 and b.n_frames == 2 and b.motion.shape == (2, 9)
        np.testing.assert_array_equal(b.end_sites[1], [0, -3, 0])

    @pytest.mark.parametrize("text,match", [
        ("hello", "no HIERARCHY"),
        (SMALL.replace("CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 4 Zrotation Xrotation Yrotation"),
         "line 9"),
        (SMALL.replace("Frames: 2", "Frames: 3"), "3 frames"),
        (SMALL.replace("0 0 0 90 0 0 0 90 0", "0 0 0 90 0 0 0 90"), "channels"),
        (SMALL.replace("MOTION", "}\nMOTION"), "unbalanced"),
    ])
    def test_errors_name_file_and_place(self, tmp_path, text, match):
        with pytest.raises(BvhError, match=match) as info:
            read_bvh(write(tmp_path, text))
        assert "m.bvh" in str(info.value)

    def test_unreadable(self, tmp_path):
        with pytest.raises(BvhError, match="cannot read"):
            read_bvh(tmp_path / "absent.bvh")

    def test_real_files(self, shared_data):
        for p in sorted((shared_data / "mocap").glob("*.bvh")):
            b = read_bvh(p)
            assert b.fps == pytest.approx(120.0, rel=1e-4), p.name
            assert b.n_frames > 100


class TestForwardKinematics:
    def test_translation_and_channel_order(self, tmp_path):
        b = read_bvh(write(tmp_path, SMALL))
        rot, pos = b.forward_kinematics()
        np.testing.assert_allclose(pos[0, 0], [1, 2, 3])
        np.testing.assert_allclose(pos[0, 1], [1, 0, 3])
        # Frame 1: root turned +90 deg about Z takes the knee offset (0, -2, 0) to (2, 0, 0).
        np.testing.assert_allclose(pos[1, 1], [2, 0, 0], atol=1e-12)
        # Knee: Zrotation 0 then Xrotation 90 (applied in listed order): R = Rz(90) (root) @ Rx(90).
        expected = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]]) @ np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0.0]])
        np.testing.assert_allclose(rot[1, 1], expected, atol=1e-12)


class TestRestPositions:
    def test_sum_of_offsets(self, tmp_path):
        np.testing.assert_allclose(read_bvh(write(tmp_path, SMALL)).rest_positions(), [[0, 0, 0], [0, -2, 0]])
