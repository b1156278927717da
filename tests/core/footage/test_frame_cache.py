"""FrameCache: LRU order, hit / miss counts, size 0."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.footage.frame_cache import FrameCache


def _frame(value: int) -> np.ndarray:
    return np.full((1, 1, 3), value, np.uint8)


class TestFrameCache:
    def test_lru_eviction_and_counts(self) -> None:
        cache = FrameCache(2)
        cache.put(1, _frame(1))
        cache.put(2, _frame(2))
        assert cache.get(1)[0, 0, 0] == 1  # 1 becomes most recent
        cache.put(3, _frame(3))  # evicts 2
        assert 2 not in cache and 1 in cache and 3 in cache and len(cache) == 2
        assert cache.get(2) is None
        assert (cache.hits, cache.misses) == (1, 1)

    def test_size_zero_stores_nothing(self) -> None:
        cache = FrameCache(0)
        cache.put(1, _frame(1))
        assert len(cache) == 0 and cache.get(1) is None and cache.misses == 1

    def test_clear_keeps_counters(self) -> None:
        cache = FrameCache()
        cache.put(0, _frame(0))
        cache.get(0)
        cache.clear()
        assert len(cache) == 0 and cache.hits == 1 and cache.size == 8

    @pytest.mark.parametrize("size", [-1, 2.0, True])
    def test_bad_size(self, size: object) -> None:
        with pytest.raises(ValueError, match="cache size must be a non-negative int"):
            FrameCache(size)
