"""Test armatures: one leg geometry (Blender axes: +Z up, facing -Y, left = +X), bones named per scheme."""

from __future__ import annotations

from typing import Callable

import numpy as np
import pytest

from drapecap.core.rig.armature import ArmatureData

# Landmarks (metres); the rest knee is bent 1.6 deg forward, the toes point forward and down.
_SIDE_X = {"L": 0.1, "R": -0.1}


def landmarks(side: str) -> dict[str, np.ndarray]:
    x = _SIDE_X[side]
    p = {"hip": [x, 0.0, 0.92], "knee": [x, -0.012, 0.5], "ankle": [x, 0.0, 0.08], "toe": [x, -0.15, 0.01],
         "toe_end": [x, -0.2, 0.01], "pelvis_side": [x * 1.2, -0.05, 1.05]}
    p = {k: np.array(v) for k, v in p.items()}
    p["mid_thigh"] = (p["hip"] + p["knee"]) / 2
    p["mid_shin"] = (p["knee"] + p["ankle"]) / 2
    return p


CENTRE = {"floor": np.array([0.0, 0.0, 0.0]), "floor_tip": np.array([0.0, 0.3, 0.0]),
          "pelvis": np.array([0.0, 0.0, 1.0]), "spine": np.array([0.0, 0.0, 1.15]),
          "chest": np.array([0.0, 0.0, 1.4])}

# bone spec: (name, parent, head landmark, tail landmark); "{s}" = side letter, "{S}" = Left/Right,
# "{l}" = lower-case side; landmarks without a side are CENTRE keys.
SCHEMES: dict[str, tuple[list[tuple], dict[str, str]]] = {
    "blender": ([("pelvis", None, "pelvis", "spine"), ("spine", "pelvis", "spine", "chest"),
                 ("thigh.{s}", "pelvis", "hip", "knee"), ("shin.{s}", "thigh.{s}", "knee", "ankle"),
                 ("foot.{s}", "shin.{s}", "ankle", "toe"), ("toe.{s}", "foot.{s}", "toe", "toe_end")],
                {"pelvis": "pelvis", "thigh": "thigh.{s}", "shin": "shin.{s}", "foot": "foot.{s}"}),
    "rigify": ([("root", None, "floor", "floor_tip"), ("DEF-spine", "root", "pelvis", "spine"),
                ("DEF-spine.001", "DEF-spine", "spine", "chest"),
                ("DEF-pelvis.{s}", "DEF-spine", "pelvis", "pelvis_side"),
                ("DEF-thigh.{s}", "DEF-pelvis.{s}", "hip", "mid_thigh"),
                ("DEF-thigh.{s}.001", "DEF-thigh.{s}", "mid_thigh", "knee"),
                ("DEF-shin.{s}", "DEF-thigh.{s}.001", "knee", "mid_shin"),
                ("DEF-shin.{s}.001", "DEF-shin.{s}", "mid_shin", "ankle"),
                ("DEF-foot.{s}", "DEF-shin.{s}.001", "ankle", "toe"), ("DEF-toe.{s}", "DEF-foot.{s}", "toe", "toe_end"),
                ("ORG-spine", "root", "pelvis", "spine"), ("ORG-thigh.{s}", "ORG-spine", "hip", "knee"),
                ("ORG-shin.{s}", "ORG-thigh.{s}", "knee", "ankle"), ("ORG-foot.{s}", "ORG-shin.{s}", "ankle", "toe"),
                ("MCH-thigh_ik.{s}", "root", "hip", "knee"), ("MCH-shin_ik.{s}", "MCH-thigh_ik.{s}", "knee", "ankle"),
                ("thigh_fk.{s}", "root", "hip", "knee")],
               {"pelvis": "DEF-spine", "thigh": "DEF-thigh.{s}", "shin": "DEF-shin.{s}", "foot": "DEF-foot.{s}"}),
    "mixamo": ([("mixamorig:Hips", None, "pelvis", "spine"), ("mixamorig:Spine", "mixamorig:Hips", "spine", "chest"),
                ("mixamorig:{S}UpLeg", "mixamorig:Hips", "hip", "knee"),
                ("mixamorig:{S}Leg", "mixamorig:{S}UpLeg", "knee", "ankle"),
                ("mixamorig:{S}Foot", "mixamorig:{S}Leg", "ankle", "toe"),
                ("mixamorig:{S}ToeBase", "mixamorig:{S}Foot", "toe", "toe_end")],
               {"pelvis": "mixamorig:Hips", "thigh": "mixamorig:{S}UpLeg", "shin": "mixamorig:{S}Leg",
                "foot": "mixamorig:{S}Foot"}),
    "cmu": ([("Hips", None, "pelvis", "spine"), ("lowerback", "Hips", "spine", "chest"),
             ("{s}HipJoint", "Hips", "pelvis", "hip"), ("{S}Hip", "{s}HipJoint", "hip", "knee"),
             ("{S}Knee", "{S}Hip", "knee", "ankle"), ("{S}Ankle", "{S}Knee", "ankle", "toe"),
             ("{S}Toe", "{S}Ankle", "toe", "toe_end")],
            {"pelvis": "Hips", "thigh": "{S}Hip", "shin": "{S}Knee", "foot": "{S}Ankle"}),
    "bvh": ([("Hips", None, "pelvis", "spine"), ("{s}HipJoint", "Hips", "pelvis", "hip"),
             ("{S}UpLeg", "{s}HipJoint", "hip", "knee"), ("{S}Leg", "{S}UpLeg", "knee", "ankle"),
             ("{S}Foot", "{S}Leg", "ankle", "toe"), ("{S}ToeBase", "{S}Foot", "toe", "toe_end")],
            {"pelvis": "Hips", "thigh": "{S}UpLeg", "shin": "{S}Leg", "foot": "{S}Foot"}),
    "makehuman": ([("root", None, "pelvis", "spine"), ("spine05", "root", "spine", "chest"),
                   ("pelvis.{s}", "root", "pelvis", "hip"), ("upperleg01.{s}", "pelvis.{s}", "hip", "mid_thigh"),
                   ("upperleg02.{s}", "upperleg01.{s}", "mid_thigh", "knee"),
                   ("lowerleg01.{s}", "upperleg02.{s}", "knee", "mid_shin"),
                   ("lowerleg02.{s}", "lowerleg01.{s}", "mid_shin", "ankle"),
                   ("foot.{s}", "lowerleg02.{s}", "ankle", "toe"), ("toe1-1.{s}", "foot.{s}", "toe", "toe_end")],
                  {"pelvis": "root", "thigh": "upperleg01.{s}", "shin": "lowerleg01.{s}", "foot": "foot.{s}"}),
    "unreal": ([("root", None, "floor", "floor_tip"), ("pelvis", "root", "pelvis", "spine"),
                ("spine_01", "pelvis", "spine", "chest"), ("thigh_{l}", "pelvis", "hip", "knee"),
                ("thigh_twist_01_{l}", "thigh_{l}", "mid_thigh", "knee"), ("calf_{l}", "thigh_{l}", "knee", "ankle"),
                ("calf_twist_01_{l}", "calf_{l}", "mid_shin", "ankle"), ("foot_{l}", "calf_{l}", "ankle", "toe"),
                ("ball_{l}", "foot_{l}", "toe", "toe_end")],
               {"pelvis": "pelvis", "thigh": "thigh_{l}", "shin": "calf_{l}", "foot": "foot_{l}"}),
}


def _fmt(text: str | None, side: str) -> str | None:
    if text is None:
        return None
    return text.format(s=side, S={"L": "Left", "R": "Right"}[side], l=side.lower())


def scheme_bones(scheme: str) -> tuple[list[tuple[str, str | None, np.ndarray, np.ndarray]], dict[str, str]]:
    """Bones (name, parent, head, tail) of a scheme and its expected role -> bone map."""
    spec, roles = SCHEMES[scheme]
    bones, seen = [], set()
    for side in ("L", "R"):
        lm = {**CENTRE, **landmarks(side)}
        for name, parent, h, t in spec:
            n = _fmt(name, side)
            if n in seen:
                continue
            seen.add(n)
            bones.append((n, _fmt(parent, side), lm[h], lm[t]))
    expected = {"pelvis": roles["pelvis"]}
    for side in ("L", "R"):
        for r in ("thigh", "shin", "foot"):
            expected[f"{r}.{side}"] = _fmt(roles[r], side)
    return bones, expected


def make_armature(bones, name: str = "Armature", rolls=None, matrix_world=None, use_deform=None) -> ArmatureData:
    """ArmatureData from (name, parent, head, tail) tuples given in armature space."""
    return ArmatureData.from_heads_tails(name, [b[0] for b in bones], [b[1] for b in bones],
                                         [b[2] for b in bones], [b[3] for b in bones], rolls=rolls,
                                         matrix_world=matrix_world, use_deform=use_deform)


@pytest.fixture
def scheme_rig() -> Callable[..., tuple[ArmatureData, dict[str, str]]]:
    """``scheme_rig(scheme, **make_armature kwargs) -> (armature, expected roles)``."""
    def build(scheme: str, **kw) -> tuple[ArmatureData, dict[str, str]]:
        bones, expected = scheme_bones(scheme)
        return make_armature(bones, name=f"{scheme}_rig", **kw), expected
    return build


def blender_pose(arm: ArmatureData, basis: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Posed armature-space matrices as Blender computes them: ``P = P_parent (R_parent^-1 R) basis``."""
    P: dict[str, np.ndarray] = {}
    todo = [n for n in arm.names if arm.bone(n).parent is None]
    while todo:
        n = todo.pop(0)
        b = arm.bone(n)
        B = basis.get(n, np.eye(4))
        if b.parent is None:
            P[n] = b.rest_local @ B
        else:
            Rp = arm.bone(b.parent).rest_local
            P[n] = P[b.parent] @ np.linalg.inv(Rp) @ b.rest_local @ B
        todo += arm.children[n]
    return P


class RigFactory:
    """Helpers handed to tests by the ``rigs`` fixture (conftest modules cannot be imported)."""

    schemes = tuple(SCHEMES)
    scheme_bones = staticmethod(scheme_bones)
    make_armature = staticmethod(make_armature)
    landmarks = staticmethod(landmarks)
    blender_pose = staticmethod(blender_pose)


@pytest.fixture
def rigs() -> RigFactory:
    return RigFactory()


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    """A test taking a ``scheme`` argument runs once per naming scheme."""
    if "scheme" in metafunc.fixturenames:
        metafunc.parametrize("scheme", sorted(SCHEMES))
