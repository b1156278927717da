"""Synthetic ground-truth takes rendered in Blender (issue 3): subject, motions, cloth, cameras, footage.

Quick use (inside Blender's Python or with the ``bpy`` module)::

    from drapecap.sample_scenes import TakeSettings, generate_take, generate_tiny_take
    generate_take("out/walk", TakeSettings(motion="walk", frames=240))   # the full-size take
    generate_tiny_take("out/tiny")                                        # 4 frames, 160x120, seconds
    generate_demo_take()                     # regenerates the committed sample_scenes/demo_take

The pure-numpy parts (anthropometry, meshes, motions, rig, distortion, degrade) import without bpy;
``generate_take`` / ``generate_tiny_take`` / ``TakeSettings`` are loaded lazily from ``generate``.
"""

from __future__ import annotations

from typing import Any

__all__ = ["DEMO_DIR", "TakeSettings", "generate_demo_take", "generate_take", "generate_tiny_take"]


def __getattr__(name: str) -> Any:
    if name in __all__:
        from . import generate

        return getattr(generate, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
