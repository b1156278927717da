"""bpy: the same take with its subject's rig in another form (bones renamed to a scheme, knees rolled).

A variant take is a folder whose footage, backgrounds, calibration and truth are links to the original
take's, and whose subject.blend is the original with the armature changed. Tracking both must give the
same joint angles: role detection (Mixamo, Rigify names) and the hinge axis taken from the rest geometry
(a knee bending about its local Z axis) must not depend on how the user's rig is named or rolled.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import bpy

from ..core.take import read_manifest

# Synthetic subject bone -> name in each scheme ("{s}" side letter, "{S}" Left / Right).
SCHEME_NAMES: dict[str, dict[str, str]] = {
    "mixamo": {"pelvis": "mixamorig:Hips", "spine": "mixamorig:Spine", "thigh.{s}": "mixamorig:{S}UpLeg",
               "shin.{s}": "mixamorig:{S}Leg", "foot.{s}": "mixamorig:{S}Foot"},
    "rigify": {"pelvis": "DEF-spine", "spine": "DEF-spine.001", "thigh.{s}": "DEF-thigh.{s}",
               "shin.{s}": "DEF-shin.{s}", "foot.{s}": "DEF-foot.{s}"},
}
VARIANTS: tuple[str, ...] = ("mixamo", "rigify", "knee_z")


def _expand(pattern: str, side: str) -> str:
    return pattern.replace("{s}", side).replace("{S}", "Left" if side == "L" else "Right")


def rename_bones(armature: bpy.types.Object, scheme: str) -> dict[str, str]:
    """Rename the synthetic subject's bones to ``scheme``; Blender renames the skinned meshes' vertex groups.

    Returns old -> new names. KeyError naming the bone when the rig is not the synthetic subject's.
    """
    mapping = {}
    for old, new in SCHEME_NAMES[scheme].items():
        for side in ("L", "R") if "{s}" in old else ("",):
            mapping[_expand(old, side)] = _expand(new, side)
    for old in mapping:
        if old not in armature.data.bones:
            raise KeyError(f"armature {armature.name!r} has no bone {old!r}")
    for old, new in mapping.items():
        armature.data.bones[old].name = new
    return mapping


def roll_bones(armature: bpy.types.Object, names: list[str], degrees: float = 90.0) -> None:
    """Add ``degrees`` of roll to the named bones (their rest head and tail stay; their local axes turn)."""
    bpy.context.view_layer.objects.active = armature
    bpy.ops.object.mode_set(mode="EDIT")
    try:
        for n in names:
            armature.data.edit_bones[n].roll += math.radians(degrees)
    finally:
        bpy.ops.object.mode_set(mode="OBJECT")


def apply_variant(armature: bpy.types.Object, variant: str) -> None:
    """``mixamo`` / ``rigify``: rename the bones; ``knee_z``: roll the shins 90 deg so the knee hinge is local Z."""
    if variant in SCHEME_NAMES:
        rename_bones(armature, variant)
    elif variant == "knee_z":
        roll_bones(armature, [n for n in armature.data.bones.keys() if n.startswith("shin.")])
    else:
        raise ValueError(f"unknown rig variant {variant!r}; choose one of {', '.join(VARIANTS)}")


def make_variant_take(take: Path | str, out: Path | str, variant: str) -> Path:
    """A copy of ``take`` at ``out`` whose subject.blend has the rig variant; everything else is linked."""
    take, out = Path(take).resolve(), Path(out)
    m = read_manifest(take)
    out.mkdir(parents=True, exist_ok=True)
    for entry in take.iterdir():
        if entry.name == m.subject:
            continue
        link = out / entry.name
        if link.is_symlink() or link.exists():
            link.unlink()
        os.symlink(entry, link)
    bpy.ops.wm.open_mainfile(filepath=str(take / m.subject))
    apply_variant(bpy.data.objects[m.armature], variant)
    bpy.ops.wm.save_as_mainfile(filepath=str(out / m.subject), copy=True)
    return out
