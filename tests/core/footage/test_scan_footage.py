"""scan_footage_dir: videos and image-sequence subfolders keyed by stem; errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from drapecap.core.footage import FootageError, scan_footage_dir


class TestScanFootageDir:
    def test_videos_and_sequence_folders(self, tmp_path: Path, make_sequence) -> None:
        for name in ("cam01.mp4", "Camera2.AVI", "notes.txt", ".hidden.mp4"):
            (tmp_path / name).write_bytes(b"")
        make_sequence("cam_3", [1, 2], name="{:06d}.png")
        (tmp_path / "empty_dir").mkdir()
        assert scan_footage_dir(tmp_path) == {"Camera2": tmp_path / "Camera2.AVI", "cam01": tmp_path / "cam01.mp4",
                                              "cam_3": tmp_path / "cam_3"}

    def test_real_pose2sim_videos(self, shared_data: Path) -> None:
        folder = shared_data / "real" / "pose2sim_demo_singleperson" / "videos"
        assert scan_footage_dir(folder) == {f"cam0{i}": folder / f"cam0{i}.mp4" for i in range(1, 5)}

    def test_same_stem_twice(self, tmp_path: Path) -> None:
        (tmp_path / "cam01.mp4").write_bytes(b"")
        (tmp_path / "cam01.avi").write_bytes(b"")
        with pytest.raises(FootageError, match=r"cam01\.avi and cam01\.mp4 are both footage named 'cam01'"):
            scan_footage_dir(tmp_path)

    def test_empty_folder(self, tmp_path: Path) -> None:
        with pytest.raises(FootageError, match=r"no videos .* or image-sequence subfolders$"):
            scan_footage_dir(tmp_path)

    def test_folder_that_is_itself_a_sequence(self, make_sequence) -> None:
        folder = make_sequence("cam1", [1, 2])
        with pytest.raises(FootageError, match=r"cam1: no videos.*open it as one camera's image sequence"):
            scan_footage_dir(folder)

    def test_missing_folder(self, tmp_path: Path) -> None:
        with pytest.raises(FootageError, match=r"absent: footage folder does not exist"):
            scan_footage_dir(tmp_path / "absent")
