"""Mesh vertices attached to a kinematic chain: linear blend skinning and its pose Jacobian.

A posed vertex is ``X = sum_j w_j G_j X0`` (rest position X0, joint transforms G_j from
:meth:`KinematicChain.forward`, weights summing to one).  The paper's model (§2.4) is the
special case of one joint index per vertex.

Jacobian w.r.t. the pose increment of :meth:`KinematicChain.retract` (columns in pose-vector
order): for a DoF d with current axis line (omega', q') the column is
``sum_{j moved by d} w_j omega' x (G_j X0 - q')``; the root rotation columns are
``e_k x (X - p)`` about the current root joint p, the root translation columns the identity.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .chain import ChainPose, KinematicChain, KinematicsError
from .twist import hat_so3


class Skin:
    """Rest vertices bound to joints of a chain with blend weights.

    Args:
        chain: the kinematic chain.
        rest_vertices: (N, 3) rest-pose world positions, metres.
        weights: (N, J) non-negative weights per joint in chain order (dense or scipy.sparse),
            or (N,) integer joint indices (one joint per vertex, as in the paper).  Rows are
            normalised to sum to one.
        name: used in error messages (e.g. the mesh's name).
    """

    def __init__(self, chain: KinematicChain, rest_vertices: ArrayLike, weights: ArrayLike, name: str = "skin") -> None:
        V = np.asarray(rest_vertices, dtype=np.float64)
        if V.ndim != 2 or V.shape[1] != 3 or not np.all(np.isfinite(V)):
            raise KinematicsError(f"{name}: rest vertices must be finite (N, 3), got shape {V.shape}")
        N, J = len(V), chain.n_joints
        if hasattr(weights, "toarray"):  # scipy.sparse
            weights = weights.toarray()
        W = np.asarray(weights)
        if W.ndim == 1:
            if W.shape != (N,) or not np.issubdtype(W.dtype, np.integer):
                raise KinematicsError(f"{name}: joint indices must be (N,) = ({N},) integers, got {W.shape} {W.dtype}")
            if N and (W.min() < 0 or W.max() >= J):
                raise KinematicsError(f"{name}: joint index out of range 0..{J - 1} (min {W.min()}, max {W.max()})")
            idx, w = W.reshape(N, 1).astype(int), np.ones((N, 1))
        else:
            W = W.astype(np.float64)
            if W.shape != (N, J):
                raise KinematicsError(f"{name}: weights must be (N, J) = ({N}, {J}), got {W.shape}")
            if not np.all(np.isfinite(W)) or np.any(W < 0):
                raise KinematicsError(f"{name}: weights must be finite and non-negative")
            sums = W.sum(axis=1)
            if np.any(sums <= 0):
                raise KinematicsError(f"{name}: vertices {np.flatnonzero(sums <= 0)[:10].tolist()} have no weight")
            K = max(1, int((W > 0).sum(axis=1).max()))
            idx = np.argsort(-W, axis=1, kind="stable")[:, :K]
            w = np.take_along_axis(W, idx, axis=1) / sums[:, None]
        self.chain = chain
        self.name = name
        self.rest_vertices = V
        self.influence_joints = idx  # (N, K) joint indices
        self.influence_weights = w  # (N, K), rows sum to one, zero padding

    @property
    def n_vertices(self) -> int:
        return len(self.rest_vertices)

    @classmethod
    def from_posed_points(cls, chain: KinematicChain, fk: ChainPose, points: ArrayLike, weights: ArrayLike,
                          name: str = "posed points") -> "Skin":
        """Bind points given in the *posed* world (e.g. draped skirt particles, §4) to joints.

        The rest positions are ``inv(sum_j w_j G_j) X``, so posing the returned skin with ``fk``
        gives the points back and other poses move them rigidly with their joints.

        Args:
            fk: the pose the points were observed in.
            points: (N, 3) posed world positions, metres.
            weights: as for :class:`Skin` ((N,) joint indices or (N, J) weights).
        """
        X = np.asarray(points, dtype=np.float64)
        skin = cls(chain, np.zeros_like(X) if X.ndim == 2 else X, weights, name=name)
        G = np.einsum("nk,nkab->nab", skin.influence_weights, fk.joint_transforms[skin.influence_joints])
        skin.rest_vertices = np.linalg.solve(G[:, :3, :3], (X - G[:, :3, 3])[..., None])[..., 0]
        return skin

    @staticmethod
    def concatenate(skins: "list[Skin]", name: str = "skin") -> "Skin":
        """One skin of several on the same chain; vertex indices follow in order (offsets = sizes)."""
        if not skins:
            raise KinematicsError(f"{name}: nothing to concatenate")
        chain = skins[0].chain
        for s in skins[1:]:
            if s.chain is not chain:
                raise KinematicsError(f"{name}: skin '{s.name}' is bound to a different chain")
        K = max(s.influence_joints.shape[1] for s in skins)

        def pad(a: np.ndarray) -> np.ndarray:
            return np.pad(a, ((0, 0), (0, K - a.shape[1])))

        out = object.__new__(Skin)
        out.chain, out.name = chain, name
        out.rest_vertices = np.concatenate([s.rest_vertices for s in skins])
        out.influence_joints = np.concatenate([pad(s.influence_joints) for s in skins])
        out.influence_weights = np.concatenate([pad(s.influence_weights) for s in skins])
        return out

    def subset(self, indices: ArrayLike) -> "Skin":
        """A skin of only the given vertices (same chain and weights)."""
        indices = self._indices(indices)
        out = object.__new__(Skin)
        out.chain, out.name = self.chain, self.name
        out.rest_vertices = self.rest_vertices[indices]
        out.influence_joints = self.influence_joints[indices]
        out.influence_weights = self.influence_weights[indices]
        return out

    def _indices(self, indices: ArrayLike | None) -> np.ndarray:
        if indices is None:
            return np.arange(self.n_vertices)
        indices = np.asarray(indices).reshape(-1)
        if indices.size and (not np.issubdtype(indices.dtype, np.integer) or indices.min() < 0
                             or indices.max() >= self.n_vertices):
            raise KinematicsError(f"{self.name}: vertex indices must be integers in 0..{self.n_vertices - 1}")
        return indices.astype(int)

    def _influences(self, indices: ArrayLike | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M, K) joints, (M, K) weights and (M, 3) rest positions of the given vertices (all by default)."""
        if indices is None:
            return self.influence_joints, self.influence_weights, self.rest_vertices
        idx = self._indices(indices)
        return self.influence_joints[idx], self.influence_weights[idx], self.rest_vertices[idx]

    def _per_influence(self, fk: ChainPose, indices: ArrayLike | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M, K, 3) per-joint transformed points, (M, K) joints, (M, K) weights."""
        jn, w, X0 = self._influences(indices)
        G = fk.joint_transforms[jn]  # (M, K, 4, 4)
        Xk = (G[..., :3, :3] @ X0[:, None, :, None])[..., 0] + G[..., :3, 3]
        return Xk, jn, w

    def pose_points(self, fk: ChainPose, indices: ArrayLike | None = None) -> np.ndarray:
        """(M, 3) posed world positions (metres) of the given vertices (all by default).

        Linear blend skinning by blended transforms, ``(sum_k w_k G_k) X0``: the same points as blending the
        per-joint transformed points (:meth:`jacobian`) to rounding, in about half the time."""
        jn, w, X0 = self._influences(indices)
        B = np.einsum("mk,mkij->mij", w, fk.joint_transforms[:, :3, :][jn])  # (M, 3, 4) blended transforms
        return np.einsum("mij,mj->mi", B[:, :, :3], X0) + B[:, :, 3]

    def jacobian(self, fk: ChainPose, indices: ArrayLike | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Posed points and their Jacobian w.r.t. the pose increment.

        Returns:
            X (M, 3) posed points, metres; Jac (M, 3, P) with ``dX = Jac @ delta`` for a (P,)
            increment in :meth:`KinematicChain.retract`'s parametrisation (rad, m).
        """
        Xk, jn, w = self._per_influence(fk, indices)
        X = np.einsum("mk,mka->ma", w, Xk)
        M, P = len(X), self.chain.layout.size
        Jac = np.zeros((M, 3, P))
        Jac[:, :, 0:3] = -hat_so3(X - fk.pivot)  # e_k x (X - p)
        Jac[:, :, 3:6] = np.eye(3)
        if self.chain.n_dofs:
            aw = self.chain.affects[jn] * w[..., None]  # (M, K, D)
            S = aw.sum(axis=1)  # (M, D)
            Y = np.swapaxes(aw, 1, 2) @ Xk  # (M, D, 3)
            cols = np.cross(fk.axis_dirs[None], Y - S[..., None] * fk.axis_points[None])  # (M, D, 3)
            Jac[:, :, 6:] = np.swapaxes(cols, 1, 2)
        return X, Jac
