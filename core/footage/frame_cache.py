"""A small least-recently-used cache of decoded frames."""

from __future__ import annotations

from collections import OrderedDict

import numpy as np


class FrameCache:
    """LRU map frame index -> (H, W, 3) uint8 frame, holding at most ``size`` frames (0 disables).

    Counts ``hits`` and ``misses`` of :meth:`get`.
    """

    def __init__(self, size: int = 8) -> None:
        if isinstance(size, bool) or not isinstance(size, int) or size < 0:
            raise ValueError(f"cache size must be a non-negative int, got {size!r}")
        self.size = size
        self.hits = 0
        self.misses = 0
        self._frames: OrderedDict[int, np.ndarray] = OrderedDict()

    def get(self, index: int) -> np.ndarray | None:
        """The cached frame or None; a hit makes it the most recently used."""
        frame = self._frames.get(index)
        if frame is None:
            self.misses += 1
            return None
        self.hits += 1
        self._frames.move_to_end(index)
        return frame

    def put(self, index: int, frame: np.ndarray) -> None:
        """Store a frame, evicting the least recently used beyond ``size``."""
        if self.size == 0:
            return
        self._frames[index] = frame
        self._frames.move_to_end(index)
        while len(self._frames) > self.size:
            self._frames.popitem(last=False)

    def __contains__(self, index: int) -> bool:
        return index in self._frames

    def __len__(self) -> int:
        return len(self._frames)

    def clear(self) -> None:
        """Drop all frames (the counters are kept)."""
        self._frames.clear()
