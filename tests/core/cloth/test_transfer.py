"""core/cloth/transfer.py: grid coordinates of a user's skirt mesh and the draped shape carried over."""

from __future__ import annotations

import numpy as np

from drapecap.core.cloth.transfer import grid_coordinates, interpolate_grid


def tube(R=5, C=12, radius=0.3, length=0.5):
    a = 2 * np.pi * np.arange(C) / C
    z = -np.linspace(0, length, R)
    return np.stack([np.broadcast_to(radius * np.cos(a), (R, C)), np.broadcast_to(radius * np.sin(a), (R, C)),
                     np.broadcast_to(z[:, None], (R, C))], axis=2)


class TestInterpolateGrid:
    def test_particles_exact(self):
        G = tube()
        r, c = np.meshgrid(np.arange(5), np.arange(12), indexing="ij")
        np.testing.assert_allclose(interpolate_grid(G, r.ravel(), c.ravel()), G.reshape(-1, 3), atol=1e-12)

    def test_wraps_last_column(self):
        G = tube()
        mid = interpolate_grid(G, np.array([1.0]), np.array([11.5]))[0]
        np.testing.assert_allclose(mid, 0.5 * (G[1, 11] + G[1, 0]), atol=1e-12)


class TestGridCoordinates:
    def test_points_on_grid_round_trip(self):
        G = tube()
        rng = np.random.default_rng(1)
        ring, col = rng.uniform(0, 4, 50), rng.uniform(0, 12, 50)
        P = interpolate_grid(G, ring, col)
        gc = grid_coordinates(G, P, subdivisions=16)
        back = interpolate_grid(G, gc.ring, gc.column)
        assert np.max(np.linalg.norm(back - P, axis=1)) < 0.01
        assert np.max(gc.distance) < 0.01

    def test_follows_a_moved_grid(self):
        G = tube()
        P = interpolate_grid(G, np.array([2.5]), np.array([3.25]))
        gc = grid_coordinates(G, P, subdivisions=4)
        moved = G + np.array([0.1, -0.2, 0.05])
        np.testing.assert_allclose(interpolate_grid(moved, gc.ring, gc.column), P + [0.1, -0.2, 0.05], atol=1e-9)
