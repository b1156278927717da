"""DrapeCap Blender extension: registration only (the code lives in addon/, operators/, adapters/ and core/)."""

from __future__ import annotations

import importlib

# Registered in this order, unregistered in reverse. Each module may export a ``CLASSES`` tuple and may
# define ``register_extra()`` / ``unregister_extra()`` for properties and handlers that hang off Blender types.
_MODULES = (
    "addon.preferences",
    "addon.properties",
    "adapters.scene_cameras",
    "operators.import_cameras",
    "operators.import_footage",
    "operators.track",
    "operators.filter_curves",
    "operators.exports",
    "operators.retarget",
    "operators.report",
    "operators.overlay",
    "addon.cli_command",
    "addon.panels",
)


def _modules():
    return [importlib.import_module(f".{name}", __package__) for name in _MODULES]


def register() -> None:
    import bpy

    for module in _modules():
        for cls in getattr(module, "CLASSES", ()):
            bpy.utils.register_class(cls)
        if hasattr(module, "register_extra"):
            module.register_extra()


def unregister() -> None:
    import bpy

    for module in reversed(_modules()):
        if hasattr(module, "unregister_extra"):
            module.unregister_extra()
        for cls in reversed(getattr(module, "CLASSES", ())):
            bpy.utils.unregister_class(cls)
