"""Scene-level DrapeCap settings (``scene.drapecap``, ``scene.drapecap_retarget``)."""

from __future__ import annotations

import bpy


class DRAPECAP_PG_footage_item(bpy.types.PropertyGroup):
    """One camera's footage: which camera object, which file or image folder, and its frame offset."""

    camera: bpy.props.StringProperty(name="Camera", description="Camera object name")
    path: bpy.props.StringProperty(name="Footage", description="Video file or image-sequence folder", subtype="FILE_PATH")
    offset: bpy.props.IntProperty(
        name="Offset", description="Footage frame shown at scene frame 1 (0 = the first frame), for unsynchronised starts",
        default=0,
    )


def _is_armature(self, obj) -> bool:
    return obj.type == "ARMATURE"


def _is_mesh(self, obj) -> bool:
    return obj.type == "MESH"


class DRAPECAP_PG_scene(bpy.types.PropertyGroup):
    armature: bpy.props.PointerProperty(name="Armature", type=bpy.types.Object, poll=_is_armature,
                                        description="The subject's armature, tracked and keyed")
    body: bpy.props.PointerProperty(name="Body", type=bpy.types.Object, poll=_is_mesh,
                                    description="The subject's body mesh, skinned to the armature")
    skirt: bpy.props.PointerProperty(name="Skirt", type=bpy.types.Object, poll=_is_mesh,
                                     description="Tube-shaped skirt mesh draped on the legs in the fit (paper §4); "
                                                 "empty: track without the cloth model")
    bone_map: bpy.props.StringProperty(name="Bone Map", subtype="FILE_PATH",
                                       description="JSON {role: bone} for rigs whose bone names are not recognised")
    filter_cutoff_hz: bpy.props.FloatProperty(name="Cut-off (Hz)", default=6.0, min=0.01, soft_max=20.0,
                                              description="Low-pass cut-off of the zero-phase curve filter")
    ring_coupling: bpy.props.IntProperty(
        name="Ring Coupling", default=0, min=0, max=50,
        description="Pull the skirt's rings together every this many draping iterations (0: off, the paper's "
                    "draping). Drapes a raised thigh like cloth does, at 2-3 times the draping time")
    use_armature_pose: bpy.props.BoolProperty(name="Start From Armature Pose", default=False,
                                              description="Use the armature's pose at the first frame as the start")
    calibration_path: bpy.props.StringProperty(name="Calibration", subtype="FILE_PATH")
    footage_dir: bpy.props.StringProperty(
        name="Footage Folder", description="Folder with one video or image folder per camera", subtype="DIR_PATH",
    )
    footage: bpy.props.CollectionProperty(type=DRAPECAP_PG_footage_item)
    footage_index: bpy.props.IntProperty()


class DRAPECAP_PG_retarget(bpy.types.PropertyGroup):
    """Results panel inputs for retargeting (``scene.drapecap_retarget``)."""

    target: bpy.props.PointerProperty(name="Target", type=bpy.types.Object, poll=_is_armature,
                                      description="Armature to bake the tracked motion onto")
    bone_map: bpy.props.StringProperty(name="Target Bone Map", subtype="FILE_PATH",
                                       description="JSON {role: bone} for a target whose bone names are not recognised")


CLASSES = (DRAPECAP_PG_footage_item, DRAPECAP_PG_scene, DRAPECAP_PG_retarget)


def register_extra() -> None:
    bpy.types.Scene.drapecap = bpy.props.PointerProperty(type=DRAPECAP_PG_scene)
    bpy.types.Scene.drapecap_retarget = bpy.props.PointerProperty(type=DRAPECAP_PG_retarget)


def unregister_extra() -> None:
    del bpy.types.Scene.drapecap_retarget
    del bpy.types.Scene.drapecap
