"""open_source: dispatch on folder / image file / video, errors for missing paths."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from drapecap.core.footage import FootageError, ImageSequenceSource, VideoSource, open_source


class TestOpenSource:
    def test_video_file(self, make_video, frame_number) -> None:
        source = open_source(make_video("cam01.avi", 5), offset=1, fps=30)
        assert isinstance(source, VideoSource) and source.fps == 30.0 and source.offset == 1
        assert frame_number(source.read_take_frame(1)) == 1

    def test_folder_and_image_file(self, make_sequence) -> None:
        folder = make_sequence("cam_1", [1, 2, 3], name="{:06d}.png")
        for path in (folder, folder / "000002.png"):
            source = open_source(path, fps=25)
            assert isinstance(source, ImageSequenceSource) and source.frame_count == 3 and source.fps == 25.0

    def test_missing_path(self, tmp_path: Path) -> None:
        with pytest.raises(FootageError, match=r"cam09\.mp4: footage does not exist"):
            open_source(tmp_path / "cam09.mp4")

    def test_garbage_video(self, tmp_path: Path) -> None:
        path = tmp_path / "cam02.mp4"
        path.write_bytes(bytes(np.random.default_rng(1).integers(0, 256, 2000, dtype=np.uint8)))
        with pytest.raises(FootageError, match=r"cam02\.mp4: cannot open the video"):
            open_source(path)

    def test_empty_folder(self, tmp_path: Path) -> None:
        (tmp_path / "cam03").mkdir()
        with pytest.raises(FootageError, match=r"cam03: no numbered images"):
            open_source(tmp_path / "cam03")
