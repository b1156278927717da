"""core/filtering/runs.py: runs of consecutive frames."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.filtering import consecutive_runs


class TestConsecutiveRuns:
    def test_splits_at_gaps(self):
        frames = np.array([3, 4, 5, 8, 9, 12])
        runs = consecutive_runs(frames)
        assert [frames[r].tolist() for r in runs] == [[3, 4, 5], [8, 9], [12]]

    def test_empty(self):
        assert consecutive_runs(np.array([])) == []

    def test_rejects_subframes_and_unsorted(self):
        with pytest.raises(ValueError, match="whole numbers"):
            consecutive_runs(np.array([1.0, 1.5, 2.0]))
        with pytest.raises(ValueError, match="strictly increasing"):
            consecutive_runs(np.array([1, 3, 2]))
