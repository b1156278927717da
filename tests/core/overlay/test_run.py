"""core/overlay/run.py: the per-frame generator, early close, and the fast path end to end."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.overlay.run import fast_drawer, overlay_frames, render_overlays
from drapecap.core.overlay.overlay_mesh import OverlayMesh
from drapecap.core.overlay.writer import OverlayWriter

from .conftest import SIZE, TRIANGLE_UV, lift, pinhole

CAMS = [pinhole(name="cam_01"), pinhole(name="cam_02", dist=(-0.1, 0.0, 0.0, 0.0))]


def read_images(frame: int) -> list[np.ndarray]:
    return [np.full((SIZE[1], SIZE[0], 3), frame, np.uint8), None]


def meshes_at(frame: int) -> list[OverlayMesh]:
    calls.append(frame)
    shift = np.array([frame - 1.0, 0.0])  # the triangle moves 1 px right per frame
    return [OverlayMesh("tri", lift(TRIANGLE_UV + shift), np.array([[0, 1, 2]]))]


calls: list[int] = []


class TestOverlayFrames:
    def test_yields_each_frame_and_writes_it(self, tmp_path):
        calls.clear()
        writer = OverlayWriter(tmp_path, fps=24)
        results = list(overlay_frames(CAMS, read_images, [1, 2, 3], fast_drawer(meshes_at), writer))
        assert [r.frame for r in results] == [1, 2, 3] and calls == [1, 2, 3]   # meshes once per frame
        assert set(results[0].masks) == {"cam_01", "cam_02"} and results[0].masks["cam_01"].sum() == 780
        m1, m2 = results[0].masks["cam_01"], results[1].masks["cam_01"]
        assert np.array_equal(np.roll(m1, 1, axis=1), m2)
        assert sorted(writer.videos) == ["cam_01", "cam_02"]
        assert len(list((tmp_path / "cam_02").glob("*.png"))) == 3

    def test_closing_early_leaves_no_video(self, tmp_path):
        gen = overlay_frames(CAMS, read_images, [1, 2, 3], fast_drawer(meshes_at), OverlayWriter(tmp_path, fps=24))
        next(gen)
        gen.close()
        assert sorted(p.name for p in tmp_path.iterdir()) == ["cam_01", "cam_02"]

    def test_image_count_mismatch_names_the_frame(self, tmp_path):
        gen = overlay_frames(CAMS, lambda f: [None], [7], fast_drawer(meshes_at), OverlayWriter(tmp_path, fps=24))
        with pytest.raises(ValueError, match="frame 7: 1 footage images for 2 cameras"):
            next(gen)

    def test_duplicate_camera_names(self, tmp_path):
        with pytest.raises(ValueError, match="unique"):
            next(overlay_frames([CAMS[0], CAMS[0]], read_images, [1], fast_drawer(meshes_at),
                                OverlayWriter(tmp_path, fps=24)))


class TestRenderOverlays:
    def test_summary_of_the_fast_path(self, tmp_path):
        lines: list[str] = []
        s = render_overlays(CAMS, read_images, range(1, 3), meshes_at, tmp_path / "o", fps=30, masks=True,
                            progress=lines.append)
        assert s.frames == [1, 2] and s.videos == {c.name: tmp_path / "o" / f"{c.name}.mp4" for c in CAMS}
        assert all(p.exists() for p in s.videos.values()) and s.seconds_per_view > 0
        assert len(lines) == 2 and lines[0].startswith("overlay frame 1 (1/2)")
        assert sorted(p.name for p in (tmp_path / "o" / "masks" / "cam_01").iterdir()) == ["000001.png", "000002.png"]
