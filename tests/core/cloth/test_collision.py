"""core/cloth/collision.py: sampled-surface distance queries against a posed mesh."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.cloth.collision import CollisionBody, SurfaceSampler
from drapecap.core.mesh import exact_distance
from drapecap.core.cloth.primitives import capped_cylinder_sd, cylinder_mesh, legs_body

P0, P1, RADIUS = np.array([0.0, 0, 0]), np.array([0.0, 0, 0.8]), 0.08


@pytest.fixture(scope="module")
def cylinder() -> tuple[np.ndarray, np.ndarray, CollisionBody]:
    V, F = cylinder_mesh(P0, P1, RADIUS, rings=25, segments=40)
    return V, F, CollisionBody.build(V, F, spacing=0.02)


def _side_points(n: int, lo: float, hi: float, seed: int = 0) -> np.ndarray:
    """Points beside the cylinder's side, radial offset in [lo, hi] from the surface."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(0, 2 * np.pi, n)
    r = RADIUS + rng.uniform(lo, hi, n)
    return np.stack([r * np.cos(a), r * np.sin(a), rng.uniform(0.15, 0.65, n)], axis=1)


class TestSignedDistance:
    def test_side_accuracy_against_exact(self, cylinder) -> None:
        V, F, body = cylinder
        P = _side_points(2000, -0.03, 0.05)
        sd = body.signed_distance(P)
        truth = capped_cylinder_sd(P, P0, P1, RADIUS)
        # against the mesh itself (a 40-gon): exact distance, signs from the solid
        mesh_sd = np.sign(truth) * exact_distance(P, V, F)
        err = np.abs(sd - mesh_sd)
        assert err.max() < 1e-3  # tangent-plane estimate on a smooth side: < 1 mm at 2 cm spacing
        clear = np.abs(truth) > 5e-4  # the 40-gon lies up to 0.25 mm inside the round cylinder
        assert np.all(np.sign(sd[clear]) == np.sign(truth[clear]))

    def test_upper_bound_caps_far_points(self, cylinder) -> None:
        _, _, body = cylinder
        P = np.array([[0.5, 0.0, 0.4], [RADIUS + 0.01, 0.0, 0.4]])
        sd = body.signed_distance(P, upper_bound=0.05)
        assert sd[0] == 0.05
        assert abs(sd[1] - 0.01) < 1e-3

    def test_rim_of_a_cap_keeps_the_sign(self, cylinder) -> None:
        _, _, body = cylinder
        # just outside the sharp rim, on both sides of the cap's plane
        P = np.array([[RADIUS + 0.004, 0, 0.8 - 0.002], [RADIUS - 0.003, 0, 0.8 + 0.004],
                      [RADIUS - 0.01, 0, 0.8 - 0.01]])
        sd = body.signed_distance(P)
        assert sd[0] > 0 and sd[1] > 0 and sd[2] < 0


class TestClosestPoints:
    def test_points_land_on_the_surface(self, cylinder) -> None:
        _, _, body = cylinder
        P = _side_points(500, -0.02, 0.04, seed=1)
        Q = body.closest_points(P)
        assert np.abs(capped_cylinder_sd(Q, P0, P1, RADIUS)).max() < 1e-3


class TestPushOut:
    def test_inside_points_end_at_margin(self, cylinder) -> None:
        _, _, body = cylinder
        P = _side_points(500, -0.03, 0.02, seed=2)
        Q = body.push_out(P, margin=0.005)
        truth = capped_cylinder_sd(Q, P0, P1, RADIUS)
        assert truth.min() > 0.005 - 1e-3
        outside = capped_cylinder_sd(P, P0, P1, RADIUS) > 0.006
        np.testing.assert_array_equal(Q[outside], P[outside])  # far enough: untouched


class TestPushOutWithDistance:
    def test_same_points_as_one_push_out_pass_and_their_distances(self, cylinder) -> None:
        _, _, body = cylinder
        P = np.vstack([_side_points(300, -0.02, 0.02, seed=5), [[0.5, 0.0, 0.4]]])  # last: far away
        Q, sd = body.push_out_with_distance(P, 0.005, upper_bound=0.05)
        np.testing.assert_array_equal(Q, body.push_out(P, 0.005, passes=1, upper_bound=0.05))
        before = body.signed_distance(P, upper_bound=0.05)
        moved = before < 0.005
        assert moved.any() and (~moved[:-1]).any()
        np.testing.assert_array_equal(sd[moved], 0.005)  # moved: at the margin
        stay = ~moved
        stay[-1] = False
        np.testing.assert_array_equal(sd[stay], before[stay])  # untouched: their distance
        assert sd[-1] == 0.05 - 0.5 * body.spacing  # no sample within the bound: a lower bound
        truth = capped_cylinder_sd(Q, P0, P1, RADIUS)
        assert np.all(truth >= sd - 1e-3)  # lower bounds up to the 1 mm tangent-plane error


class TestSurfaceSampler:
    def test_pose_rebuild_matches_fresh_build(self) -> None:
        V, F, _, _ = legs_body()
        V2, _, _, _ = legs_body(hip_flexion_deg=(40.0, -10.0))
        sampler = SurfaceSampler(V, F, 0.02)
        fast = CollisionBody.from_sampler(sampler, V2)
        P = _side_points(300, -0.02, 0.05, seed=3) + [0.1, 0, 0.2]
        fresh = CollisionBody.build(V2, F, spacing=0.02)
        # same sampling pattern decided on the rest pose: identical samples and answers
        np.testing.assert_allclose(fast.signed_distance(P), fresh.signed_distance(P), atol=2e-3)

    def test_wrong_vertex_count(self) -> None:
        V, F, _, _ = legs_body()
        sampler = SurfaceSampler(V, F, 0.02, name="legs")
        with pytest.raises(ValueError, match="legs: posed vertices"):
            CollisionBody.from_sampler(sampler, V[:-1])

    def test_samples_are_spaced(self) -> None:
        V, F = cylinder_mesh(P0, P1, RADIUS, rings=9, segments=24)
        body = CollisionBody.build(V, F, spacing=0.01)
        # every point of the side lies within ~spacing of a sample
        P = _side_points(2000, 0.0, 0.0, seed=4)
        d, _ = body.tree.query(P)
        assert d.max() < 0.01


class TestNearestVertex:
    def test_returns_the_vertex_of_the_contact(self) -> None:
        V, F, bones, _ = legs_body()
        body = CollisionBody.build(V, F)
        P = np.array([[0.19, 0.0, 0.5], [-0.19, 0.0, 0.5]])  # beside the left, right leg
        np.testing.assert_array_equal(bones[body.nearest_vertex(P)], [0, 1])
        assert np.linalg.norm(V[body.nearest_vertex(P)] - [0.18, 0, 0.5], axis=1)[0] < 0.04
