"""addon/preferences.py: the Default Up Axis is Import Cameras' default, the Footage Cache the readers' cache size."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import drapecap.addon.preferences as preferences  # noqa: E402
from drapecap.core.calibration import load_calibration  # noqa: E402


def set_preferences(monkeypatch, **values) -> None:
    """Stand-in for the installed extension's preferences (tests run with the extension's classes only)."""
    prefs = SimpleNamespace(default_up_axis=preferences.DEFAULT_UP_AXIS,
                            footage_cache_frames=preferences.DEFAULT_FOOTAGE_CACHE_FRAMES)
    for key, value in values.items():
        setattr(prefs, key, value)
    monkeypatch.setattr(preferences, "preferences", lambda context=None: prefs)


class TestDefaultUpAxis:
    def test_defaults_without_the_installed_extension(self, registered):
        assert preferences.preferences() is None
        assert preferences.default_up_axis() == "+Z" and preferences.footage_cache_frames() == 8

    def test_import_cameras_left_at_default_uses_it(self, scene, shared_data, monkeypatch):
        path = shared_data / "calibration" / "pose2sim_Calib_scene.toml"
        set_preferences(monkeypatch, default_up_axis="-Y")
        assert bpy.ops.drapecap.import_cameras(filepath=str(path)) == {"FINISHED"}
        rig = load_calibration(path, up="-Y")
        obj = bpy.data.objects[rig.cameras[0].name]
        np.testing.assert_allclose(np.array(obj.matrix_world.translation), rig.cameras[0].center, atol=1e-5)

    def test_the_operators_own_axis_wins(self, scene, shared_data, monkeypatch):
        path = shared_data / "calibration" / "pose2sim_Calib_scene.toml"
        set_preferences(monkeypatch, default_up_axis="-Y")
        assert bpy.ops.drapecap.import_cameras(filepath=str(path), up_axis="+Z") == {"FINISHED"}
        rig = load_calibration(path, up="+Z")
        obj = bpy.data.objects[rig.cameras[0].name]
        np.testing.assert_allclose(np.array(obj.matrix_world.translation), rig.cameras[0].center, atol=1e-5)


class TestFootageCache:
    def test_read_from_the_preferences(self, registered, monkeypatch):
        set_preferences(monkeypatch, footage_cache_frames=32)
        assert preferences.footage_cache_frames() == 32
