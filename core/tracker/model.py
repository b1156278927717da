"""The tracked subject: a kinematic chain with a skinned, triangulated body surface."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..kinematics.chain import ChainPose, KinematicChain
from ..cloth.mesh_distance import orient_outward
from ..kinematics.skinning import Skin
from ..silhouette import SilhouetteRenderer


@dataclass
class BodyModel:
    """What the tracker poses and projects.

    Attributes:
        skin: the body's vertices bound to ``skin.chain`` (rest positions, world metres).
        faces: (M, 3) triangles over the skin's vertices (re-wound consistently outwards on construction;
            ``faces_flipped`` counts the triangles that were turned).
        bone_of_joint: chain joint name -> the armature bone it drives (for baking).
    """

    skin: Skin
    faces: np.ndarray
    bone_of_joint: dict[str, str]
    renderer: SilhouetteRenderer = field(init=False, repr=False)

    def __post_init__(self) -> None:
        # rims and back-face culling need outward normals; user meshes are often wound inconsistently
        self.faces, self.faces_flipped = orient_outward(self.skin.rest_vertices, np.asarray(self.faces, dtype=np.int64))
        # masks and rims of the posed body; the edge topology is built once here
        self.renderer = SilhouetteRenderer(self.faces, self.skin.n_vertices, rim_tolerance=0.75, cull_backfaces=True,
                                           name=self.skin.name)

    @property
    def chain(self) -> KinematicChain:
        return self.skin.chain

    def posed(self, x: np.ndarray) -> tuple[ChainPose, np.ndarray]:
        """Forward kinematics of pose ``x`` and the (N, 3) posed vertices, metres."""
        fk = self.chain.forward(x)
        return fk, self.skin.pose_points(fk)

    def rest_centroid(self) -> np.ndarray:
        """(3,) centroid of the rest vertices, metres."""
        return self.skin.rest_vertices.mean(axis=0)
