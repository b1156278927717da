"""Extension preferences (keyed by ``__package__`` of the extension root)."""

from __future__ import annotations

import bpy


def _root_package() -> str:
    return __package__.rsplit(".", 1)[0]


class DRAPECAP_AP_preferences(bpy.types.AddonPreferences):
    bl_idname = _root_package()

    default_up_axis: bpy.props.EnumProperty(
        name="Default Up Axis",
        description="World up axis assumed for imported calibrations",
        items=[("+Z", "+Z", ""), ("-Z", "-Z", ""), ("+Y", "+Y", ""), ("-Y", "-Y", ""), ("+X", "+X", ""), ("-X", "-X", "")],
        default="+Z",
    )
    footage_cache_frames: bpy.props.IntProperty(
        name="Footage Cache (frames)", description="Decoded frames kept per camera while tracking",
        default=8, min=1, max=256,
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


CLASSES = (DRAPECAP_AP_preferences,)
