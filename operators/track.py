"""``drapecap.track``: track the armature through the silhouettes and bake it as keyframes."""

from __future__ import annotations

import bpy

from ..core.cloth import DrapeParams
from ..core.rig.pose_bones import bone_locals
from ..core.tracker.settings import IcpSettings, SegmentationSettings, TrackerSettings
from ..core.tracker.track import TrackingError, track
from .generator_runner import GeneratorOperatorMixin, UserError
from ..core.tracker.wind_search import wind_heading
from .rig_data import read_chain_pose, read_rest_shape, write_pose_keyframes
from .skirt_cache import SkirtCache, default_cache_path
from .track_session import build_session

PROP_CONFIDENCE = "drapecap_confidence"
PROP_ERROR = "drapecap_silhouette_error"
PROP_WIND_HEADING = "drapecap_wind_heading"  # degrees in the pelvis frame: 0 towards the back, 90 the right
PROP_WIND_FORCE = "drapecap_wind_force"  # degrees of swing (0: no wind)


class DRAPECAP_OT_track(GeneratorOperatorMixin, bpy.types.Operator):
    """Track the armature through the cameras' footage and key its pose in every frame (ESC cancels; tracked frames stay keyed)"""

    bl_idname = "drapecap.track"
    bl_label = "Track"
    bl_options = {"REGISTER", "UNDO"}

    armature: bpy.props.StringProperty(name="Armature", description="Armature object to track and key")
    body: bpy.props.StringProperty(name="Body", description="Mesh skinned to the armature")
    skirt: bpy.props.StringProperty(
        name="Skirt", description="Tube-shaped skirt mesh draped on the legs in the fit (empty: no cloth model)")
    cache_path: bpy.props.StringProperty(
        name="Skirt Cache", subtype="FILE_PATH",
        description="The .pc2 point cache the draped skirt is written to (empty: beside the .blend)")
    frame_start: bpy.props.IntProperty(name="Start", default=0, description="First frame (0: the scene's start)")
    frame_end: bpy.props.IntProperty(name="End", default=0, description="Last frame (0: the scene's end)")
    bone_map: bpy.props.StringProperty(name="Bone Map", subtype="FILE_PATH",
                                       description="JSON {role: bone} for rigs whose bone names are not recognised")
    use_armature_pose: bpy.props.BoolProperty(
        name="Start From Armature Pose", default=False,
        description="Use the armature's pose at the first frame as the starting guess instead of finding it")
    use_segmentation: bpy.props.BoolProperty(
        name="Level-Set Segmentation", default=True,
        description="Segment each view with the model's shape prior (off: background-plate difference only)")
    icp_iterations: bpy.props.IntProperty(name="ICP Rounds", default=10, min=1, max=50)
    ring_coupling: bpy.props.IntProperty(
        name="Ring Coupling", default=0, min=0, max=50,
        description="Pull the skirt's rings together every this many draping iterations (0: off, the paper's "
                    "draping). Drapes a raised thigh like cloth does (hip flexion error on a knee-up take 1.5 deg "
                    "instead of 4) at 2-3 times the draping time")

    def start(self, context):
        scene = context.scene
        start = self.frame_start or scene.frame_start
        end = self.frame_end or scene.frame_end
        self._arm = bpy.data.objects.get(self.armature)
        self._session = build_session(scene, self.armature, self.body, start, end, self.bone_map, self.skirt)
        s = self._session
        self._cache = None
        if s.model.skirt is not None:
            skirt = bpy.data.objects[self.skirt]
            rest, _ = read_rest_shape(skirt, self._arm)
            self._cache = SkirtCache(skirt, s.model.skirt, rest, self.cache_path or default_cache_path(skirt), start)
        start_pose = read_chain_pose(self._arm, s.subject, frame=start) if self.use_armature_pose else None
        settings = TrackerSettings(segmentation=SegmentationSettings(enabled=self.use_segmentation),
                                   icp=IcpSettings(iterations=self.icp_iterations),
                                   cloth=DrapeParams(ring_coupling_every=self.ring_coupling))
        if not self.use_segmentation and any(p is None for p in s.plates):
            s.close()
            raise UserError("tracking without segmentation needs a background plate for every camera")
        if self._cache is not None:
            try:
                self._cache.open()
            except UserError:
                s.close()
                raise
        self._interactive = not bpy.app.background
        self._frames_done: list[int] = []
        gen = track(s.model, s.cameras, s.read_images, s.frames, settings, plates=s.plates, start_pose=start_pose,
                    report_pending=True)
        return _reporting(gen), len(s.frames)

    def consume(self, context, result) -> None:
        s = self._session
        fk = s.model.chain.forward(result.pose)
        write_pose_keyframes(self._arm, bone_locals(s.subject, fk), result.frame)
        self._arm[PROP_CONFIDENCE] = result.confidence
        self._arm.keyframe_insert(f'["{PROP_CONFIDENCE}"]', frame=result.frame, group="DrapeCap")
        self._arm[PROP_ERROR] = result.error
        self._arm.keyframe_insert(f'["{PROP_ERROR}"]', frame=result.frame, group="DrapeCap")
        if self._cache is not None and result.skirt is not None:
            self._cache.append(result.frame, result.skirt.result.positions)
            wind = result.skirt.wind
            self._arm[PROP_WIND_HEADING] = wind_heading(wind) if wind is not None else 0.0
            self._arm[PROP_WIND_FORCE] = wind.force_deg if wind is not None else 0.0
            for prop in (PROP_WIND_HEADING, PROP_WIND_FORCE):
                self._arm.keyframe_insert(f'["{prop}"]', frame=result.frame, group="DrapeCap")
        self._frames_done.append(result.frame)
        t = result.timings
        print(f"drapecap: frame {result.frame}: IoU {', '.join(f'{v:.3f}' for v in result.iou)}; "
              f"{t.get('total', 0.0):.2f} s", flush=True)
        if self._interactive:
            context.scene.frame_set(result.frame)

    def finish(self, context, cancelled: bool) -> None:
        self._session.close()
        if self._cache is not None:
            self._cache.close()


def _reporting(gen):
    """Turn the tracker's own refusal into a UserError-like stop with a message."""
    try:
        yield from gen
    except TrackingError as exc:
        raise UserError(str(exc)) from None


CLASSES = (DRAPECAP_OT_track,)
