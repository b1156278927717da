"""Kinematic cloth draping with a wind model (paper §3, Figs. 5-9); pure numpy / scipy.

Typical use::

    skirt = skirt_from_measures(waist, hem, length, rings=20, columns=48)   # or skirt_from_mesh
    sampler = SurfaceSampler(V_rest, F)            # once per body mesh topology
    body = CollisionBody.from_sampler(sampler, V_posed)                     # once per pose
    result = drape_skirt(skirt, pelvis_world, body, DrapeParams(), Wind(direction, force_deg))
    bones = hanging_bones(result, body, vertex_bones, waist_bone=pelvis_index)

Frames: see :mod:`.frame` (pelvis frame +Z up, subject faces -Y, column 0 in front).
"""

from .collision import CollisionBody, Collider, SurfaceSampler
from .constraints import free_edge_stretch, reconstrain
from .drape import DrapeState, drape_grid, kinematic_step, lower_until_contact
from .frame import FORWARD_LOCAL, LEFT_LOCAL, UP_LOCAL, WORLD_UP, column_directions
from .grid import SkirtGrid, edge_lengths, grid_faces, skirt_from_measures
from .joints import hanging_bones
from ..mesh import exact_distance
from .params import DrapeParams
from .resample import skirt_from_mesh, tube_axis
from .segments import find_segments, hanging_pivots
from .skirt import DrapeResult, drape_skirt
from .wind import Wind, apply_wind

__all__ = [
    "CollisionBody", "Collider", "SurfaceSampler", "DrapeState", "drape_grid", "kinematic_step",
    "lower_until_contact", "FORWARD_LOCAL", "LEFT_LOCAL", "UP_LOCAL", "WORLD_UP", "column_directions",
    "SkirtGrid", "edge_lengths", "grid_faces", "skirt_from_measures", "hanging_bones", "exact_distance",
    "DrapeParams", "free_edge_stretch", "reconstrain", "skirt_from_mesh", "tube_axis", "find_segments",
    "hanging_pivots", "DrapeResult", "drape_skirt", "Wind", "apply_wind",
]
