"""Calibrated pinhole / fisheye camera in the OpenCV convention.

World to camera: ``x_cam = R @ X + t``; camera axes x right, y down, z forward.
Pixel coordinates put pixel centres on integers (OpenCV): the top-left pixel's centre is (0, 0)
and the image spans [-0.5, w - 0.5] x [-0.5, h - 0.5].

Distortion: ``fisheye=False`` uses OpenCV's rational model with coefficients
k1 k2 p1 p2 [k3 [k4 k5 k6]] (4, 5 or 8 values); ``fisheye=True`` uses the equidistant fisheye model
k1..k4 (cv2.fisheye).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import cv2
import numpy as np

PINHOLE_DIST_LENGTHS = (0, 4, 5, 8)
FISHEYE_DIST_LENGTHS = (0, 4)


class CameraModelError(ValueError):
    """Raised for a camera whose parameters are not a valid camera model."""


@dataclass
class Camera:
    """One calibrated camera.

    Attributes:
        name: the calibration's camera name.
        K: (3, 3) intrinsic matrix in pixels.
        dist: (k,) distortion coefficients, k in (0, 4, 5, 8) pinhole or (0, 4) fisheye.
        R: (3, 3) rotation world -> camera.
        t: (3,) translation world -> camera, world units (metres after import).
        size: (width, height) in pixels.
        fisheye: equidistant fisheye model instead of the pinhole rational model.
    """

    name: str
    K: np.ndarray
    dist: np.ndarray
    R: np.ndarray
    t: np.ndarray
    size: tuple[int, int]
    fisheye: bool = False
    extra: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.K = np.asarray(self.K, dtype=np.float64).reshape(3, 3) if np.size(self.K) == 9 else _bad(
            self.name, "K", f"expected 9 values, got shape {np.shape(self.K)}")
        self.R = np.asarray(self.R, dtype=np.float64).reshape(3, 3) if np.size(self.R) == 9 else _bad(
            self.name, "R", f"expected 9 values, got shape {np.shape(self.R)}")
        self.t = np.asarray(self.t, dtype=np.float64).reshape(3) if np.size(self.t) == 3 else _bad(
            self.name, "t", f"expected 3 values, got shape {np.shape(self.t)}")
        self.dist = np.asarray(self.dist, dtype=np.float64).reshape(-1)
        allowed = FISHEYE_DIST_LENGTHS if self.fisheye else PINHOLE_DIST_LENGTHS
        if self.dist.size not in allowed:
            if not self.fisheye and self.dist.size < 8 and self.dist.size > 4:
                self.dist = np.concatenate([self.dist, np.zeros(8 - self.dist.size)])
            else:
                _bad(self.name, "dist", f"{self.dist.size} coefficients; the "
                     f"{'fisheye' if self.fisheye else 'pinhole'} model takes {allowed}")
        w, h = self.size
        self.size = (int(round(float(w))), int(round(float(h))))
        for arr, label in ((self.K, "K"), (self.R, "R"), (self.t, "t"), (self.dist, "dist")):
            if not np.all(np.isfinite(arr)):
                _bad(self.name, label, "contains non-finite values")
        if self.size[0] <= 0 or self.size[1] <= 0:
            _bad(self.name, "size", f"{self.size} is not a positive image size")
        if self.K[0, 0] <= 0 or self.K[1, 1] <= 0:
            _bad(self.name, "K", "focal lengths must be positive")
        if not np.allclose(self.R @ self.R.T, np.eye(3), atol=1e-6) or np.linalg.det(self.R) < 0:
            _bad(self.name, "R", "is not a rotation matrix")

    # ---- geometry -------------------------------------------------------------------------
    @property
    def center(self) -> np.ndarray:
        """(3,) camera centre in world coordinates, ``-R^T t``."""
        return -self.R.T @ self.t

    @property
    def optical_axis(self) -> np.ndarray:
        """(3,) unit viewing direction (camera +z) in world coordinates."""
        return self.R[2].copy()

    @property
    def has_distortion(self) -> bool:
        """Whether projection bends straight lines: any coefficient, or a fisheye (the equidistant model
        maps the angle, not its tangent, even with all coefficients zero)."""
        return bool(self.fisheye or np.any(self.dist != 0))

    def with_pose(self, R: np.ndarray, t: np.ndarray) -> "Camera":
        return replace(self, R=np.array(R, float), t=np.array(t, float), extra=dict(self.extra))

    def resized(self, size: tuple[int, int]) -> "Camera":
        """The same camera imaging at another resolution (e.g. a downscaled copy of its images).

        Image edges stay where they are, so with scale ``s = new / old`` a pixel centre ``u`` maps to
        ``s (u + 0.5) - 0.5`` (OpenCV centres on integers): ``K' = S K`` plus a shift of ``(s - 1) / 2``.
        """
        w, h = int(size[0]), int(size[1])
        sx, sy = w / self.size[0], h / self.size[1]
        K = self.K.copy()
        K[0] *= sx
        K[1] *= sy
        K[0, 2] += 0.5 * (sx - 1.0)
        K[1, 2] += 0.5 * (sy - 1.0)
        return replace(self, K=K, size=(w, h), extra=dict(self.extra))

    def world_to_camera(self, X: np.ndarray) -> np.ndarray:
        """(N, 3) world points -> (N, 3) camera coordinates."""
        X = np.asarray(X, dtype=np.float64).reshape(-1, 3)
        return X @ self.R.T + self.t

    def project(self, X: np.ndarray, distort: bool = True) -> np.ndarray:
        """(N, 3) world points -> (N, 2) pixels (OpenCV pixel centres).

        Points behind the camera give meaningless pixels; check depth with ``world_to_camera``.
        """
        return self.camera_to_pixels(self.world_to_camera(X), distort)

    def camera_to_pixels(self, Xc: np.ndarray, distort: bool = True) -> np.ndarray:
        """(N, 3) camera coordinates (``world_to_camera``) -> (N, 2) pixels, as :meth:`project`."""
        xn = Xc[:, :2] / Xc[:, 2:3]
        if distort:
            xn = self.distort_normalized(xn)
        return xn @ self.K[:2, :2].T + self.K[:2, 2]

    # ---- distortion -----------------------------------------------------------------------
    def distort_normalized(self, xn: np.ndarray) -> np.ndarray:
        """(N, 2) ideal normalised coordinates -> (N, 2) distorted normalised coordinates."""
        xn = np.asarray(xn, dtype=np.float64).reshape(-1, 2)
        if not self.has_distortion:
            return xn.copy()
        d = self.dist
        if self.fisheye:
            r = np.linalg.norm(xn, axis=1)
            th = np.arctan(r)
            th2 = th * th
            thd = th * (1 + th2 * (d[0] + th2 * (d[1] + th2 * (d[2] + th2 * d[3]))))
            scale = np.where(r > 1e-12, thd / np.maximum(r, 1e-300), 1.0)
            return xn * scale[:, None]
        k = np.zeros(8)
        k[: d.size] = d
        k1, k2, p1, p2, k3, k4, k5, k6 = k
        x, y = xn[:, 0], xn[:, 1]
        r2 = x * x + y * y
        radial = (1 + r2 * (k1 + r2 * (k2 + r2 * k3))) / (1 + r2 * (k4 + r2 * (k5 + r2 * k6)))
        xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
        yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
        return np.stack([xd, yd], axis=1)

    def undistort_normalized(self, xd: np.ndarray, iterations: int = 20) -> np.ndarray:
        """(N, 2) distorted normalised coordinates -> (N, 2) ideal ones.

        Newton iterations on the forward model (numerical Jacobian), started from OpenCV's
        fixed-point estimate; converges to ~1e-12 inside the calibrated field of view. Points the
        model cannot reach (beyond the fold of a strong barrel model, where the forward model stops
        being monotonic) have no undistorted position and come back as NaN.
        """
        xd = np.asarray(xd, dtype=np.float64).reshape(-1, 2)
        if not self.has_distortion:
            return xd.copy()
        x = self._opencv_undistort_normalized(xd)
        det = np.ones(len(x))
        for _ in range(iterations):
            f = self.distort_normalized(x) - xd
            J = self._distortion_jacobian(x)
            det = J[:, 0, 0] * J[:, 1, 1] - J[:, 0, 1] * J[:, 1, 0]
            if np.max(np.abs(f)) < 1e-14:
                break
            safe = np.where(np.abs(det) < 1e-12, 1e-12, det)
            dx = (J[:, 1, 1] * f[:, 0] - J[:, 0, 1] * f[:, 1]) / safe
            dy = (-J[:, 1, 0] * f[:, 0] + J[:, 0, 0] * f[:, 1]) / safe
            x = x - np.stack([dx, dy], axis=1)
        residual = np.linalg.norm(self.distort_normalized(x) - xd, axis=1)
        x[(residual > 1e-9) | (det <= 0) | ~np.isfinite(residual)] = np.nan
        return x

    def _distortion_jacobian(self, x: np.ndarray, eps: float = 1e-7) -> np.ndarray:
        """(N, 2, 2) d distorted / d ideal normalised coordinates (central differences)."""
        jx = (self.distort_normalized(x + [eps, 0]) - self.distort_normalized(x - [eps, 0])) / (2 * eps)
        jy = (self.distort_normalized(x + [0, eps]) - self.distort_normalized(x - [0, eps])) / (2 * eps)
        return np.stack([jx, jy], axis=2)

    def _opencv_undistort_normalized(self, xd: np.ndarray) -> np.ndarray:
        pts = xd.reshape(-1, 1, 2)
        eye = np.eye(3)
        if self.fisheye:
            out = cv2.fisheye.undistortPoints(pts, eye, self.dist.reshape(4, 1))
        else:
            out = cv2.undistortPointsIter(pts, eye, self.dist, None, None,
                                          (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 50, 1e-12))
        return out.reshape(-1, 2).astype(np.float64)

    def pixel_to_normalized(self, uv: np.ndarray, undistort: bool = True) -> np.ndarray:
        """(N, 2) pixels -> (N, 2) ideal normalised image coordinates (z = 1)."""
        uv = np.asarray(uv, dtype=np.float64).reshape(-1, 2)
        Kinv = np.linalg.inv(self.K)
        xd = uv @ Kinv[:2, :2].T + Kinv[:2, 2]
        return self.undistort_normalized(xd) if undistort else xd

    def distort_pixels(self, uv: np.ndarray) -> np.ndarray:
        """(N, 2) ideal (undistorted) pixels -> (N, 2) distorted pixels."""
        xn = self.pixel_to_normalized(uv, undistort=False)
        return self.distort_normalized(xn) @ self.K[:2, :2].T + self.K[:2, 2]

    def undistort_pixels(self, uv: np.ndarray) -> np.ndarray:
        """(N, 2) distorted pixels -> (N, 2) ideal pixels under the same K (NaN where unreachable)."""
        xn = self.pixel_to_normalized(uv, undistort=True)
        return xn @ self.K[:2, :2].T + self.K[:2, 2]

    # ---- rays -----------------------------------------------------------------------------
    def pixel_rays(self, uv: np.ndarray, undistort: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """Back-project pixels to world rays.

        Returns:
            origins (3,) the camera centre, directions (N, 3) unit vectors in world coordinates.
        """
        xn = self.pixel_to_normalized(uv, undistort=undistort)
        d_cam = np.concatenate([xn, np.ones((xn.shape[0], 1))], axis=1)
        d = d_cam @ self.R  # R^T d for each row
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        return self.center, d

    def pixel_plucker(self, uv: np.ndarray, undistort: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """Plücker lines (paper eq. 6) of pixels.

        Returns:
            n (N, 3) unit directions and m (N, 3) moments ``m = c x n`` in world coordinates,
            so that a world point X lies on the line iff ``X x n - m = 0``.
        """
        c, n = self.pixel_rays(uv, undistort=undistort)
        m = np.cross(np.broadcast_to(c, n.shape), n)
        return n, m


def _bad(name: str, field_name: str, why: str):
    raise CameraModelError(f"camera '{name}': {field_name} {why}")


def look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray = (0.0, 0.0, 1.0)) -> tuple[np.ndarray, np.ndarray]:
    """OpenCV (R, t) of a camera at ``eye`` looking at ``target`` with world ``up`` on screen up.

    Returns:
        R (3, 3) world -> camera, t (3,).
    """
    eye = np.asarray(eye, float)
    z = np.asarray(target, float) - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, np.asarray(up, float))
    if np.linalg.norm(x) < 1e-9:
        raise CameraModelError("look_at: viewing direction is parallel to up")
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    R = np.stack([x, y, z])
    return R, -R @ eye


def intersect_rays(origins: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """(3,) least-squares intersection of rays (K, 3) origins and (K, 3) unit directions (K >= 2)."""
    origins = np.asarray(origins, float).reshape(-1, 3)
    directions = np.asarray(directions, float).reshape(-1, 3)
    if len(origins) < 2:
        raise ValueError("intersect_rays: need at least two rays")
    P = np.eye(3)[None] - directions[:, :, None] * directions[:, None, :]  # projectors orthogonal to rays
    A = P.sum(axis=0)
    b = np.einsum("kij,kj->i", P, origins)
    return np.linalg.solve(A, b)
