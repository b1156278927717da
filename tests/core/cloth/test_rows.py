import numpy as np
import pytest

from drapecap.core.cloth.rows import RowWriter, scatter_rows


class TestScatterRows:
    def test_same_as_fancy_assignment(self):
        rng = np.random.default_rng(3)
        dst = rng.normal(size=(50, 3))
        expected = dst.copy()
        idx = rng.choice(50, 17, replace=False)
        rows = rng.normal(size=(17, 3))
        expected[idx] = rows
        scatter_rows(dst, idx, rows)
        assert np.array_equal(dst, expected)

    def test_view_of_a_grid_writes_through(self):
        grid = np.zeros((4, 5, 3))
        scatter_rows(grid.reshape(-1, 3), np.array([0, 7, 19]), np.array([[1.0, 2, 3], [4, 5, 6], [7, 8, 9]]))
        assert grid[0, 0].tolist() == [1, 2, 3] and grid[1, 2].tolist() == [4, 5, 6] and grid[3, 4].tolist() == [7, 8, 9]
        assert np.count_nonzero(grid) == 9

    def test_non_contiguous_rows_are_copied(self):
        dst = np.zeros((6, 3))
        src = np.arange(18.0).reshape(3, 6)[:, ::2]  # (3, 3), not contiguous
        scatter_rows(dst, np.array([5, 0, 2]), src)
        assert dst[5].tolist() == [0, 2, 4] and dst[0].tolist() == [6, 8, 10] and dst[2].tolist() == [12, 14, 16]

    def test_rejects_a_non_contiguous_destination(self):
        dst = np.zeros((6, 6))[:, :3]
        with pytest.raises(ValueError, match="C-contiguous"):
            scatter_rows(dst, np.array([0]), np.ones((1, 3)))


class TestRowWriter:
    def test_many_scatters_into_one_array(self):
        dst = np.zeros((5, 3))
        write = RowWriter(dst)
        write(np.array([4, 1]), np.array([[1.0, 2, 3], [4, 5, 6]]))
        write(np.array([0]), np.array([[7, 8, 9]]))  # integers: converted
        write(np.array([2]), np.arange(6.0).reshape(1, 6)[:, ::2])  # strided: copied
        assert dst.tolist() == [[7, 8, 9], [4, 5, 6], [0, 2, 4], [0, 0, 0], [1, 2, 3]]

    def test_rejects_a_non_contiguous_destination(self):
        with pytest.raises(ValueError, match="C-contiguous"):
            RowWriter(np.zeros((6, 6))[:, :3])
