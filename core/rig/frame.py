"""The subject's body frame from rest-pose leg geometry: up, forward and left (world unit vectors)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Mapping

import numpy as np

from .armature import ArmatureData
from .errors import RigError

FOOT_MIN_HORIZONTAL = 0.25  # a foot counts as pointing forward when its toe is this far out horizontally / its length
KNEE_MIN_OFFSET = 0.005  # m: a rest knee this far in front of the hip-ankle line gives the facing direction


@dataclass(frozen=True)
class BodyFrame:
    """World unit vectors of the subject's rest pose, ``left = up x forward``.

    Attributes:
        up: (3,) from the ankles' midpoint to the hips' midpoint.
        forward: (3,) facing direction, perpendicular to ``up``.
        left: (3,) the subject's left.
        source: what gave ``forward``: ``"feet"`` (toe directions), ``"knees"`` (rest knee bend)
            or ``"names"`` (only the left/right names: ``left x up``).
    """

    up: np.ndarray
    forward: np.ndarray
    left: np.ndarray
    source: Literal["feet", "knees", "names"]


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _horizontal(v: np.ndarray, up: np.ndarray) -> np.ndarray:
    return v - (v @ up) * up


def toe_point(arm: ArmatureData, foot: str, up: np.ndarray) -> np.ndarray:
    """(3,) world position of the toe tip: the foot's tail or a descendant's head/tail farthest out horizontally."""
    ankle = arm.head(foot)
    points = [arm.tail(foot)] + [p for b in arm.descendants(foot) for p in (arm.head(b), arm.tail(b))]
    return max(points, key=lambda p: float(np.linalg.norm(_horizontal(p - ankle, up))))


def geometric_forward(arm: ArmatureData, roles: Mapping[str, str], up: np.ndarray
                      ) -> tuple[np.ndarray | None, Literal["feet", "knees", "names"]]:
    """Facing direction from the toes (both feet pointing the same way) or else the rest knee bend; None if neither."""
    toes = []
    for s in ("L", "R"):
        foot = roles[f"foot.{s}"]
        d = toe_point(arm, foot, up) - arm.head(foot)
        h = _horizontal(d, up)
        if np.linalg.norm(h) >= FOOT_MIN_HORIZONTAL * np.linalg.norm(d):
            toes.append(_unit(h))
    if len(toes) == 2 and toes[0] @ toes[1] > 0:
        return _unit(toes[0] + toes[1]), "feet"
    bend = np.zeros(3)
    for s in ("L", "R"):
        hip, knee, ankle = (arm.head(roles[f"{r}.{s}"]) for r in ("thigh", "shin", "foot"))
        axis = _unit(ankle - hip)
        off = knee - hip - ((knee - hip) @ axis) * axis  # knee's offset from the hip-ankle line
        bend += _horizontal(off, up)
    if np.linalg.norm(bend) >= 2 * KNEE_MIN_OFFSET:
        return _unit(bend), "knees"
    return None, "names"


def body_frame(arm: ArmatureData, roles: Mapping[str, str]) -> BodyFrame:
    """Up from the ankles to the hips, forward from the feet / knees (else from the left-right names).

    Raises RigError when the legs have no height or the hips no width.
    """
    hips = {s: arm.head(roles[f"thigh.{s}"]) for s in ("L", "R")}
    ankles = [arm.head(roles[f"foot.{s}"]) for s in ("L", "R")]
    up = (hips["L"] + hips["R"]) / 2 - (ankles[0] + ankles[1]) / 2
    if np.linalg.norm(up) < 1e-6:
        raise RigError(f"armature '{arm.name}': the hips are not above the ankles in the rest pose")
    up = _unit(up)
    lateral = _horizontal(hips["L"] - hips["R"], up)
    if np.linalg.norm(lateral) < 1e-6:
        raise RigError(f"armature '{arm.name}': left and right hips ({roles['thigh.L']}, {roles['thigh.R']}) coincide")
    forward, source = geometric_forward(arm, roles, up)
    if forward is None:
        forward = _unit(np.cross(lateral, up))
    else:
        forward = _unit(_horizontal(forward, up))
    return BodyFrame(up=up, forward=forward, left=_unit(np.cross(up, forward)), source=source)
