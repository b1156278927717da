"""Initial pose of the first frame: place the rest pose where the silhouettes meet, try headings.

The paper starts from a known pose; a user's take has none, so the first frame's root is found from
the foreground masks: the rays through each camera's mask centroid are intersected in the least-squares
sense (the body's centroid), the rest-pose model is moved there, and a ring of headings about the
vertical is handed to the tracker, which keeps the one with the smallest silhouette error.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ..camera import Camera, intersect_rays
from ..kinematics.chain import KinematicChain
from ..kinematics.twist import exp_so3, log_se3


def mask_centroid(mask: np.ndarray) -> np.ndarray | None:
    """(2,) pixel centroid (u, v) of a boolean (H, W) mask, None when empty."""
    v, u = np.nonzero(mask)
    if u.size == 0:
        return None
    return np.array([u.mean(), v.mean()])


def silhouette_centre(cameras: Sequence[Camera], masks: Sequence[np.ndarray]) -> np.ndarray:
    """(3,) world point whose projections best match the masks' centroids, metres."""
    origins, dirs = [], []
    for cam, mask in zip(cameras, masks):
        c = mask_centroid(mask)
        if c is None:
            continue
        o, d = cam.pixel_rays(c[None])
        if not np.all(np.isfinite(d)):
            continue
        origins.append(o)
        dirs.append(d[0])
    if len(origins) < 2:
        raise ValueError(f"the subject is visible in {len(origins)} camera(s); at least two are needed to place it")
    return intersect_rays(np.array(origins), np.array(dirs))


def heading_candidates(chain: KinematicChain, rest_centre: np.ndarray, target_centre: np.ndarray,
                       headings_deg: Sequence[float], up: np.ndarray = np.array([0.0, 0.0, 1.0])) -> list[np.ndarray]:
    """Pose vectors of the rest pose turned by each heading about ``up`` and moved so that
    ``rest_centre`` (the rest model's centroid, (3,) m) lands on ``target_centre`` ((3,) m)."""
    out = []
    for h in headings_deg:
        R = exp_so3(np.deg2rad(h) * np.asarray(up, float))
        M = np.eye(4)
        M[:3, :3] = R
        M[:3, 3] = np.asarray(target_centre, float) - R @ np.asarray(rest_centre, float)
        x = chain.rest_pose()
        x[:6] = log_se3(M)
        out.append(x)
    return out
