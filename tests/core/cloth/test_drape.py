"""core/cloth/drape.py: kinematic draping (paper §3, Figs. 5-6)."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.cloth import drape
from drapecap.core.cloth.collision import CollisionBody
from drapecap.core.cloth.drape import (_rotations, drape_grid, kinematic_pass, kinematic_step, start_state,
                                      swing_axes)
from drapecap.core.cloth.grid import edge_lengths
from drapecap.core.cloth.params import DrapeParams
from drapecap.core.cloth.primitives import capped_cylinder_sd, cylinder_mesh, legs_body, plane_mesh
from drapecap.core.cloth.segments import find_segments
from drapecap.core.kinematics.twist import exp_so3

TILT = np.deg2rad(20.0)
NORMAL = np.array([0.0, -np.sin(TILT), np.cos(TILT)])  # plane z = tan(20 deg) y


@pytest.fixture(scope="module")
def tilted_plane() -> CollisionBody:
    V, F = plane_mesh([0, 0, 0], NORMAL, 3.0, 31)
    return CollisionBody.build(V, F)


class FarAway:
    """A collider 1 m from every point: segments swing freely."""

    def signed_distance(self, points, upper_bound=None):
        return np.full(len(points), 1.0)


def _flat_cloth(R: int = 15, C: int = 15, height: float = 0.6) -> np.ndarray:
    """Horizontal square cloth, rings along y (ring index increasing with y), 0.5 m side."""
    y = np.linspace(-0.25, 0.25, R)
    x = np.linspace(-0.25, 0.25, C)
    Y, X = np.meshgrid(y, x, indexing="ij")
    return np.stack([X, Y, np.full_like(X, height)], axis=-1)


class TestFig5TiltedPlane:
    def test_ends_fixed_or_at_rest_and_keeps_ring_distances(self, tilted_plane) -> None:
        P = _flat_cloth()
        v0, h0 = edge_lengths(P)
        params = DrapeParams()
        state = drape_grid(P, np.zeros(P.shape[:2], bool), tilted_plane, params)
        assert 0 < state.iterations <= 50
        # every particle ended fixed on the plane (none left swinging)
        assert state.fixed.all()
        dist = state.P.reshape(-1, 3) @ NORMAL
        # particles stop at threshold / 2 up to the secant (chord vs arc) error of the last step
        assert dist.min() >= 0.5 * params.threshold - 1e-5
        assert dist.max() <= params.threshold
        # a further iteration changes nothing
        again = state.copy()
        moved = kinematic_step(again, tilted_plane, params)
        assert not moved
        assert np.abs(again.P - state.P).max() <= 1e-9
        # rotations are rigid per column: ring-to-ring distances preserved
        v1, h1 = edge_lengths(state.P)
        assert np.abs(v1 - v0).max() <= 1e-9
        assert np.abs(h1 - h0).max() <= 1e-9  # all columns moved alike here

    def test_first_contact_is_the_high_edge(self, tilted_plane) -> None:
        params = DrapeParams()
        state = start_state(_flat_cloth(), np.zeros((15, 15), bool), tilted_plane, params)
        # lowering a horizontal cloth onto z = tan(20) y: the y = +0.25 ring touches first
        np.testing.assert_array_equal(np.nonzero(state.fixed.any(axis=1))[0], [14])
        assert state.fixed[14].all()


class TestFig5OverTheEdge:
    def test_overhang_comes_to_rest_hanging(self) -> None:
        # a round table (closed solid, r = 0.3 m) tilted 20 deg under a 0.8 m cloth: the middle
        # lies on it, the rest hangs over the rim; swinging from horizontal to vertical at 2 deg a
        # step takes ~45 iterations after the contacts, so this test allows 150 (stops at rest)
        tilt = exp_so3([np.deg2rad(20.0), 0.0, 0.0])
        c0, c1 = np.zeros(3), tilt @ np.array([0.0, 0.0, 0.05])
        V, F = cylinder_mesh(c0, c1, 0.3, rings=3, segments=64)
        body = CollisionBody.build(V, F)
        P = _flat_cloth(21, 21, 0.5) * [1.6, 1.6, 1.0]  # 0.8 m side
        v0, _ = edge_lengths(P)
        params = DrapeParams(iterations=150)
        state = drape_grid(P, np.zeros((21, 21), bool), body, params)
        assert state.iterations < 150 and 0 < state.fixed.sum() < 21 * 21
        again = state.copy()
        assert not kinematic_step(again, body, params)
        assert np.abs(again.P - state.P).max() <= 1e-9
        # every free segment hangs straight below its pivot
        seg = find_segments(state.fixed, state.P)
        d = seg.far - seg.pivot
        assert np.all(np.linalg.norm(d[seg.valid, :2], axis=1) <= 1e-9)
        v1, _ = edge_lengths(state.P)
        assert np.abs(v1 - v0).max() <= 1e-9
        assert capped_cylinder_sd(state.P.reshape(-1, 3), c0, c1, 0.3).min() >= 0.0


class TestFig6Joint:
    def _chain(self, direction: np.ndarray, n: int = 4) -> tuple[np.ndarray, np.ndarray]:
        P = np.zeros((n, 1, 3))
        P[:, 0] = np.arange(n)[:, None] * 0.1 * np.asarray(direction, float)
        fixed = np.zeros((n, 1), bool)
        fixed[0] = True
        return P, fixed

    def test_axis_is_the_projected_direction_turned_90_degrees(self) -> None:
        P, fixed = self._chain([np.cos(0.3), 0.0, -np.sin(0.3)])  # 0.3 rad below horizontal, +x
        axis, angle = swing_axes(find_segments(fixed, P), np.deg2rad(2.0), np.array([0, 0, 1.0]))
        np.testing.assert_allclose(axis[0], [0, 1, 0], atol=1e-12)  # up x x_hat = y_hat
        assert angle[0] == pytest.approx(np.deg2rad(2.0))

    def test_one_step_lowers_by_two_degrees_rigidly(self) -> None:
        P, fixed = self._chain([1.0, 0, 0])
        params = DrapeParams()
        state = start_state(P, fixed, FarAway(), params)
        kinematic_step(state, FarAway(), params)
        ang = np.arctan2(-state.P[1:, 0, 2], state.P[1:, 0, 0])
        np.testing.assert_allclose(ang, np.deg2rad(2.0), atol=1e-12)
        np.testing.assert_allclose(np.linalg.norm(np.diff(state.P[:, 0], axis=0), axis=1), 0.1, atol=1e-12)

    def test_swings_back_and_rests_below_the_pivot(self) -> None:
        # 7 degrees past the vertical on the -x side: it swings back towards +x and stops below
        a = np.deg2rad(7.0)
        P, fixed = self._chain([-np.sin(a), 0.0, -np.cos(a)])
        params = DrapeParams()
        state = start_state(P, fixed, FarAway(), params)
        xs = []
        for _ in range(6):
            kinematic_step(state, FarAway(), params)
            xs.append(state.P[-1, 0, 0])
        assert xs[0] > P[-1, 0, 0]  # moved back towards the vertical (+x)
        np.testing.assert_allclose(state.P[:, 0, :2], 0.0, atol=1e-12)  # hanging straight down
        assert not kinematic_step(state, FarAway(), params)  # at rest


class TestRotations:
    def test_quarter_turn_about_z_takes_x_to_y(self) -> None:
        Rm = _rotations(np.array([[0.0, 0, 1]]), np.array([np.pi / 2]))
        np.testing.assert_allclose(Rm[0] @ [1.0, 0, 0], [0, 1, 0], atol=1e-15)

    def test_same_as_exp_so3(self) -> None:
        rng = np.random.default_rng(7)
        axis = rng.normal(size=(50, 3))
        axis /= np.linalg.norm(axis, axis=1, keepdims=True)
        angle = rng.uniform(-np.pi, np.pi, 50)
        angle[:3] = [0.0, 1e-9, np.deg2rad(2.0)]
        np.testing.assert_allclose(_rotations(axis, angle), exp_so3(axis * angle[:, None]), atol=1e-14)


def _paper_loop(state, collider, params):
    """The paper's loop: ``params.iterations`` iterations of every segment at once."""
    for _ in range(params.iterations):
        if not kinematic_step(state, collider, params):
            break
    return state


class TestKinematicPass:
    """kinematic_pass: the iterations before each segment's next contact at once (look-ahead)."""

    @staticmethod
    def _cone(body, flare: float):
        """20 x 48 cone pinned at ring 0 around the legs (radius 0.21 m at z 0.9 to ``flare`` at z 0.35)."""
        ring = np.linspace(0.0, 2 * np.pi, 48, endpoint=False)
        radius = np.linspace(0.21, flare, 20)[:, None]
        z = np.linspace(0.9, 0.35, 20)[:, None] + 0.0 * ring
        P = np.stack([radius * np.cos(ring), radius * np.sin(ring), z], axis=-1)
        pinned = np.zeros((20, 48), bool)
        pinned[0] = True
        return start_state(P, pinned, body, DrapeParams())

    @pytest.mark.parametrize("ahead", ["default", "always"])
    @pytest.mark.parametrize("pose, flare", [({"hip_flexion_deg": (60.0, 0.0)}, 0.6),
                                             ({"hip_flexion_deg": (35.0, -10.0)}, 0.8),
                                             ({"hip_abduction_deg": (20.0, 20.0)}, 0.8)])
    def test_same_draping_as_the_paper_loop(self, pose, flare, ahead, monkeypatch) -> None:
        # columns swing in and roll along the raised / spread thighs for 18-27 iterations
        if ahead == "always":  # look ahead from the first iteration on, 16 iterations at a time
            monkeypatch.setattr(drape, "_AHEAD_POINTS", 10**6)
        V, F, _, _ = legs_body(**pose)
        body = CollisionBody.build(V, F)
        params = DrapeParams()
        paper = _paper_loop(self._cone(body, flare), body, params)
        fast = self._cone(body, flare)
        passes = 0
        while kinematic_pass(fast, body, params):
            passes += 1
        assert paper.iterations >= 18
        np.testing.assert_array_equal(fast.fixed, paper.fixed)
        assert fast.iterations == paper.iterations
        np.testing.assert_allclose(fast.P, paper.P, atol=1e-12)
        assert passes <= paper.iterations
        if ahead == "always":
            assert passes < 0.8 * paper.iterations

    def test_each_segment_stops_at_the_iteration_budget(self) -> None:
        # a horizontal chain swinging freely: 45 iterations to hang, cut at 10 like the paper's loop
        P = np.zeros((5, 1, 3))
        P[:, 0, 0] = np.arange(5) * 0.1
        fixed = np.zeros((5, 1), bool)
        fixed[0] = True
        params = DrapeParams(iterations=10)
        paper = _paper_loop(start_state(P, fixed, FarAway(), params), FarAway(), params)
        fast = start_state(P, fixed, FarAway(), params)
        while kinematic_pass(fast, FarAway(), params):
            pass
        assert fast.iterations == paper.iterations == 10
        np.testing.assert_allclose(fast.P, paper.P, atol=1e-12)
        ang = np.arctan2(-fast.P[-1, 0, 2], fast.P[-1, 0, 0])
        assert ang == pytest.approx(np.deg2rad(20.0))
        assert not kinematic_pass(fast, FarAway(), params)


class TestLowering:
    def test_refuses_a_cloth_with_nothing_below(self) -> None:
        class Receding:  # the body keeps its distance: never reached
            def signed_distance(self, points, upper_bound=None):
                return np.full(len(points), 1.0)

        with pytest.raises(ValueError, match="did not reach the body"):
            drape_grid(_flat_cloth(), np.zeros((15, 15), bool), Receding())
