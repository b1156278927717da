"""core/overlay/writer.py: PNG frames and videos written atomically, colour order, abort."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from drapecap.core.overlay.writer import OverlayWriter, open_video, write_png_atomic


def image(value: int) -> np.ndarray:
    img = np.zeros((48, 64, 3), np.uint8)
    img[..., 0] = value           # red channel (RGB)
    return img


def leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.rglob(".*"))


class TestWritePngAtomic:
    def test_rgb_in_rgb_back(self, tmp_path):
        path = tmp_path / "a.png"
        write_png_atomic(path, image(200))
        back = cv2.cvtColor(cv2.imread(str(path)), cv2.COLOR_BGR2RGB)
        assert np.array_equal(back, image(200)) and leftovers(tmp_path) == []

    def test_unwritable_folder_raises_and_leaves_nothing(self, tmp_path):
        with pytest.raises(OSError):
            write_png_atomic(tmp_path / "missing" / "a.png", image(1))
        assert list(tmp_path.iterdir()) == []


class TestOpenVideo:
    def test_mp4v_is_available_here(self, tmp_path):
        writer, tmp, final = open_video(tmp_path / "cam", 30.0, (64, 48))
        writer.release()
        assert (tmp.name, final.name) == (".cam.partial.mp4", "cam.mp4")


class TestOverlayWriter:
    def test_pngs_and_video_per_camera(self, tmp_path):
        w = OverlayWriter(tmp_path / "out", fps=30)
        for f in (61, 62, 63):
            for cam in ("cam_01", "cam_02"):
                w.write(cam, f, image(40 * (f - 60)))
        assert not (tmp_path / "out" / "cam_01.mp4").exists()       # only after finish
        videos = w.finish()
        out = tmp_path / "out"
        assert sorted(p.name for p in (out / "cam_01").iterdir()) == ["000061.png", "000062.png", "000063.png"]
        assert videos == {c: out / f"{c}.mp4" for c in ("cam_01", "cam_02")}
        cap = cv2.VideoCapture(str(videos["cam_02"]))
        reds = []
        while True:
            ok, frame = cap.read()
            if not ok:
                break
            reds.append(float(frame[..., 2].mean()))                 # BGR: red is channel 2
        cap.release()
        assert len(reds) == 3 and np.allclose(reds, [40, 80, 120], atol=4)   # lossy codec
        assert leftovers(out) == []

    def test_abort_keeps_pngs_and_leaves_no_video(self, tmp_path):
        w = OverlayWriter(tmp_path, fps=30)
        w.write("cam_01", 1, image(10))
        w.abort()
        assert [p.name for p in tmp_path.iterdir()] == ["cam_01"] and (tmp_path / "cam_01" / "000001.png").exists()

    def test_frame_size_change_names_the_camera(self, tmp_path):
        w = OverlayWriter(tmp_path, fps=30, png=False)
        w.write("cam_01", 1, image(10))
        with pytest.raises(ValueError, match="camera 'cam_01': frame 2 is 32x48"):
            w.write("cam_01", 2, image(10)[:, :32])
        w.abort()

    def test_masks_only_when_asked(self, tmp_path):
        mask = np.zeros((48, 64), bool)
        mask[3, 5] = True
        OverlayWriter(tmp_path / "no", fps=30).write_mask("cam_01", 7, mask)
        assert not (tmp_path / "no" / "masks").exists()
        w = OverlayWriter(tmp_path / "yes", fps=30, masks=True)
        w.write_mask("cam_01", 7, mask)
        back = cv2.imread(str(tmp_path / "yes" / "masks" / "cam_01" / "000007.png"), cv2.IMREAD_UNCHANGED)
        assert back.dtype == np.uint8 and np.array_equal(back > 0, mask) and back.max() == 255

    def test_bad_fps(self, tmp_path):
        with pytest.raises(ValueError, match="fps must be positive"):
            OverlayWriter(tmp_path, fps=0)
