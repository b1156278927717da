"""The synthetic subject's measurements (metres) and the skirt's, with the derived skeleton geometry.

World axes are Blender's: +Z up, the subject faces -Y, its left side is +X; the feet stand on z = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Anthropometry:
    """A handful of body measurements; everything else is derived from them.

    Attributes (metres): height (standing, crown to floor; sets the torso top only), hip_width (skin
    width across the hips), thigh_length (hip joint to knee joint), shank_length (knee to ankle joint),
    ankle_height (ankle joint above the floor), foot_length, waist_girth, hip_girth (at the widest part
    of the hips), thigh_girth (top of the thigh), knee_girth, calf_girth, ankle_girth.
    """

    height: float = 1.68
    hip_width: float = 0.34
    thigh_length: float = 0.42
    shank_length: float = 0.41
    ankle_height: float = 0.075
    foot_length: float = 0.245
    waist_girth: float = 0.72
    hip_girth: float = 0.97
    thigh_girth: float = 0.55
    knee_girth: float = 0.37
    calf_girth: float = 0.35
    ankle_girth: float = 0.22

    def __post_init__(self) -> None:
        for name, value in vars(self).items():
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"Anthropometry.{name} must be a positive length in metres, got {value!r}")

    @property
    def hip_joint_height(self) -> float:
        """Height of the hip joints (the pelvis bone's head), metres."""
        return self.ankle_height + self.shank_length + self.thigh_length

    @property
    def hip_half_width(self) -> float:
        """Distance of each hip joint from the midline, metres (about half the skin hip width)."""
        return 0.26 * self.hip_width

    @property
    def waist_height(self) -> float:
        return self.hip_joint_height + 0.175 * self.height / 1.68

    @property
    def torso_top(self) -> float:
        """Top of the modelled lower torso (the mesh stops a little above the waist), metres."""
        return self.waist_height + 0.12 * self.height / 1.68

    @property
    def foot_forward(self) -> float:
        """Length of the foot bone from the ankle joint to the toe tip, metres."""
        return 0.78 * self.foot_length

    @property
    def leg_length(self) -> float:
        return self.thigh_length + self.shank_length

    def bone_lengths(self) -> dict[str, float]:
        """Bone -> length (metres) of thigh/shin/foot .L/.R, as used by core.angles.motion.joint_positions."""
        return {f"{bone}.{s}": v for s in ("L", "R") for bone, v in
                (("thigh", self.thigh_length), ("shin", self.shank_length), ("foot", self.foot_forward))}

    def bones(self) -> dict[str, tuple[np.ndarray, np.ndarray, str | None]]:
        """Rest-pose bone -> (head (3,), tail (3,), parent) in metres; axes as in core.angles.rest_frames."""
        H, hw, a = self.hip_joint_height, self.hip_half_width, self.ankle_height
        out: dict[str, tuple[np.ndarray, np.ndarray, str | None]] = {
            "pelvis": (np.array([0.0, 0.0, H]), np.array([0.0, 0.0, H + 0.10]), None),
            "spine": (np.array([0.0, 0.0, H + 0.10]), np.array([0.0, 0.0, self.torso_top]), "pelvis"),
        }
        for side, sx in (("L", 1.0), ("R", -1.0)):
            x = sx * hw
            out[f"thigh.{side}"] = (np.array([x, 0.0, H]), np.array([x, 0.0, H - self.thigh_length]), "pelvis")
            out[f"shin.{side}"] = (np.array([x, 0.0, H - self.thigh_length]), np.array([x, 0.0, a]), f"thigh.{side}")
            out[f"foot.{side}"] = (np.array([x, 0.0, a]), np.array([x, -self.foot_forward, a]), f"shin.{side}")
        return out


@dataclass(frozen=True)
class SkirtSpec:
    """A skirt as a grid tube hanging from the waist.

    Attributes:
        waist_circumference: metres (a little more than the body's waist girth so it does not cut in).
        hem_circumference: metres.
        length: waist to hem along the body, metres.
        rings: number of horizontal vertex rings (ring 0 = waistband).
        columns: vertices per ring.
        pinned_rings: rings from the waist that are pinned to the pelvis (the waistband).
    """

    waist_circumference: float = 0.76
    hem_circumference: float = 1.55
    length: float = 0.55
    rings: int = 14
    columns: int = 48
    pinned_rings: int = 1

    def __post_init__(self) -> None:
        for name in ("waist_circumference", "hem_circumference", "length"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"SkirtSpec.{name} must be a positive length in metres, got {v!r}")
        if self.rings < 2 or self.columns < 6:
            raise ValueError(f"SkirtSpec: need rings >= 2 and columns >= 6, got {self.rings} x {self.columns}")
        if not 1 <= self.pinned_rings < self.rings:
            raise ValueError(f"SkirtSpec.pinned_rings must be in [1, rings), got {self.pinned_rings}")
