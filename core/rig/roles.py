"""Find the pelvis, thighs, shins and feet of an armature by role (names first, then hierarchy and geometry).

Roles (the keys of a bone map and of the chain's joints; the names of DrapeCap's own subject)::

    pelvis   the root of the legs (nearest common ancestor of both thighs); 6-DoF root
    thigh.L  thigh.R   head = hip joint
    shin.L   shin.R    head = knee joint  (below the thigh, possibly through twist bones)
    foot.L   foot.R    head = ankle joint (below the shin)

Detection: every bone name is parsed (:mod:`.names`); a leg role's candidates are the bones of the
right side whose base word is one of its words (thigh: thigh/upleg/upperleg/femur/hip, shin:
shin/calf/lowerleg/leg/knee/shank/tibia, foot: foot/ankle), ranked DEF- first, then unprefixed,
ORG-, MCH-, then by word, then lowest segment index (so ``DEF-thigh.L.001`` loses to ``DEF-thigh.L``).
The first thigh -> shin -> foot triple with each bone below the previous one wins. The pelvis is the
nearest common ancestor of the two thighs. Then geometry: the bones named left must be on the
subject's left, the facing direction coming from the toes or the rest knee bend.

An explicit bone map (role -> bone name) fixes the roles it names; the rest are still detected.
Mapped leg roles are not checked against the geometry (the map overrides names and geometry), but
the hierarchy still is (a leg bone must be below the pelvis).
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

from .armature import ArmatureData
from .errors import RigError
from .frame import body_frame
from .names import FOOT_WORDS, SHIN_WORDS, THIGH_WORDS, candidate_key, parse_bone_name, word_rank

SIDES: tuple[str, str] = ("L", "R")
LEG_ROLES: tuple[str, ...] = ("thigh", "shin", "foot")
ROLES: tuple[str, ...] = ("pelvis",) + tuple(f"{r}.{s}" for s in SIDES for r in LEG_ROLES)
ROLE_WORDS: dict[str, tuple[str, ...]] = {"thigh": THIGH_WORDS, "shin": SHIN_WORDS, "foot": FOOT_WORDS}
_JOINT_NAMES = {"thigh": "hip", "shin": "knee", "foot": "ankle"}
_SIDE_NAMES = {"L": "left", "R": "right"}
_MAX_LISTED = 80


def _bone_list(arm: ArmatureData) -> str:
    names = arm.names
    more = f" ... ({len(names) - _MAX_LISTED} more)" if len(names) > _MAX_LISTED else ""
    return ", ".join(names[:_MAX_LISTED]) + more


_EXAMPLES = {"thigh": ("thigh.{s}", "{W}UpLeg", "thigh_{l}", "{W}Hip", "upperleg01.{s}", "DEF-thigh.{s}"),
             "shin": ("shin.{s}", "{W}Leg", "calf_{l}", "{W}Knee", "lowerleg01.{s}", "DEF-shin.{s}"),
             "foot": ("foot.{s}", "{W}Foot", "foot_{l}", "{W}Ankle", "DEF-foot.{s}")}


def _examples(role: str, side: str) -> str:
    """Typical names of a role, for error messages: ``shin.L/LeftLeg/calf_l/...``."""
    names = [e.format(s=side, l=side.lower(), W=_SIDE_NAMES[side].capitalize()) for e in _EXAMPLES[role]]
    return "/".join(names)


def check_bone_map(arm: ArmatureData, bone_map: Mapping[str, str], source: str = "bone map") -> dict[str, str]:
    """Validate role keys and bone names of a bone map; returns a plain dict copy."""
    out: dict[str, str] = {}
    for role, bone in bone_map.items():
        if role not in ROLES:
            raise RigError(f"{source}: unknown role '{role}'; roles are {', '.join(ROLES)}")
        if not isinstance(bone, str) or bone not in arm:
            raise RigError(f"{source}: role '{role}' names bone {bone!r}, which armature '{arm.name}' does not have; "
                           f"bones are: {_bone_list(arm)}")
        out[role] = bone
    return out


def _candidates(arm: ArmatureData, role: str, side: str) -> list[str]:
    words = ROLE_WORDS[role]
    parts = [parse_bone_name(n) for n in arm.names]
    found = [p for p in parts if p.side == side and word_rank(p, words) is not None]
    return [p.name for p in sorted(found, key=lambda p: candidate_key(p, words))]


def _leg(arm: ArmatureData, side: str, fixed: Mapping[str, str]) -> tuple[dict[str, str], list[str]]:
    """Best thigh/shin/foot triple of one side; returns (roles found, error lines for the missing ones)."""
    cands = {r: [fixed[f"{r}.{side}"]] if f"{r}.{side}" in fixed else _candidates(arm, r, side) for r in LEG_ROLES}
    best: dict[str, str] = {}
    for thigh in cands["thigh"]:
        shins = [b for b in cands["shin"] if arm.is_below(b, thigh)]
        for shin in shins:
            feet = [b for b in cands["foot"] if arm.is_below(b, shin)]
            if feet:
                return {"thigh": thigh, "shin": shin, "foot": feet[0]}, []
            if len(best) < 2:
                best = {"thigh": thigh, "shin": shin}
        if not best:
            best = {"thigh": thigh}
    errors = []
    for i, r in enumerate(LEG_ROLES):
        if r in best:
            continue
        what = f"no {_SIDE_NAMES[side]} {_JOINT_NAMES[r]} ({r}.{side})"
        above = best.get(LEG_ROLES[i - 1]) if i else None
        if not cands[r]:
            errors.append(f"{what}: looked for {_examples(r, side)}")
        elif above is not None:
            errors.append(f"{what}: candidates {', '.join(cands[r])} are not below '{above}'")
    return best, errors


def find_roles(arm: ArmatureData, bone_map: Mapping[str, str] | None = None) -> dict[str, str]:
    """Role -> bone name for every role in :data:`ROLES`.

    Args:
        arm: the armature's rest data.
        bone_map: optional explicit role -> bone name (partial or complete); overrides detection.
    Raises:
        RigError naming the missing roles (with the names looked for and the armature's bones),
        a mapped bone that does not exist, a leg bone not below the pelvis, or a left leg on the right.
    """
    fixed = check_bone_map(arm, bone_map or {})
    roles: dict[str, str] = {}
    errors: list[str] = []
    for side in SIDES:
        found, errs = _leg(arm, side, fixed)
        roles.update({f"{r}.{side}": b for r, b in found.items()})
        errors += errs
    if errors:
        raise RigError(f"armature '{arm.name}': " + "; ".join(errors)
                       + f" (with any namespace:, side marker or DEF-/ORG-/MCH- prefix); bones are: {_bone_list(arm)}"
                       f" (give a bone map for other names)")
    roles = {"pelvis": fixed.get("pelvis") or _pelvis(arm, roles["thigh.L"], roles["thigh.R"]), **roles}
    for role in ROLES[1:]:
        if not arm.is_below(roles[role], roles["pelvis"]):
            raise RigError(f"armature '{arm.name}': leg bone '{roles[role]}' ({role}) is not below the pelvis "
                           f"'{roles['pelvis']}'")
    if len(set(roles.values())) != len(roles):
        raise RigError(f"armature '{arm.name}': one bone has two roles: {roles}")
    _check_sides(arm, roles, fixed)
    return {r: roles[r] for r in ROLES}


def _pelvis(arm: ArmatureData, thigh_l: str, thigh_r: str) -> str:
    right = set(arm.ancestors(thigh_r))
    for a in arm.ancestors(thigh_l):
        if a in right:
            return a
    raise RigError(f"armature '{arm.name}': no pelvis: the thighs '{thigh_l}' and '{thigh_r}' have no common "
                   f"parent bone (map the 'pelvis' role explicitly)")


def _check_sides(arm: ArmatureData, roles: Mapping[str, str], fixed: Mapping[str, str]) -> None:
    """Bones named left must lie on the subject's left (skipped for mapped legs and when nothing gives the facing)."""
    if all(f"thigh.{s}" in fixed for s in SIDES):
        return
    frame = body_frame(arm, roles)
    if frame.source == "names":
        return
    lateral = arm.head(roles["thigh.L"]) - arm.head(roles["thigh.R"])
    if lateral @ frame.left <= 0:
        raise RigError(f"armature '{arm.name}': the bones named left ({roles['thigh.L']}, {roles['shin.L']}, "
                       f"{roles['foot.L']}) are on the subject's right side (facing {np.round(frame.forward, 3).tolist()}"
                       f" from the {frame.source}); give a bone map")
