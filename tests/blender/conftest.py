"""Blender-side fixtures: the bpy module with the extension registered, and a fresh empty scene."""

from __future__ import annotations

import pytest

bpy = pytest.importorskip("bpy")


@pytest.fixture(scope="session")
def registered():
    """Register DrapeCap's classes once for the session (as enabling the extension does)."""
    import drapecap

    bpy.ops.wm.read_factory_settings(use_empty=True)
    drapecap.register()
    yield drapecap
    drapecap.unregister()


@pytest.fixture
def scene(registered):
    """An empty file with DrapeCap registered; returns the scene."""
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    return bpy.context.scene


def scene_snapshot() -> dict:
    """What a failed import must not change: every datablock collection's names."""
    return {
        "objects": sorted(o.name for o in bpy.data.objects),
        "cameras": sorted(c.name for c in bpy.data.cameras),
        "collections": sorted(c.name for c in bpy.data.collections),
        "movieclips": sorted(c.name for c in bpy.data.movieclips),
        "images": sorted(i.name for i in bpy.data.images),
        "frame_range": (bpy.context.scene.frame_start, bpy.context.scene.frame_end),
        "fps": (bpy.context.scene.render.fps, bpy.context.scene.render.fps_base),
        "resolution": (bpy.context.scene.render.resolution_x, bpy.context.scene.render.resolution_y),
    }


def keyed_walk(scene, n: int, tracked=None, body: bool = False, confidence=lambda f: 0.5 + 0.01 * f,
               error: float | None = None) -> bpy.types.Object:
    """The generator's armature (with its skinned body if ``body``) keyed with the procedural walk on frames
    1..n at 60 fps; on the ``tracked`` frames (default: all) the confidence ``confidence(f)`` is keyed, and the
    silhouette error ``error`` when given."""
    from drapecap.adapters import custom_properties as props
    from drapecap.sample_scenes.animate import keyframe_motion
    from drapecap.sample_scenes.anthropometry import Anthropometry
    from drapecap.sample_scenes.motions import walk
    from drapecap.sample_scenes.subject import build_armature, build_subject

    scene.render.fps, scene.render.fps_base = 60, 1.0
    scene.frame_start, scene.frame_end = 1, n
    shape = Anthropometry()
    arm = build_subject(shape, None, scene.collection).armature if body else build_armature(shape, scene.collection)
    keyframe_motion(arm, walk(n, shape), 1)
    for f in tracked if tracked is not None else range(1, n + 1):
        arm[props.CONFIDENCE] = confidence(f)
        arm.keyframe_insert(f'["{props.CONFIDENCE}"]', frame=f)
        if error is not None:
            arm[props.SILHOUETTE_ERROR] = error
            arm.keyframe_insert(f'["{props.SILHOUETTE_ERROR}"]', frame=f)
    return arm
