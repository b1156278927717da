"""The matched targets as Plücker lines: (model point, line through the target pixel) pairs, the pose solver's
input (paper §2.1, eq. 6); pixels become lines only here, through ``Camera.pixel_plucker``."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike

from ..camera import Camera


class CorrespondenceError(ValueError):
    """Raised for inconsistent correspondence arrays."""


@dataclass
class LineCorrespondences:
    """Model points paired with 3D lines; a point X lies on its line iff ``X x n - m = 0``.

    Attributes:
        indices: (M,) int indices of the model points (vertices of the skin).
        n: (M, 3) unit line directions (world).
        m: (M, 3) line moments ``m = o x n``, metres.
        weights: (M,) non-negative robust weights (default ones).
        origins: (M, 3) a point on each line (the camera centre), metres, or None; needed only
            for the solver's ``normalise="angle"`` / ``"pixels"``.
        focal: (M,) focal length in pixels of each line's camera, or None; needed only for
            ``normalise="pixels"``.
        source: names the data in error messages.
    """

    indices: np.ndarray
    n: np.ndarray
    m: np.ndarray
    weights: np.ndarray | None = None
    origins: np.ndarray | None = None
    focal: np.ndarray | None = None
    source: str = "correspondences"

    def __post_init__(self) -> None:
        s = self.source
        self.indices = np.asarray(self.indices).reshape(-1)
        M = self.indices.size
        if M and not np.issubdtype(self.indices.dtype, np.integer):
            raise CorrespondenceError(f"{s}: indices must be integers, got {self.indices.dtype}")
        self.indices = self.indices.astype(int)
        self.n = _rows(self.n, M, s, "n")
        self.m = _rows(self.m, M, s, "m")
        norms = np.linalg.norm(self.n, axis=1)
        if np.any(np.abs(norms - 1) > 1e-6):
            raise CorrespondenceError(f"{s}: n must be unit directions (rows {np.flatnonzero(np.abs(norms - 1) > 1e-6)[:5].tolist()})")
        if np.any(np.abs(np.einsum("ij,ij->i", self.n, self.m)) > 1e-6 * (1 + np.linalg.norm(self.m, axis=1))):
            raise CorrespondenceError(f"{s}: m must be orthogonal to n (a Plücker moment)")
        self.weights = np.ones(M) if self.weights is None else np.asarray(self.weights, dtype=np.float64).reshape(-1)
        if self.weights.shape != (M,) or not np.all(np.isfinite(self.weights)) or np.any(self.weights < 0):
            raise CorrespondenceError(f"{s}: weights must be ({M},) finite and non-negative")
        if self.origins is not None:
            self.origins = _rows(self.origins, M, s, "origins")
        if self.focal is not None:
            self.focal = np.asarray(self.focal, dtype=np.float64).reshape(-1)
            if self.focal.shape != (M,) or not np.all(self.focal > 0):
                raise CorrespondenceError(f"{s}: focal must be ({M},) positive pixel focal lengths")

    def __len__(self) -> int:
        return self.indices.size

    @classmethod
    def from_pixels(cls, cameras: Sequence[Camera], camera_index: ArrayLike, indices: ArrayLike, pixels: ArrayLike,
                    weights: ArrayLike | None = None, undistort: bool = True) -> "LineCorrespondences":
        """Lines through (distorted) target pixels via ``Camera.pixel_plucker``.

        Args:
            cameras: the rig.
            camera_index: (M,) index into ``cameras`` of each correspondence.
            indices: (M,) model point indices.
            pixels: (M, 2) target pixels (OpenCV pixel centres).
            weights: (M,) robust weights or None.
        """
        ci = np.asarray(camera_index).reshape(-1).astype(int)
        uv = np.asarray(pixels, dtype=np.float64).reshape(-1, 2)
        if uv.shape[0] != ci.size:
            raise CorrespondenceError(f"from_pixels: {ci.size} camera indices but {uv.shape[0]} pixels")
        if ci.size and (ci.min() < 0 or ci.max() >= len(cameras)):
            raise CorrespondenceError(f"from_pixels: camera index outside 0..{len(cameras) - 1}")
        n, m, o = np.zeros((ci.size, 3)), np.zeros((ci.size, 3)), np.zeros((ci.size, 3))
        f = np.ones(ci.size)
        for c, cam in enumerate(cameras):
            sel = ci == c
            if np.any(sel):
                n[sel], m[sel] = cam.pixel_plucker(uv[sel], undistort=undistort)
                o[sel] = cam.center
                f[sel] = 0.5 * (cam.K[0, 0] + cam.K[1, 1])
        return cls(np.asarray(indices), n, m, weights, o, f, source="correspondences from pixels")

    @staticmethod
    def concatenate(parts: Sequence["LineCorrespondences"]) -> "LineCorrespondences":
        """One set from several (origins / focal kept only if every part has them)."""
        parts = list(parts)
        if not parts:
            return LineCorrespondences(np.zeros(0, int), np.zeros((0, 3)), np.zeros((0, 3)))

        def cat(name: str) -> np.ndarray | None:
            vals = [getattr(p, name) for p in parts]
            return None if any(v is None for v in vals) else np.concatenate(vals)

        return LineCorrespondences(cat("indices"), cat("n"), cat("m"), cat("weights"), cat("origins"), cat("focal"))


def _rows(a: ArrayLike, M: int, source: str, field: str) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    if a.shape != (M, 3) or not np.all(np.isfinite(a)):
        raise CorrespondenceError(f"{source}: {field} must be finite ({M}, 3), got shape {a.shape}")
    return a
