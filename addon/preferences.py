"""Extension preferences (keyed by ``__package__`` of the extension root).

*Default Up Axis*: the up axis of Import Cameras when its own is left at Default (adapters/camera_import.py).
*Footage Cache*: the decoded frames each camera's footage keeps while tracking and drawing overlays
(adapters/scene_footage.py). Without the installed extension (the bpy module, tests) both are their defaults.
"""

from __future__ import annotations

import bpy

UP_AXES = ("+Z", "-Z", "+Y", "-Y", "+X", "-X")  # a calibration's axis that points up
DEFAULT_UP_AXIS = "+Z"
DEFAULT_FOOTAGE_CACHE_FRAMES = 8


def _root_package() -> str:
    return __package__.rsplit(".", 1)[0]


class DRAPECAP_AP_preferences(bpy.types.AddonPreferences):
    bl_idname = _root_package()

    default_up_axis: bpy.props.EnumProperty(
        name="Default Up Axis",
        description="The calibration's axis that points up, used by Import Cameras when its own Up Axis is "
                    "left at Default",
        items=[(a, a, "") for a in UP_AXES],
        default=DEFAULT_UP_AXIS,
    )
    footage_cache_frames: bpy.props.IntProperty(
        name="Footage Cache (frames)",
        description="Decoded frames kept per camera while tracking and drawing overlays",
        default=DEFAULT_FOOTAGE_CACHE_FRAMES, min=1, max=256,
    )

    def draw(self, context):
        layout = self.layout
        layout.prop(self, "default_up_axis")
        layout.prop(self, "footage_cache_frames")


def preferences(context=None):
    """The extension's preferences, or None when not installed as an extension (e.g. in tests)."""
    context = context or bpy.context
    addon = context.preferences.addons.get(_root_package())
    return addon.preferences if addon else None


def default_up_axis() -> str:
    """The *Default Up Axis* preference ("+Z" when not installed as an extension)."""
    prefs = preferences()
    return prefs.default_up_axis if prefs is not None else DEFAULT_UP_AXIS


def footage_cache_frames() -> int:
    """The *Footage Cache* preference: decoded frames kept per camera (8 when not installed as an extension)."""
    prefs = preferences()
    return int(prefs.footage_cache_frames) if prefs is not None else DEFAULT_FOOTAGE_CACHE_FRAMES


CLASSES = (DRAPECAP_AP_preferences,)
