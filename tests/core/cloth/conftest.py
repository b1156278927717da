"""Shared fixtures of the cloth tests: a skirt and a two-cylinder "legs" body in a few poses."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.cloth.collision import CollisionBody, SurfaceSampler
from drapecap.core.cloth.grid import SkirtGrid, skirt_from_measures
from drapecap.core.cloth.primitives import capped_cylinder_sd, legs_body
from drapecap.core.kinematics.twist import exp_so3

POSES = {
    "standing": {},
    "legs_apart": {"hip_abduction_deg": (20.0, 20.0)},
    "left_leg_raised_60": {"hip_flexion_deg": (60.0, 0.0)},
}
LEG_RADIUS = 0.08


class Legs:
    """A posed legs body: mesh, bones, collision body and the exact solid's signed distance."""

    def __init__(self, yaw_deg: float = 0.0, **pose) -> None:
        V, F, bones, axes = legs_body(radius=LEG_RADIUS, **pose)
        Rz = exp_so3(np.deg2rad(yaw_deg) * np.array([0, 0, 1.0]))
        self.V, self.F, self.bones = V @ Rz.T, F, bones
        self.axes = axes @ Rz.T
        self.body = CollisionBody.from_sampler(SurfaceSampler(V, F, 0.02), self.V)
        self.pelvis = np.eye(4)
        self.pelvis[:3, :3] = Rz
        self.pelvis[:3, 3] = Rz @ np.array([0.0, 0.0, 0.9])

    def exact_sd(self, P: np.ndarray) -> np.ndarray:
        """(N,) exact signed distance to the union of the two solid cylinders, metres."""
        P = np.asarray(P).reshape(-1, 3)
        return np.minimum(*(capped_cylinder_sd(P, a[0], a[1], LEG_RADIUS) for a in self.axes))


@pytest.fixture(scope="session")
def skirt() -> SkirtGrid:
    """20 rings x 48 columns, waist 1.3 m, hem 1.9 m, 0.6 m long (960 particles)."""
    return skirt_from_measures(1.3, 1.9, 0.6, rings=20, columns=48)


@pytest.fixture(scope="session", params=list(POSES))
def posed_legs(request) -> tuple[str, Legs]:
    return request.param, Legs(**POSES[request.param])


@pytest.fixture(scope="session")
def standing_yawed() -> Legs:
    return Legs(yaw_deg=30.0)


@pytest.fixture(scope="session")
def legs_in_pose():
    """Factory: ``legs_in_pose("left_leg_raised_60", yaw_deg=0)`` -> Legs (cached)."""
    cache: dict = {}

    def make(pose: str, yaw_deg: float = 0.0) -> Legs:
        key = (pose, yaw_deg)
        if key not in cache:
            cache[key] = Legs(yaw_deg=yaw_deg, **POSES[pose])
        return cache[key]

    return make
