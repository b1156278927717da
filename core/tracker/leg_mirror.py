"""A thigh mirrored front / back about the vertical, its knee turned to keep the shank where it was.

A skirt to below the knees hides which way each thigh points: a thigh forward and one as far behind, with the
shank in the same place, give nearly the same silhouettes. The tracker's first frame tries both (see
``TrackerSettings.start.mirrored_thigh_starts``).

Uses the subject chain's joint names ``thigh.<side>`` (hip: DoF 0 flexion), ``shin.<side>`` (knee: DoF 0
flexion) and ``foot.<side>`` (ankle).
"""

from __future__ import annotations

import numpy as np

from ..kinematics.chain import ChainPose, KinematicChain

_DOWN = np.array([0.0, 0.0, -1.0])


def leg_sides(chain: KinematicChain) -> list[str]:
    """The sides (``"L"``, ``"R"``) whose thigh, shin and foot joints the chain has, in that order."""
    joints = {j.name for j in chain.joints}
    return [s for s in ("L", "R") if {f"thigh.{s}", f"shin.{s}", f"foot.{s}"} <= joints]


def thigh_pitch(chain: KinematicChain, fk: ChainPose, side: str) -> float:
    """Signed angle (radians) from straight down to the thigh (hip -> knee), about the hip flexion axis's
    current world direction; the thigh is first projected onto the plane normal to that axis."""
    axis = fk.axis_dirs[chain.layout.index(f"thigh.{side}:0") - 6]  # the pose vector starts with the root's 6
    hip, knee = fk.joint_positions[[chain.joint_index(f"thigh.{side}"), chain.joint_index(f"shin.{side}")]]
    d = knee - hip
    d = d - axis * (axis @ d)
    return float(np.arctan2(axis @ np.cross(_DOWN, d), _DOWN @ d))


def _shank_direction(chain: KinematicChain, fk: ChainPose, side: str) -> np.ndarray:
    knee, ankle = fk.joint_positions[[chain.joint_index(f"shin.{side}"), chain.joint_index(f"foot.{side}")]]
    return (ankle - knee) / np.linalg.norm(ankle - knee)


def mirrored_thigh(chain: KinematicChain, x: np.ndarray, side: str) -> np.ndarray:
    """(P,) ``x`` with the ``side`` thigh's pitch negated (hip flexion changed by twice it) and the knee flexion
    changed to turn the shank back, clamped to the limits.

    Both signs of each change are tried and the pair whose result has the pitch closest to the negated one and
    the shank closest to the original direction is kept: which sign of a DoF flexes forward depends on the rig.
    """
    hip, knee = chain.layout.index(f"thigh.{side}:0"), chain.layout.index(f"shin.{side}:0")
    fk = chain.forward(x)
    pitch = thigh_pitch(chain, fk, side)
    shank = _shank_direction(chain, fk, side)
    best, best_cost = x, np.inf
    for hip_sign in (-2.0, 2.0):
        for knee_sign in (-1.0, 1.0):
            y = x.copy()
            y[hip] = x[hip] + hip_sign * pitch
            y[knee] = x[knee] + knee_sign * hip_sign * pitch
            y = chain.clamp(y)
            moved = chain.forward(y)
            cost = abs(thigh_pitch(chain, moved, side) + pitch) + (1.0 - shank @ _shank_direction(chain, moved, side))
            if cost < best_cost:
                best, best_cost = y, cost
    return best


def switched_sides(chain: KinematicChain, before: np.ndarray, after: np.ndarray, side: str) -> bool:
    """Whether the ``side`` thigh points to the other side of the vertical in pose ``after`` than in ``before``
    (their pitches have opposite signs): a mirrored start whose fit went back to the original side is no
    alternative, only the same start refitted."""
    return thigh_pitch(chain, chain.forward(before), side) * thigh_pitch(chain, chain.forward(after), side) < 0
