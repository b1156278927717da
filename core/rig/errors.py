"""The rig package's error type: messages name the armature, mesh, bone or role concerned."""

from __future__ import annotations


class RigError(ValueError):
    """An armature, skinned mesh or bone map cannot be used as a DrapeCap subject."""
