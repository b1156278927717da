"""Kinematic tree from plain data and its forward kinematics (paper eq. 8).

Model
-----
Every joint has a rest-pose world position and a list of rotational degrees of freedom (DoFs),
each a unit axis in *world* coordinates of the rest pose through the joint position, i.e. the
twist ``xi_d = rotation_twist(axis_d, position)``.  The root joint (pelvis) carries no
rotational DoFs of its own: it has the free rigid motion ``M_root = exp(hat(xi_root))`` of the
paper (6 parameters).

The world transform of joint ``j`` (mapping rest-pose world points of the segment driven by
``j`` to posed world points) is the product of exponentials, root first::

    G_j = M_root @ exp(theta_1 xi_1) @ ... @ exp(theta_k xi_k)

with DoFs 1..k those of the ancestors of ``j`` from the root down and then ``j``'s own, in
the order given.  This equals the paper's eq. 8 ordering
``exp(theta_k xi'_k) ... exp(theta_1 xi'_1) exp(theta xi) X`` when the ``xi'_d`` are the DoF axes
in their *current* posed position (moved by everything before them in the chain), which is
what :class:`ChainPose` reports as ``axis_dirs`` / ``axis_points``.

Pose vector
-----------
A pose is a flat ``(6 + D,)`` vector (see :class:`PoseVector`): the root twist ``(omega, v)``
with ``M_root = exp_se3(x[:6])``, then the D joint angles in radians in chain order.  Pose
increments (solver steps, sampling spreads) use a different, local parametrisation of the
root: ``delta[:3]`` rotates the body about the *current* root joint position (rotation vector,
radians, world axes) and ``delta[3:6]`` translates the root joint (metres); see
:meth:`KinematicChain.retract` and :meth:`KinematicChain.local`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike

from .twist import exp_se3, exp_so3, log_se3, log_so3, rotation_twist

ROOT_PARAMETERS = ("wx", "wy", "wz", "vx", "vy", "vz")


class KinematicsError(ValueError):
    """Raised for an invalid kinematic chain, pose vector or skin."""


@dataclass(frozen=True, eq=False)
class Joint:
    """One joint of the tree.

    Attributes:
        name: unique joint name (e.g. the bone it moves, ``thigh.L``).
        parent: parent joint name, ``None`` for the root.
        position: (3,) rest-pose world position, metres.
        axes: (k, 3) world-space unit rotation axes of its k DoFs in the rest pose (k = 0 for the root).
        limits: (k, 2) lower / upper angle per DoF, radians (default: unlimited).
    """

    name: str
    parent: str | None
    position: np.ndarray
    axes: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    limits: np.ndarray | None = None

    def __post_init__(self) -> None:
        where = f"joint '{self.name}'"
        pos = np.asarray(self.position, dtype=np.float64)
        if pos.shape != (3,) or not np.all(np.isfinite(pos)):
            raise KinematicsError(f"{where}: position must be 3 finite numbers, got {self.position!r}")
        if np.size(self.axes) % 3:
            raise KinematicsError(f"{where}: axes must be (k, 3), got shape {np.shape(self.axes)}")
        axes = np.asarray(self.axes, dtype=np.float64).reshape(-1, 3)
        norms = np.linalg.norm(axes, axis=1)
        if not np.all(np.isfinite(axes)) or np.any(np.abs(norms - 1) > 1e-6):
            raise KinematicsError(f"{where}: axes must be finite unit vectors, got norms {norms}")
        axes = axes / norms[:, None] if len(axes) else axes
        if self.limits is None:
            limits = np.tile([-np.inf, np.inf], (len(axes), 1))
        else:
            limits = np.asarray(self.limits, dtype=np.float64).reshape(-1, 2)
            if limits.shape != (len(axes), 2):
                raise KinematicsError(f"{where}: limits must be ({len(axes)}, 2), got shape {np.shape(self.limits)}")
            if np.any(np.isnan(limits)) or np.any(limits[:, 0] > limits[:, 1]):
                raise KinematicsError(f"{where}: limits need lower <= upper, got {limits.tolist()}")
        object.__setattr__(self, "position", pos)
        object.__setattr__(self, "axes", axes)
        object.__setattr__(self, "limits", limits)


class PoseVector:
    """Layout of the flat pose vector: 6 root parameters, then the DoFs in chain order.

    Names are ``"<root>:wx" .. "<root>:vz"`` for the root twist and ``"<joint>:<i>"`` for the
    i-th DoF of a joint (``"thigh.L:0"``).
    """

    def __init__(self, root_name: str, dof_names: Sequence[str]) -> None:
        self.names: list[str] = [f"{root_name}:{p}" for p in ROOT_PARAMETERS] + list(dof_names)
        self._index = {n: i for i, n in enumerate(self.names)}
        self.size: int = len(self.names)
        self.n_dofs: int = len(dof_names)

    root = slice(0, 6)
    angles = slice(6, None)

    def index(self, name: str) -> int:
        """Position of a named parameter in the vector."""
        try:
            return self._index[name]
        except KeyError:
            raise KinematicsError(f"pose vector has no parameter '{name}'") from None

    def check(self, x: ArrayLike, what: str = "pose") -> np.ndarray:
        """(P,) float copy of ``x``; raises naming ``what`` if its length or values are wrong."""
        x = np.array(x, dtype=np.float64).reshape(-1)
        if x.size != self.size:
            raise KinematicsError(f"{what}: expected {self.size} values ({self.names[:2]}...), got {x.size}")
        if not np.all(np.isfinite(x)):
            bad = [self.names[i] for i in np.flatnonzero(~np.isfinite(x))]
            raise KinematicsError(f"{what}: non-finite values for {bad}")
        return x

    def join(self, root: ArrayLike, angles: ArrayLike) -> np.ndarray:
        """Root (4, 4) motion or (6,) twist plus (D,) angles -> (P,) pose vector."""
        root = np.asarray(root, dtype=np.float64)
        xi = log_se3(root) if root.shape == (4, 4) else root.reshape(-1)
        return self.check(np.concatenate([xi, np.asarray(angles, dtype=np.float64).reshape(-1)]))


@dataclass
class ChainPose:
    """Forward kinematics of one pose.

    Attributes:
        x: (P,) the pose vector.
        root: (4, 4) root rigid motion ``M_root``.
        joint_transforms: (J, 4, 4) world transforms ``G_j`` (rest world -> posed world).
        joint_positions: (J, 3) posed joint positions, metres.
        axis_dirs: (D, 3) current world unit direction of every DoF axis.
        axis_points: (D, 3) a current world point on every DoF axis (its joint), metres.
        pivot: (3,) current root joint position, the centre of root rotation increments.
    """

    x: np.ndarray
    root: np.ndarray
    joint_transforms: np.ndarray
    joint_positions: np.ndarray
    axis_dirs: np.ndarray
    axis_points: np.ndarray
    pivot: np.ndarray


class KinematicChain:
    """A kinematic tree of :class:`Joint` s (any order; parents are resolved by name)."""

    def __init__(self, joints: Sequence[Joint]) -> None:
        joints = list(joints)
        if not joints:
            raise KinematicsError("kinematic chain: no joints")
        by_name: dict[str, Joint] = {}
        for j in joints:
            if j.name in by_name:
                raise KinematicsError(f"kinematic chain: joint name '{j.name}' appears twice")
            by_name[j.name] = j
        roots = [j.name for j in joints if j.parent is None]
        if len(roots) != 1:
            raise KinematicsError(f"kinematic chain: need exactly one root joint (parent None), got {roots}")
        for j in joints:
            if j.parent is not None and j.parent not in by_name:
                raise KinematicsError(f"joint '{j.name}': parent '{j.parent}' is not a joint of the chain")
        root = by_name[roots[0]]
        if len(root.axes):
            raise KinematicsError(f"joint '{root.name}': the root has the free 6-DoF motion and no rotation axes")
        # depth-first order from the root, children in the given order
        children: dict[str, list[str]] = {n: [] for n in by_name}
        for j in joints:
            if j.parent is not None:
                children[j.parent].append(j.name)
        order: list[str] = []
        stack = [root.name]
        while stack:
            n = stack.pop()
            order.append(n)
            stack.extend(reversed(children[n]))
        if len(order) != len(joints):
            cyclic = sorted(set(by_name) - set(order))
            raise KinematicsError(f"kinematic chain: joints {cyclic} are not connected to the root (cycle?)")

        self.joints: list[Joint] = [by_name[n] for n in order]
        self.names: list[str] = order
        self._jindex = {n: i for i, n in enumerate(order)}
        self.parent_index = np.array([-1 if j.parent is None else self._jindex[j.parent] for j in self.joints])
        self.rest_positions = np.array([j.position for j in self.joints])  # (J, 3)
        dof_joint, dof_names, axes, points, limits = [], [], [], [], []
        for ji, j in enumerate(self.joints):
            for k in range(len(j.axes)):
                dof_joint.append(ji)
                dof_names.append(f"{j.name}:{k}")
                axes.append(j.axes[k])
                points.append(j.position)
                limits.append(j.limits[k])
        self.dof_joint = np.array(dof_joint, dtype=int)  # (D,) joint index of every DoF
        self.dof_axes = np.array(axes).reshape(-1, 3)  # (D, 3) rest world axes
        self.dof_points = np.array(points).reshape(-1, 3)  # (D, 3)
        self.limits = np.array(limits).reshape(-1, 2)  # (D, 2) radians
        self.rest_twists = rotation_twist(self.dof_axes, self.dof_points)  # (D, 6)
        self.layout = PoseVector(root.name, dof_names)
        # affects[j, d]: DoF d moves joint j's segment (d belongs to j or one of its ancestors)
        self.affects = np.zeros((len(self.joints), len(dof_joint)), dtype=bool)
        for ji in range(len(self.joints)):
            a = ji
            while a >= 0:
                self.affects[ji, self.dof_joint == a] = True
                a = self.parent_index[a]

    # ---- lookup -------------------------------------------------------------------------
    @property
    def n_joints(self) -> int:
        return len(self.joints)

    @property
    def n_dofs(self) -> int:
        return self.layout.n_dofs

    def joint_index(self, name: str) -> int:
        """Index of a joint in chain order."""
        try:
            return self._jindex[name]
        except KeyError:
            raise KinematicsError(f"kinematic chain has no joint '{name}' (joints: {self.names})") from None

    def rest_pose(self) -> np.ndarray:
        """(P,) the rest pose: identity root, zero angles."""
        return np.zeros(self.layout.size)

    # ---- forward kinematics -------------------------------------------------------------
    def forward(self, x: ArrayLike) -> ChainPose:
        """Forward kinematics of a (P,) pose vector (root twist, then angles in radians)."""
        x = self.layout.check(x)
        return self._forward(x, exp_se3(x[:6]))

    def forward_parts(self, root: ArrayLike, angles: ArrayLike) -> ChainPose:
        """Forward kinematics from a root (4, 4) motion or (6,) twist and (D,) angles, radians."""
        root = np.asarray(root, dtype=np.float64)
        if root.shape == (4, 4):
            if not np.allclose(root[3], [0, 0, 0, 1]) or not np.allclose(root[:3, :3] @ root[:3, :3].T, np.eye(3), atol=1e-9):
                raise KinematicsError("forward_parts: root is not a rigid motion (4x4 with rotation block)")
            return self._forward(self.layout.join(root, angles), root.copy())
        return self.forward(self.layout.join(root, angles))

    def _forward(self, x: np.ndarray, M_root: np.ndarray) -> ChainPose:
        D = self.n_dofs
        E = exp_se3(x[6:, None] * self.rest_twists)  # (D, 4, 4)
        G = np.zeros((self.n_joints, 4, 4))
        dirs = np.zeros((D, 3))
        pts = np.zeros((D, 3))
        d = 0
        for ji, j in enumerate(self.joints):
            T = M_root if self.parent_index[ji] < 0 else G[self.parent_index[ji]]
            for _ in range(len(j.axes)):  # DoFs of a joint are contiguous in chain order
                dirs[d] = T[:3, :3] @ self.dof_axes[d]
                pts[d] = T[:3, :3] @ self.dof_points[d] + T[:3, 3]
                T = T @ E[d]
                d += 1
            G[ji] = T
        pos = np.einsum("jab,jb->ja", G[:, :3, :3], self.rest_positions) + G[:, :3, 3]
        return ChainPose(x=x, root=M_root, joint_transforms=G, joint_positions=pos,
                         axis_dirs=dirs, axis_points=pts, pivot=pos[0].copy())

    # ---- pose increments ----------------------------------------------------------------
    def retract(self, x: ArrayLike, delta: ArrayLike) -> np.ndarray:
        """Apply a (P,) increment to a (P,) pose.

        ``delta[:3]``: rotation vector (rad, world axes) about the current root joint position;
        ``delta[3:6]``: translation of the root joint (m); ``delta[6:]`` is added to the angles.
        The root update goes through the exponential map; the result holds the root as a twist.
        """
        x = self.layout.check(x)
        delta = self.layout.check(delta, "pose increment")
        M = exp_se3(x[:6])
        p = M[:3, :3] @ self.rest_positions[0] + M[:3, 3]
        R_d = exp_so3(delta[:3])
        M_new = np.eye(4)
        M_new[:3, :3] = R_d @ M[:3, :3]
        M_new[:3, 3] = R_d @ (M[:3, 3] - p) + p + delta[3:6]
        out = x.copy()
        out[:6] = log_se3(M_new)
        out[6:] += delta[6:]
        return out

    def local(self, x_ref: ArrayLike, x: ArrayLike) -> np.ndarray:
        """The (P,) increment ``delta`` with ``retract(x_ref, delta) == x`` (root rotation angle < pi)."""
        x_ref = self.layout.check(x_ref, "reference pose")
        x = self.layout.check(x)
        M_ref, M = exp_se3(x_ref[:6]), exp_se3(x[:6])
        p0 = self.rest_positions[0]
        out = x - x_ref
        out[:3] = log_so3(M[:3, :3] @ M_ref[:3, :3].T)
        out[3:6] = (M[:3, :3] @ p0 + M[:3, 3]) - (M_ref[:3, :3] @ p0 + M_ref[:3, 3])
        return out

    def clamp(self, x: ArrayLike) -> np.ndarray:
        """(P,) copy of a pose with every joint angle clipped to its limits."""
        x = self.layout.check(x)
        x[6:] = np.clip(x[6:], self.limits[:, 0], self.limits[:, 1])
        return x
