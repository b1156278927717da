"""FootageSource base: argument checks, range checks, take-frame mapping (with an in-memory source)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from drapecap.core.footage import FootageError, FootageSource
from drapecap.core.footage.footage_source import check_fps, check_int


class _Counting(FootageSource):
    """Frames of value = index; 4x2 pixels; counts decodes."""

    def __init__(self, count: int = 5, offset: int = 0, cache_size: int = 8, shape=(2, 4, 3)) -> None:
        super().__init__(Path("mem/cam"), count, 30.0, (4, 2), offset, cache_size)
        self.decodes: list[int] = []
        self.shape = shape

    def _decode(self, index: int) -> np.ndarray:
        self.decodes.append(index)
        return np.full(self.shape, index, np.uint8)


class TestCheckInt:
    def test_accepts_integers(self) -> None:
        assert check_int(np.int64(3), "x", Path("f")) == 3 and check_int(4.0, "x", Path("f")) == 4

    @pytest.mark.parametrize("value", [True, 2.5, "2", None])
    def test_rejects_others(self, value: object) -> None:
        with pytest.raises(FootageError, match=r"f: offset must be an integer"):
            check_int(value, "offset", Path("f"))


class TestCheckFps:
    def test_values(self) -> None:
        assert check_fps(None, Path("f")) is None and check_fps("60", Path("f")) == 60.0

    @pytest.mark.parametrize("value", [0, -25, float("nan"), float("inf"), "fast"])
    def test_rejects(self, value: object) -> None:
        with pytest.raises(FootageError, match=r"f: fps must be"):
            check_fps(value, Path("f"))


class TestFootageSourceRead:
    def test_cache_avoids_second_decode(self) -> None:
        source = _Counting()
        assert source.read(2)[0, 0, 0] == 2 and source.read(2)[0, 0, 0] == 2
        assert source.decodes == [2] and (source.cache.hits, source.cache.misses) == (1, 1)

    def test_out_of_range(self) -> None:
        with pytest.raises(FootageError, match=r"mem/cam: frame index 5 out of range 0\.\.4 \(5 frames\)"):
            _Counting().read(5)

    def test_wrong_frame_shape(self) -> None:
        with pytest.raises(FootageError, match=r"mem/cam frame 1: frame is 5x2, the footage is 4x2"):
            _Counting(shape=(2, 5, 3)).read(1)


class TestFootageSourceTakeFrames:
    def test_offset_mapping(self) -> None:
        source = _Counting(count=5, offset=3)
        assert [source.index_of_take_frame(f) for f in (1, 2)] == [3, 4]
        assert source.read_take_frame(2)[0, 0, 0] == 4
        assert source.take_frame_range == (1, 2)
        with pytest.raises(FootageError, match=r"take frame 3 \(offset 3\) is footage index 5.*1\.\.2"):
            source.read_take_frame(3)

    def test_zero_offset_is_frame_minus_one(self) -> None:
        source = _Counting(count=5)
        assert source.take_frame_range == (1, 5) and source.read_take_frame(5)[0, 0, 0] == 4

    def test_close_clears_cache(self) -> None:
        source = _Counting()
        source.read(1)
        with source:
            pass
        assert len(source.cache) == 0
