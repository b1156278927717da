"""The tracked skirt in Blender: the user's skirt mesh animated by a Mesh Cache modifier reading a .pc2 file.

A point cache scales to long takes (one file, no per-vertex keyframes, Blender streams it) and keeps the
user's own mesh, UVs and materials: every vertex of the skirt mesh follows the draped particle grid
through its fractional grid coordinates (core/cloth/transfer.py), found once in the rest pose. The cache
is written frame by frame, so a cancelled run keeps a valid cache of the frames tracked. The skirt's
other deforming modifiers (Armature, Cloth, ...) would move the cached shape again: they are switched
off, and their names kept in the custom property ``custom_properties.DISABLED_MODIFIERS``.
"""

from __future__ import annotations

from pathlib import Path

import bpy
import numpy as np

from ..core.cloth.frame import transform_points
from ..core.cloth.transfer import GridCoordinates, grid_coordinates, interpolate_grid
from ..core.meshcache import PC2Writer
from ..core.tracker.skirt_model import SkirtModel
from . import custom_properties as props
from .jobs import UserError

MODIFIER_NAME = "DrapeCap Skirt"
_DEFORMERS = {"ARMATURE", "CLOTH", "MESH_CACHE", "SURFACE_DEFORM", "MESH_DEFORM", "LATTICE", "HOOK",
              "SOFT_BODY", "SHRINKWRAP", "CORRECTIVE_SMOOTH", "LAPLACIANDEFORM", "SIMPLE_DEFORM", "WARP", "WAVE"}


def default_cache_path(skirt: bpy.types.Object) -> str:
    """Beside the saved .blend (``//<skirt>.drapecap.pc2``), else in the extension's user folder."""
    name = bpy.path.clean_name(skirt.name) + ".drapecap.pc2"
    if bpy.data.filepath:
        return "//" + name
    folder = bpy.utils.extension_path_user(__package__.split(".")[0] if __package__ else "drapecap",
                                           path="skirt_caches", create=True)
    return str(Path(folder) / name)


class SkirtCache:
    """Writes the draped skirt of each tracked frame into the skirt object's point cache.

    Args:
        skirt: the user's skirt mesh object.
        model: the tracker's skirt model (its grid in the pelvis frame).
        rest_vertices: (K, 3) the skirt mesh's rest-pose world vertices (``read_rest_shape``).
        path: the .pc2 file ("//" relative to the .blend).
        first_frame: the first tracked frame (the cache's start).
    """

    def __init__(self, skirt: bpy.types.Object, model: SkirtModel, rest_vertices: np.ndarray, path: str,
                 first_frame: int) -> None:
        self.skirt = skirt
        rest_grid = transform_points(model.pelvis_rest, model.grid.local)
        self.coords: GridCoordinates = grid_coordinates(rest_grid, rest_vertices)
        self.path = path
        self.first_frame = first_frame
        self.next_frame = first_frame
        self._writer: PC2Writer | None = None

    def open(self) -> None:
        """Create the cache file (replacing an earlier run's) and set the modifier up; UserError if unwritable."""
        abspath = Path(bpy.path.abspath(self.path))
        try:
            self._writer = PC2Writer(abspath, len(self.skirt.data.vertices), start_frame=self.first_frame)
        except ValueError as exc:
            raise UserError(f"skirt '{self.skirt.name}': {exc}") from None
        disabled = []
        for mod in self.skirt.modifiers:
            if mod.name != MODIFIER_NAME and mod.type in _DEFORMERS and (mod.show_viewport or mod.show_render):
                mod.show_viewport = mod.show_render = False
                disabled.append(mod.name)
        if disabled:
            self.skirt[props.DISABLED_MODIFIERS] = ", ".join(sorted(set(disabled) | set(
                filter(None, str(self.skirt.get(props.DISABLED_MODIFIERS, "")).split(", ")))))
        mod = self.skirt.modifiers.get(MODIFIER_NAME) or self.skirt.modifiers.new(MODIFIER_NAME, "MESH_CACHE")
        mod.cache_format = "PC2"
        mod.filepath = self.path
        mod.deform_mode = "OVERWRITE"
        mod.interpolation = "LINEAR"
        mod.time_mode = "FRAME"
        mod.play_mode = "SCENE"
        mod.frame_start = float(self.first_frame)
        mod.frame_scale = 1.0
        mod.forward_axis, mod.up_axis = "POS_Y", "POS_Z"
        mod.flip_axis = (False, False, False)
        self.skirt.modifiers.move(self.skirt.modifiers.find(MODIFIER_NAME), 0)

    def append(self, frame: int, grid_world: np.ndarray) -> None:
        """Write frame ``frame``'s draped (R, C, 3) world grid; frames must come in order without gaps."""
        if self._writer is None:
            self.open()
        if frame != self.next_frame:
            raise UserError(f"skirt cache: frame {frame} after {self.next_frame - 1} (frames must be consecutive)")
        world = interpolate_grid(grid_world, self.coords.ring, self.coords.column)
        if self.skirt.parent_type == "BONE":  # placed by the pose just keyed: evaluate that frame
            bpy.context.scene.frame_set(frame)
        depsgraph = bpy.context.evaluated_depsgraph_get()
        M = np.array(self.skirt.evaluated_get(depsgraph).matrix_world, dtype=np.float64)
        local = world @ np.linalg.inv(M)[:3, :3].T + np.linalg.inv(M)[:3, 3]
        self._writer.append(local)
        self.next_frame += 1

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()
