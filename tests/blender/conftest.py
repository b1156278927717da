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
