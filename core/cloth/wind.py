"""The wind model (paper §3, Fig. 9).

For a wind blowing along the horizontal unit direction ``w`` with a force expressed as an angle,
every free segment (see :mod:`.segments`) rotates about the axis ``w x up`` through its pivot (the
nearest fixed point): a positive angle carries a particle hanging below its pivot downwind.
The rotation is done in sub-steps of at most ``params.step_deg``; a segment stops for good at the
sub-step where it touches the body (the touching particle is brought to ``threshold / 2``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .collision import Collider
from .drape import DrapeState, current_segments, rotate_with_contact
from .frame import horizontal
from .params import DrapeParams


@dataclass
class Wind:
    """A wind: ``direction`` (3,) the way it blows *towards*, in the pelvis frame (projected onto
    the world's horizontal plane after placing), and ``force_deg`` the swing angle, degrees.

    Pelvis frame: the subject faces -Y, so a frontal wind (blowing from the front onto the
    subject, towards its back) is ``direction = (0, +1, 0)`` and moves the hem backwards.
    """

    direction: np.ndarray
    force_deg: float

    def world_direction(self, pelvis_rotation: np.ndarray, up: np.ndarray) -> np.ndarray:
        """(3,) unit horizontal world direction for a (3, 3) pelvis world rotation."""
        d = horizontal(np.asarray(pelvis_rotation, float) @ np.asarray(self.direction, float), up)
        n = np.linalg.norm(d)
        if not np.isfinite(n) or n < 1e-9:
            raise ValueError(f"wind: direction {self.direction} has no horizontal component")
        return d / n


def apply_wind(state: DrapeState, collider: Collider, direction: np.ndarray, force_deg: float,
               params: DrapeParams) -> int:
    """Swing the free segments of ``state`` downwind in place.

    Args:
        direction: (3,) unit horizontal world direction the wind blows towards.
        force_deg: rotation angle, degrees (negative = against ``direction``).
    Returns:
        the number of segments that stopped at the body.
    """
    if not np.isfinite(force_deg):
        raise ValueError(f"wind: force must be a finite angle in degrees, got {force_deg}")
    if force_deg == 0:
        return 0
    up = params.up
    w = np.asarray(direction, dtype=np.float64).reshape(3)
    if abs(float(w @ up)) > 1e-6 or abs(np.linalg.norm(w) - 1) > 1e-6:
        raise ValueError(f"wind: direction {w} must be a horizontal unit vector")
    axis_w = np.cross(w, up)
    n_sub = int(np.ceil(abs(force_deg) / params.step_deg))
    sub = np.deg2rad(force_deg) / n_sub
    seg = current_segments(state)
    S = seg.pivot.shape[0]
    axis = np.broadcast_to(axis_w, (S, 3))
    stopped = ~seg.valid
    for _ in range(n_sub):
        if stopped.all():
            break
        angle = np.where(stopped, 0.0, sub)
        touched, _ = rotate_with_contact(state, seg, axis, angle, collider, params)
        stopped |= touched
    return int(np.count_nonzero(stopped & seg.valid))
