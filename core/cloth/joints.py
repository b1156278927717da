"""The cloth's link to the kinematic chain (paper §4): which body joint each particle hangs from."""

from __future__ import annotations

import numpy as np

from .collision import CollisionBody
from .skirt import DrapeResult


def hanging_bones(result: DrapeResult, body: CollisionBody, vertex_bones: np.ndarray,
                  waist_bone: int | None = None) -> np.ndarray:
    """(R, C) bone index each particle hangs from.

    A fixed particle touching the body belongs to the bone of the body vertex nearest its
    contact; the pinned waistband (ring 0) to ``waist_bone`` (the pelvis) when given, else
    also by contact; a free particle to the bone of the fixed point it hangs from
    (``result.pivot``).  Correspondences on the skirt's outline then give equations to
    those joints.

    Args:
        vertex_bones: (N,) bone index of every body vertex (N = ``body.V.shape[0]``).
    """
    vertex_bones = np.asarray(vertex_bones)
    if vertex_bones.shape != (body.V.shape[0],):
        raise ValueError(f"{body.name}: vertex_bones has shape {vertex_bones.shape}, expected "
                         f"({body.V.shape[0]},), one bone index per body vertex")
    if not np.issubdtype(vertex_bones.dtype, np.integer):
        raise ValueError(f"{body.name}: vertex_bones must be integer bone indices")
    R, C = result.fixed.shape
    P = result.positions.reshape(-1, 3)
    contact = vertex_bones[body.nearest_vertex(P)]
    if waist_bone is not None:
        contact.reshape(R, C)[0] = int(waist_bone)
    return contact[result.pivot.reshape(-1)].reshape(R, C)
