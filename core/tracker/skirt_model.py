"""The skirt inside the tracker (paper §4): draped on each pose, bound to the joints its fixed points hang from.

For a pose, :meth:`SkirtModel.drape` builds the posed body's collision structure (a sparse product and a
tree, from a sampling pattern made once), drapes the skirt grid attached to the pelvis (core/cloth, §3,
optionally with wind), and binds every particle rigidly to the chain joint it hangs from
(``core.cloth.hanging_bones``): in the pose solve the skirt's outline then gives equations to those joints,
and the skirt is re-draped after each pose step.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..cloth.frame import invert_transform, transform_points
from ..cloth import CollisionBody, DrapeParams, DrapeResult, SkirtGrid, SurfaceSampler, Wind, drape_skirt, hanging_bones
from ..kinematics.chain import ChainPose, KinematicChain
from ..kinematics.skinning import Skin


@dataclass
class DrapedSkirt:
    """The skirt draped on one pose.

    Attributes:
        result: the draping (positions (R, C, 3) world metres, fixed points, pivots, timings).
        joints: (R * C,) chain joint index each particle hangs from.
        skin: the particles bound rigidly to those joints in the draped pose (for the solver's Jacobian).
        wind: the wind it was draped with (None: no wind).
    """

    result: DrapeResult
    joints: np.ndarray
    skin: Skin
    wind: Wind | None

    @property
    def points(self) -> np.ndarray:
        """(R * C, 3) world particle positions, metres."""
        return self.result.positions.reshape(-1, 3)


@dataclass
class SkirtModel:
    """A skirt grid attached to the chain's root (the pelvis).

    Attributes:
        chain: the body's kinematic chain.
        grid: the particle grid in the pelvis frame (core/cloth; ring 0 = waistband).
        pelvis_rest: (4, 4) the pelvis frame in the rest pose (world): columns left, back, up and the
            waist centre; ``G_root @ pelvis_rest`` places the grid for a pose.
        sampler: the body mesh's collision sampling pattern (built once from the rest mesh).
        vertex_joints: (N,) the chain joint with the largest skin weight of every body vertex.
        root_joint: chain index of the root joint (the waistband hangs from it).

    How it drapes (core.cloth.DrapeParams) is a tracker setting (``TrackerSettings.cloth``), given to every
    :meth:`drape`.
    """

    chain: KinematicChain
    grid: SkirtGrid
    pelvis_rest: np.ndarray
    sampler: SurfaceSampler
    vertex_joints: np.ndarray
    root_joint: int = 0
    _body: tuple[np.ndarray, CollisionBody] | None = field(default=None, repr=False, compare=False)

    @classmethod
    def build(cls, body_skin: Skin, body_faces: np.ndarray, grid: SkirtGrid, pelvis_rest: np.ndarray,
              spacing: float = 0.02) -> "SkirtModel":
        """The skirt ``grid`` hanging from ``body_skin``'s root, colliding with its (M, 3) triangles.

        Args:
            spacing: collision sampling step on the body surface, metres.
        """
        sampler = SurfaceSampler(body_skin.rest_vertices, np.asarray(body_faces), spacing, name=body_skin.name)
        dominant = body_skin.influence_joints[np.arange(body_skin.n_vertices),
                                              np.argmax(body_skin.influence_weights, axis=1)]
        root = next(i for i, j in enumerate(body_skin.chain.joints) if j.parent is None)
        return cls(chain=body_skin.chain, grid=grid, pelvis_rest=np.asarray(pelvis_rest, float), sampler=sampler,
                   vertex_joints=dominant.astype(np.int64), root_joint=root)

    @property
    def n_particles(self) -> int:
        r, c = self.grid.shape
        return r * c

    def covers(self, points: np.ndarray, rings: np.ndarray | None = None, margin: float = 0.01) -> np.ndarray:
        """(N,) bool: rest-pose (N, 3) world ``points`` (metres) inside the skirt's tube, between the
        waistband's lowest and the hem's highest particle, within ``margin`` of the ring's widest radius
        (interpolated between rings) about its centre. ``rings``: (R, C, 3) pelvis-frame particles of the tube
        (default: the rest grid; a skirt from measures may lie inside the body until draped)."""
        local = transform_points(invert_transform(self.pelvis_rest), np.asarray(points, float))
        rings = self.grid.local if rings is None else np.asarray(rings, float)
        z = rings[..., 2].mean(axis=1)
        centre = rings[..., :2].mean(axis=1)
        radius = np.linalg.norm(rings[..., :2] - centre[:, None], axis=-1).max(axis=1)
        order = np.argsort(z)
        h = local[:, 2]
        cx, cy, r = (np.interp(h, z[order], v[order]) for v in (centre[:, 0], centre[:, 1], radius))
        inside = np.hypot(local[:, 0] - cx, local[:, 1] - cy) <= r + margin
        return inside & (h < rings[0, :, 2].min()) & (h > rings[-1, :, 2].max())

    def pelvis_world(self, fk: ChainPose) -> np.ndarray:
        """(4, 4) the pelvis frame posed by ``fk``."""
        return fk.joint_transforms[self.root_joint] @ self.pelvis_rest

    def collision_body(self, body_vertices: np.ndarray) -> CollisionBody:
        """The collision structure of the body posed at (N, 3) ``body_vertices``, metres; the last one is kept,
        so the wind trials of a pose (the same body, other winds) build it once."""
        if self._body is not None and np.array_equal(self._body[0], body_vertices):
            return self._body[1]
        body = CollisionBody.from_sampler(self.sampler, body_vertices)
        self._body = (np.array(body_vertices, dtype=np.float64), body)
        return body

    def drape(self, fk: ChainPose, body_vertices: np.ndarray, params: DrapeParams, wind: Wind | None = None,
              start: np.ndarray | None = None) -> DrapedSkirt:
        """Drape on the body posed at (N, 3) ``body_vertices`` (metres) for the chain pose ``fk``.

        Args:
            params: how to drape (``TrackerSettings.cloth``).
            start: (R, C, 3) pelvis-frame warm start (``DrapeResult.draped_local`` of a nearby pose).
        """
        body = self.collision_body(body_vertices)
        result = drape_skirt(self.grid, self.pelvis_world(fk), body, params, wind, start)
        joints = hanging_bones(result, body, self.vertex_joints, waist_bone=self.root_joint).reshape(-1)
        skin = Skin.from_posed_points(self.chain, fk, result.positions.reshape(-1, 3), joints, name=self.grid.name)
        return DrapedSkirt(result=result, joints=joints, skin=skin, wind=wind)


@dataclass
class ClothState:
    """What the skirt carries from one draping to the next.

    Attributes:
        wind: the current wind estimate (None: no wind).
        start: (R, C, 3) pelvis-frame warm start of the next draping (None: drape from the rest shape).
    """

    wind: Wind | None = None
    start: np.ndarray | None = None

    @classmethod
    def after(cls, draped: DrapedSkirt | None) -> "ClothState | None":
        """The state to continue from a draping (None without a skirt)."""
        if draped is None:
            return None
        return cls(wind=draped.wind, start=draped.result.draped_local)


def pelvis_rest_frame(up: np.ndarray, forward: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """(4, 4) the cloth's pelvis frame in the rest pose: x = the subject's left (``up x forward``), y = its
    back (``-forward``), z = up (core/cloth's convention: the subject faces -Y), at ``origin`` (3,) metres."""
    up = np.asarray(up, float) / np.linalg.norm(up)
    fwd = np.asarray(forward, float) - (np.asarray(forward, float) @ up) * up
    fwd /= np.linalg.norm(fwd)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([np.cross(up, fwd), -fwd, up])
    T[:3, 3] = origin
    return T


def skirt_model_from_mesh(body_skin: Skin, body_faces: np.ndarray, skirt_vertices: np.ndarray,
                          skirt_faces: np.ndarray, up: np.ndarray, forward: np.ndarray, origin: np.ndarray,
                          rings: int = 20, columns: int = 48, name: str = "skirt") -> SkirtModel:
    """The skirt model from the user's tube-shaped skirt mesh in the rest pose ((K, 3) world metres, (L, 3)
    triangles), resampled to ``rings`` x ``columns`` particles, hanging from the body's root.

    Args:
        up, forward: (3,) the subject's rest up and facing directions; origin: (3,) the pelvis, metres.
    """
    from ..cloth import skirt_from_mesh

    T = pelvis_rest_frame(up, forward, origin)
    grid = skirt_from_mesh(np.asarray(skirt_vertices, float), np.asarray(skirt_faces), rings, columns,
                           pelvis_world=T, name=name)
    return SkirtModel.build(body_skin, body_faces, grid, T)
