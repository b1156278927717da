"""The draping's numpy shortcuts (core.cloth.fastnp) give numpy's own answers, bit for bit."""

import numpy as np
import pytest

from drapecap.core.cloth.fastnp import all_true, any_true, count, einsum, true_indices


class TestEinsum:
    @pytest.mark.parametrize("subscripts, shapes", [("ij,ij->i", [(7, 3), (7, 3)]),
                                                    ("nij,nj->ni", [(5, 3, 3), (5, 3)]),
                                                    ("...k,...k->...", [(4, 6, 3), (4, 6, 3)]),
                                                    ("nkij,nj->nki", [(3, 4, 3, 3), (3, 3)])])
    def test_same_bits_as_numpy(self, subscripts, shapes):
        rng = np.random.default_rng(3)
        ops = [rng.normal(size=s) for s in shapes]
        assert np.array_equal(einsum(subscripts, *ops), np.einsum(subscripts, *ops))

    def test_row_dot(self):
        a = np.array([[1.0, 2.0, 3.0], [0.5, -1.0, 4.0]])
        assert einsum("ij,ij->i", a, a).tolist() == [14.0, 17.25]


class TestCount:
    def test_counts_true_and_non_zero(self):
        assert count(np.array([True, False, True])) == 2
        assert count(np.array([[0.0, np.nan], [2.0, 0.0]])) == 2  # NaN is non-zero, as for numpy
        assert count(np.zeros(0, dtype=bool)) == 0


class TestAnyTrue:
    @pytest.mark.parametrize("a", [np.zeros(5, dtype=bool), np.eye(3, dtype=bool), np.zeros((0, 3), dtype=bool),
                                   np.array([0.0, -0.0]), np.array([0.0, np.nan])])
    def test_matches_any(self, a):
        assert any_true(a) is bool(a.any())


class TestAllTrue:
    @pytest.mark.parametrize("a", [np.ones(5, dtype=bool), np.eye(3, dtype=bool), np.zeros((0, 3), dtype=bool),
                                   np.array([1.0, np.nan]), np.array([1.0, 0.0])])
    def test_matches_all(self, a):
        assert all_true(a) is bool(a.all())


class TestTrueIndices:
    def test_matches_flatnonzero(self):
        a = np.array([[True, False, True], [False, True, False]])
        assert true_indices(a).tolist() == [0, 2, 4]
        assert np.array_equal(true_indices(a), np.flatnonzero(a))
        assert true_indices(np.zeros(4, dtype=bool)).dtype == np.flatnonzero(np.zeros(4, dtype=bool)).dtype

    def test_non_contiguous(self):
        a = np.arange(12).reshape(3, 4)[:, ::2] > 4
        assert np.array_equal(true_indices(a), np.flatnonzero(a))
