"""VideoSource: probing, forward reading vs seeking, cache, offset, errors, the real Pose2Sim videos."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from drapecap.core.footage import FootageError, VideoSource
from drapecap.core.footage.video_source import count_frames

COUNT = 40


@pytest.fixture(params=[("clip.avi", "MJPG"), ("clip.mp4", "mp4v")], ids=["mjpg-avi", "mp4v-mp4"])
def clip(request: pytest.FixtureRequest, make_video) -> Path:
    name, fourcc = request.param
    return make_video(name, COUNT, fps=25.0, fourcc=fourcc)


class TestVideoSourceProbe:
    def test_count_fps_size_from_container(self, clip: Path) -> None:
        with VideoSource(clip) as source:
            assert source.frame_count == COUNT
            assert source.fps == pytest.approx(25.0)
            assert source.size == (160, 64)
            assert source.offset == 0

    def test_fps_argument_overrides_container(self, clip: Path) -> None:
        assert VideoSource(clip, fps=120).fps == 120.0


class TestCountFrames:
    def test_counting_by_grabbing_agrees_with_container(self, clip: Path) -> None:
        assert count_frames(clip) == COUNT

    def test_missing_file(self, tmp_path: Path) -> None:
        with pytest.raises(FootageError, match=r"absent\.avi: video file does not exist"):
            count_frames(tmp_path / "absent.avi")


class TestVideoSourceRead:
    def test_random_access(self, clip: Path, frame_number) -> None:
        source = VideoSource(clip, cache_size=0)
        order = [17, 3, 39, 0, 25, 24, 38]
        assert [frame_number(source.read(i)) for i in order] == order

    def test_sequential_reads_forward_without_seeking(self, clip: Path, frame_number) -> None:
        source = VideoSource(clip)  # frame 0 was decoded and cached when opening
        assert [frame_number(source.read(i)) for i in range(COUNT)] == list(range(COUNT))
        assert source.seeks == 0

    def test_sequential_without_cache_seeks_once_back_to_frame_0(self, clip: Path, frame_number) -> None:
        source = VideoSource(clip, cache_size=0)
        assert [frame_number(source.read(i)) for i in range(COUNT)] == list(range(COUNT))
        assert source.seeks == 1

    def test_backwards_access_seeks_each_frame(self, clip: Path, frame_number) -> None:
        source = VideoSource(clip, cache_size=0)
        order = list(range(COUNT - 1, -1, -1))
        assert [frame_number(source.read(i)) for i in order] == order
        assert source.seeks == COUNT  # every backward step is a jump; the first jumps past the grab window

    def test_small_forward_jump_grabs_large_jump_seeks(self, clip: Path, frame_number) -> None:
        source = VideoSource(clip, cache_size=0, max_forward_grab=5)
        assert frame_number(source.read(5)) == 5 and source.seeks == 0
        assert frame_number(source.read(11)) == 11 and source.seeks == 0
        assert frame_number(source.read(30)) == 30 and source.seeks == 1

    def test_returns_rgb_uint8_read_only(self, clip: Path) -> None:
        frame = VideoSource(clip).read(4)
        assert frame.shape == (64, 160, 3) and frame.dtype == np.uint8
        red = frame[40:60, 10:150].reshape(-1, 3).mean(axis=0)
        assert red[0] > 200 and red[1] < 60 and red[2] < 60
        with pytest.raises(ValueError):
            frame[0, 0, 0] = 1

    def test_read_after_close_reopens(self, clip: Path, frame_number) -> None:
        source = VideoSource(clip)
        source.close()
        assert frame_number(source.read(9)) == 9


class TestVideoSourceCache:
    def test_hits_and_lru_eviction(self, clip: Path) -> None:
        source = VideoSource(clip, cache_size=2)
        source.read(1)
        source.read(2)
        hits, misses = source.cache.hits, source.cache.misses
        source.read(2)
        assert (source.cache.hits, source.cache.misses) == (hits + 1, misses)
        source.read(3)  # evicts 1
        source.read(1)
        assert (source.cache.hits, source.cache.misses) == (hits + 1, misses + 2)

    def test_first_frame_cached_when_opening(self, clip: Path) -> None:
        source = VideoSource(clip)
        source.read(0)
        assert source.cache.hits == 1 and source.seeks == 0


class TestVideoSourceOffset:
    def test_positive_offset(self, clip: Path, frame_number) -> None:
        source = VideoSource(clip, offset=5)
        assert source.index_of_take_frame(1) == 5
        assert frame_number(source.read_take_frame(1)) == 5
        assert frame_number(source.read_take_frame(10)) == 14
        assert source.take_frame_range == (1, COUNT - 5)

    def test_negative_offset(self, clip: Path, frame_number) -> None:
        source = VideoSource(clip, offset=-2)
        assert frame_number(source.read_take_frame(3)) == 0
        assert source.take_frame_range == (3, COUNT + 2)
        with pytest.raises(FootageError, match=r"clip\..*take frame 2 \(offset -2\).*3\.\.42"):
            source.read_take_frame(2)


class TestVideoSourceErrors:
    def test_missing_file(self, tmp_path: Path) -> None:
        with pytest.raises(FootageError, match=r"nope\.mp4: video file does not exist"):
            VideoSource(tmp_path / "nope.mp4")

    def test_undecodable_file(self, tmp_path: Path) -> None:
        path = tmp_path / "garbage.mp4"
        path.write_bytes(np.random.default_rng(0).integers(0, 256, 4096, dtype=np.uint8).tobytes())
        with pytest.raises(FootageError, match=r"garbage\.mp4: cannot open the video"):
            VideoSource(path)

    def test_index_out_of_range(self, clip: Path) -> None:
        source = VideoSource(clip)
        with pytest.raises(FootageError, match=rf"clip\..*: frame index {COUNT} out of range 0\.\.{COUNT - 1}"):
            source.read(COUNT)
        with pytest.raises(FootageError, match=r"frame index -1 out of range"):
            source.read(-1)

    def test_non_integer_index_and_offset(self, clip: Path) -> None:
        with pytest.raises(FootageError, match=r"offset must be an integer, got 1\.5"):
            VideoSource(clip, offset=1.5)
        with pytest.raises(FootageError, match=r"frame index must be an integer, got '3'"):
            VideoSource(clip).read("3")


class TestVideoSourceRealPose2SimDemo:
    def test_four_cameras_probe_and_ends(self, shared_data: Path) -> None:
        folder = shared_data / "real" / "pose2sim_demo_singleperson" / "videos"
        sizes = {}
        for name in ("cam01", "cam02", "cam03", "cam04"):
            with VideoSource(folder / f"{name}.mp4") as source:
                assert source.frame_count == 100
                assert source.fps == pytest.approx(60.0)
                assert source.size in ((1080, 1920), (1088, 1920))
                for index in (0, 99):
                    frame = source.read(index)
                    assert frame.shape == (1920, source.size[0], 3) and frame.dtype == np.uint8
                sizes[name] = source.size
        print("Pose2Sim demo video sizes (w, h):", sizes)
        assert sizes == {"cam01": (1080, 1920), "cam02": (1080, 1920),
                         "cam03": (1088, 1920), "cam04": (1088, 1920)}

    def test_seek_lands_on_the_same_frame_as_reading_forward(self, shared_data: Path) -> None:
        path = shared_data / "real" / "pose2sim_demo_singleperson" / "videos" / "cam01.mp4"
        forward = VideoSource(path, cache_size=0, max_forward_grab=100)
        jumped = VideoSource(path, cache_size=0, max_forward_grab=0)
        for index in (57, 12):
            a, b = forward.read(index), jumped.read(index)
            assert np.array_equal(a, b), f"frame {index} differs after seeking"
        assert forward.seeks == 1 and jumped.seeks == 2  # 12 < 57: the forward reader seeks back once


class TestVideoSourceArguments:
    def test_negative_forward_grab(self, make_video) -> None:
        with pytest.raises(FootageError, match=r"clip\.avi: max_forward_grab must be >= 0, got -1"):
            VideoSource(make_video("clip.avi", 3), max_forward_grab=-1)

    def test_bad_cache_size_names_file(self, make_video) -> None:
        with pytest.raises(FootageError, match=r"clip\.avi: cache size must be a non-negative int"):
            VideoSource(make_video("clip.avi", 3), cache_size=-2)
