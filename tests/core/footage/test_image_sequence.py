"""Image sequences: numeric sorting, padding, gaps, several sequences in a folder, decode errors."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from drapecap.core.footage import FootageError, FootageWarning, ImageSequenceSource
from drapecap.core.footage.image_sequence import find_sequence, is_image_file


class TestIsImageFile:
    def test_extensions_case_insensitive(self) -> None:
        assert is_image_file(Path("a/000001.PNG")) and is_image_file(Path("x.jpeg"))
        assert is_image_file(Path("f.exr")) and is_image_file(Path("f.tif"))
        assert not is_image_file(Path("cam01.mp4")) and not is_image_file(Path("notes.txt"))


class TestFindSequence:
    def test_unpadded_numbers_sort_numerically(self, make_sequence) -> None:
        folder = make_sequence("seq", [1, 2, 10, 9, 100, 11])
        found = find_sequence(folder)
        assert list(found.files) == [1, 2, 9, 10, 11, 100]
        assert [p.name for p in found.files.values()] == ["1.png", "2.png", "9.png", "10.png", "11.png", "100.png"]
        assert found.pad == 0 and found.pattern == "#.png"

    def test_padded_prefix_and_suffix(self, make_sequence) -> None:
        folder = make_sequence("seq", [3, 4], name="take_{:06d}_cam.jpg")
        found = find_sequence(folder)
        assert (found.prefix, found.suffix, found.ext, found.pad) == ("take_", "_cam", ".jpg", 6)
        assert found.path_of(5) == folder / "take_000005_cam.jpg"

    def test_ignores_unnumbered_hidden_and_other_files(self, make_sequence) -> None:
        folder = make_sequence("seq", [0, 1], name="{:04d}.png")
        (folder / "notes.txt").write_text("x")
        (folder / "thumbnail.png").write_bytes(b"")
        (folder / ".0005.png").write_bytes(b"")
        assert list(find_sequence(folder).files) == [0, 1]

    def test_several_sequences_raise_listing_them(self, make_sequence) -> None:
        folder = make_sequence("seq", [1, 2], name="img_{:03d}.png")
        make_sequence("seq", [1], name="mask_{:03d}.png")
        with pytest.raises(FootageError, match=r"seq: several image sequences.*img_###\.png \(2 files\), "
                                               r"mask_###\.png \(1 files\)"):
            find_sequence(folder)

    def test_a_file_selects_its_sequence(self, make_sequence) -> None:
        folder = make_sequence("seq", [1, 2], name="img_{:03d}.png")
        make_sequence("seq", [1], name="mask_{:03d}.png")
        assert list(find_sequence(folder / "img_002.png").files) == [1, 2]

    def test_same_number_twice(self, make_sequence) -> None:
        folder = make_sequence("seq", [1], name="{}.png")
        make_sequence("seq", [1], name="{:03d}.png")
        with pytest.raises(FootageError, match=r"seq: (1|001)\.png and (001|1)\.png are both frame 1"):
            find_sequence(folder)

    def test_empty_folder(self, tmp_path: Path) -> None:
        (tmp_path / "empty").mkdir()
        with pytest.raises(FootageError, match=r"empty: no numbered images"):
            find_sequence(tmp_path / "empty")

    def test_missing_folder(self, tmp_path: Path) -> None:
        with pytest.raises(FootageError, match=r"gone: image sequence does not exist"):
            find_sequence(tmp_path / "gone")


class TestImageSequenceSource:
    def test_reads_numeric_order_as_rgb(self, make_sequence, frame_number) -> None:
        folder = make_sequence("seq", [1, 2, 3, 10, 4, 5, 6, 7, 8, 9])
        source = ImageSequenceSource(folder)
        assert (source.frame_count, source.fps, source.size, source.first_number) == (10, None, (160, 64), 1)
        assert [frame_number(source.read(i)) for i in (9, 0, 3, 8)] == [10, 1, 4, 9]
        frame = source.read(2)
        assert frame.dtype == np.uint8 and tuple(frame[50, 80]) == (255, 0, 0)  # png: exact RGB red

    def test_fps_and_offset(self, make_sequence, frame_number) -> None:
        source = ImageSequenceSource(make_sequence("seq", range(0, 6), name="{:05d}.png"), offset=2, fps=50)
        assert source.fps == 50.0 and source.take_frame_range == (1, 4)
        assert frame_number(source.read_take_frame(1)) == 2

    def test_missing_frame_in_the_middle_warns_then_raises_naming_the_file(self, make_sequence) -> None:
        folder = make_sequence("seq", [1, 2, 4, 5], name="{:04d}.png")
        with pytest.warns(FootageWarning, match=r"1 missing frame\(s\) in ####\.png: 0003\.png"):
            source = ImageSequenceSource(folder)
        assert source.frame_count == 5 and source.missing_numbers == [3]
        assert [p.name for p in source.files] == ["0001.png", "0002.png", "0004.png", "0005.png"]
        with pytest.raises(FootageError, match=r"seq/0003\.png: frame 2 is missing"):
            source.read(2)
        assert source.read(3).shape == (64, 160, 3)

    def test_undecodable_image_names_file_and_frame(self, make_sequence) -> None:
        folder = make_sequence("seq", [1, 2])
        (folder / "3.png").write_bytes(b"not a png at all")
        source = ImageSequenceSource(folder)
        with pytest.raises(FootageError, match=r"seq/3\.png: cannot decode frame 2"):
            source.read(2)

    def test_size_change_names_file(self, make_sequence) -> None:
        folder = make_sequence("seq", [1])
        cv2.imwrite(str(folder / "2.png"), np.zeros((10, 10, 3), np.uint8))
        with pytest.raises(FootageError, match=r"seq/2\.png: frame is 10x10, the footage is 160x64"):
            ImageSequenceSource(folder).read(1)

    def test_sixteen_bit_and_grey_images(self, tmp_path: Path) -> None:
        folder = tmp_path / "deep"
        folder.mkdir()
        cv2.imwrite(str(folder / "1.png"), np.full((4, 6, 3), 65535, np.uint16))
        cv2.imwrite(str(folder / "2.png"), np.full((4, 6), 128, np.uint8))
        source = ImageSequenceSource(folder)
        assert source.read(0).dtype == np.uint8 and int(source.read(0).min()) == 255
        assert source.read(1).shape == (4, 6, 3) and int(source.read(1).max()) == 128

    def test_empty_folder(self, tmp_path: Path) -> None:
        (tmp_path / "nothing").mkdir()
        with pytest.raises(FootageError, match=r"nothing: no numbered images"):
            ImageSequenceSource(tmp_path / "nothing")
