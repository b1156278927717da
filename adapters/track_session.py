"""Everything tracking needs (``tracking.track_armature``), read from the scene and validated before any frame is tracked."""

from __future__ import annotations

from dataclasses import dataclass

import bpy
import cv2
import numpy as np

from ..core.camera import Camera
from ..core.footage.fit import fit_to_calibration
from ..core.rig import RigError
from ..core.rig.bone_map import load_bone_map
from ..core.rig.pose_bones import written_bones
from ..core.rig.skin import subject_skin
from ..core.rig.subject_chain import SubjectChain, build_subject_chain
from ..core.tracker.model import BodyModel
from ..core.tracker.skirt_model import SkirtModel, skirt_model_from_mesh
from . import custom_properties as props
from .jobs import UserError
from .rig_data import check_writable, read_armature, read_rest_shape, read_skinned_mesh
from .scene_cameras import camera_from_object, scene_cameras
from .scene_footage import SceneFootage


@dataclass
class TrackSession:
    """The scene's tracking problem in core types.

    Attributes:
        subject: the armature's chain (roles, rest frames).
        model: the body the tracker poses and projects.
        cameras: calibrated cameras with footage, in a fixed order.
        footage: the cameras' footage.
        plates: one clean background plate (RGB, calibrated size) or None per camera.
        frames: the frames to track.
    """

    subject: SubjectChain
    model: BodyModel
    cameras: list[Camera]
    footage: SceneFootage
    plates: list[np.ndarray | None]
    frames: list[int]

    def read_images(self, frame: int) -> list[np.ndarray | None]:
        """One RGB frame per camera, at its calibrated size."""
        return self.footage.read(frame)

    def close(self) -> None:
        self.footage.close()


def read_plate(path: str, cam: Camera) -> np.ndarray:
    img = cv2.imread(path, cv2.IMREAD_COLOR)
    if img is None:
        raise UserError(f"{path}: background plate of camera '{cam.name}' cannot be read")
    return fit_to_calibration(cv2.cvtColor(img, cv2.COLOR_BGR2RGB), cam.size)


def _skirt_model(name: str, arm: bpy.types.Object, subject: SubjectChain, skin, mesh) -> SkirtModel:
    obj = bpy.data.objects.get(name)
    if obj is None or obj.type != "MESH":
        raise UserError(f"skirt '{name}' is not a mesh object in this file")
    V, F = read_rest_shape(obj, arm)
    try:
        return skirt_model_from_mesh(skin, np.asarray(mesh.triangles), V, F, subject.frame.up, subject.frame.forward,
                                     subject.armature.head(subject.roles["pelvis"]), name=obj.name)
    except ValueError as exc:
        raise UserError(f"skirt '{name}': {exc}") from None


def build_session(scene: bpy.types.Scene, armature_name: str, body_name: str, frame_start: int, frame_end: int,
                  bone_map_path: str = "", skirt_name: str = "", max_body_vertices: int = 0) -> TrackSession:
    """Validate the scene for tracking and convert it; raises UserError naming what is wrong.

    ``skirt_name``: the skirt mesh to drape in the fit (paper §4); empty to track without the cloth model.
    ``max_body_vertices``: a denser body mesh is simplified to about this many vertices for tracking (0: as is).
    """
    arm = bpy.data.objects.get(armature_name)
    if arm is None or arm.type != "ARMATURE":
        raise UserError(f"'{armature_name}' is not an armature object in this file")
    body = bpy.data.objects.get(body_name)
    if body is None or body.type != "MESH":
        raise UserError(f"'{body_name}' is not a mesh object in this file")
    cams = [o for o in scene_cameras(scene) if props.FOOTAGE in o]
    without = [o.name for o in scene_cameras(scene) if props.FOOTAGE not in o]
    if without:
        raise UserError(f"cameras without footage: {', '.join(without)} (import footage for them, or delete them)")
    if len(cams) < 2:
        raise UserError(f"tracking needs at least two cameras with footage; the scene has {len(cams)}")
    if frame_end < frame_start:
        raise UserError(f"empty frame range {frame_start}-{frame_end}")
    try:
        bone_map = load_bone_map(bpy.path.abspath(bone_map_path)) if bone_map_path else None
        subject = build_subject_chain(read_armature(arm), bone_map=bone_map)
        mesh = read_skinned_mesh(body, arm, max_vertices=max_body_vertices or None)
        skin = subject_skin(subject, mesh)
        check_writable(arm, written_bones(subject))
        skirt = _skirt_model(skirt_name, arm, subject, skin, mesh) if skirt_name else None
    except (RigError, ValueError) as exc:
        raise UserError(str(exc)) from None
    cameras = [camera_from_object(o) for o in cams]
    frames = list(range(frame_start, frame_end + 1))
    footage = SceneFootage(cams, cameras, frames)
    try:
        plates = [read_plate(bpy.path.abspath(o[props.BACKGROUND]), c) if o.get(props.BACKGROUND) else None
                  for o, c in zip(cams, cameras)]
    except UserError:
        footage.close()
        raise
    model = BodyModel(skin=skin, faces=np.asarray(mesh.triangles), bone_of_joint=dict(subject.roles), skirt=skirt)
    return TrackSession(subject=subject, model=model, cameras=cameras, footage=footage, plates=plates, frames=frames)
