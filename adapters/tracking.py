"""Tracking an armature through the scene's footage, keying its pose on every frame as the results arrive.

:func:`track_armature` validates the scene and returns a :class:`~.jobs.Job`; running it (``run_job``, or the
``drapecap.track`` operator's modal loop) keys each frame's pose, confidence and silhouette error on the
armature (and the wind on it, the draped skirt in its point cache) as soon as the tracker yields it, so a
cancel keeps every frame tracked.
"""

from __future__ import annotations

import bpy
import numpy as np

from ..core.cloth import DrapeParams
from ..core.rig.pose_bones import bone_locals
from ..core.tracker.result import FrameResult
from ..core.tracker.settings import IcpSettings, SegmentationSettings, TrackerSettings
from ..core.tracker.track import TrackingError, track
from ..core.tracker.wind_search import wind_heading
from . import custom_properties as props
from .jobs import Job, UserError
from .rig_data import read_chain_pose, read_rest_shape, write_pose_keyframes
from .skirt_cache import SkirtCache, default_cache_path
from .track_session import TrackSession, build_session

KEY_GROUP = "DrapeCap"  # the action group of the keyed custom properties


class TrackJob(Job):
    """The tracking of one armature over a frame range (made by :func:`track_armature`)."""

    def __init__(self, armature: bpy.types.Object, session: TrackSession, cache: SkirtCache | None,
                 settings: TrackerSettings, start_pose: np.ndarray | None) -> None:
        self.armature, self.session, self.cache = armature, session, cache
        self.total = len(session.frames)
        self.warnings = []
        s = session
        self.items = _reporting(track(s.model, s.cameras, s.read_images, s.frames, settings, plates=s.plates,
                                      start_pose=start_pose, report_pending=True))

    def consume(self, result: FrameResult) -> None:
        """Key the frame's pose, confidence and silhouette error (and the skirt's draping and wind)."""
        s, arm = self.session, self.armature
        fk = s.model.chain.forward(result.pose)
        write_pose_keyframes(arm, bone_locals(s.subject, fk), result.frame)
        arm[props.CONFIDENCE] = result.confidence
        arm.keyframe_insert(props.key_path(props.CONFIDENCE), frame=result.frame, group=KEY_GROUP)
        arm[props.SILHOUETTE_ERROR] = result.error
        arm.keyframe_insert(props.key_path(props.SILHOUETTE_ERROR), frame=result.frame, group=KEY_GROUP)
        if self.cache is not None and result.skirt is not None:
            self.cache.append(result.frame, result.skirt.result.positions)
            wind = result.skirt.wind
            arm[props.WIND_HEADING] = wind_heading(wind) if wind is not None else 0.0
            arm[props.WIND_FORCE] = wind.force_deg if wind is not None else 0.0
            for prop in (props.WIND_HEADING, props.WIND_FORCE):
                arm.keyframe_insert(props.key_path(prop), frame=result.frame, group=KEY_GROUP)
        t = result.timings
        print(f"drapecap: frame {result.frame}: IoU {', '.join(f'{v:.3f}' for v in result.iou)}; "
              f"{t.get('total', 0.0):.2f} s", flush=True)

    def close(self, cancelled: bool) -> None:
        """Close the footage and the skirt's point cache (valid up to the last frame keyed)."""
        self.session.close()
        if self.cache is not None:
            self.cache.close()


def track_armature(scene: bpy.types.Scene, armature: str, body: str, *, skirt: str = "", cache_path: str = "",
                   frame_start: int = 0, frame_end: int = 0, bone_map: str = "", use_armature_pose: bool = False,
                   use_segmentation: bool = True, icp_iterations: int = 10, ring_coupling: int = 0) -> TrackJob:
    """The tracking job of the armature object named ``armature``, skinned mesh ``body``, through the scene's cameras.

    Args:
        scene: the scene with DrapeCap cameras that have footage.
        skirt: the skirt mesh draped in the fit (paper §4); "" to track without the cloth model.
        cache_path: the skirt's .pc2 point cache ("//" relative to the .blend; "": beside the .blend).
        frame_start, frame_end: the inclusive frame range (0: the scene's start / end).
        bone_map: JSON {role: bone} file for rigs whose bone names are not recognised.
        use_armature_pose: start from the armature's pose on the first frame instead of searching for it.
        use_segmentation: level-set segmentation with the model's shape prior (off: plate differences only).
        icp_iterations: ICP rounds per frame (``TrackerSettings.icp.iterations``).
        ring_coupling: ``TrackerSettings.cloth.ring_coupling_every`` (0: the paper's draping).

    Raises:
        UserError naming what is wrong, before anything in the scene changes (the skirt's cache file and
        Mesh Cache modifier are set up last).
    """
    start = frame_start or scene.frame_start
    end = frame_end or scene.frame_end
    arm = bpy.data.objects.get(armature)
    session = build_session(scene, armature, body, start, end, bone_map, skirt)
    cache = None
    if session.model.skirt is not None:
        skirt_obj = bpy.data.objects[skirt]
        rest, _ = read_rest_shape(skirt_obj, arm)
        cache = SkirtCache(skirt_obj, session.model.skirt, rest, cache_path or default_cache_path(skirt_obj), start)
    start_pose = read_chain_pose(arm, session.subject, frame=start) if use_armature_pose else None
    settings = TrackerSettings(segmentation=SegmentationSettings(enabled=use_segmentation),
                               icp=IcpSettings(iterations=icp_iterations),
                               cloth=DrapeParams(ring_coupling_every=ring_coupling))
    if not use_segmentation and any(p is None for p in session.plates):
        session.close()
        raise UserError("tracking without segmentation needs a background plate for every camera")
    if cache is not None:
        try:
            cache.open()
        except UserError:
            session.close()
            raise
    return TrackJob(arm, session, cache, settings, start_pose)


def _reporting(gen):
    """Turn the tracker's own refusal into a UserError-like stop with a message."""
    try:
        yield from gen
    except TrackingError as exc:
        raise UserError(str(exc)) from None
