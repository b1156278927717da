"""BVH motion capture: parsing, forward kinematics and retargeting onto the subject's legs. Pure numpy."""

from .parse import Bvh, BvhError, read_bvh
from .retarget import JOINT_CANDIDATES, LegMap, find_legs, retarget_legs

__all__ = ["JOINT_CANDIDATES", "Bvh", "BvhError", "LegMap", "find_legs", "read_bvh", "retarget_legs"]
