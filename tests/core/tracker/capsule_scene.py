"""A tiny synthetic take without Blender: capsule legs rendered flat over a textured background."""

from __future__ import annotations

import numpy as np

from drapecap.core.camera import Camera, look_at
from drapecap.core.cloth import Wind, skirt_from_measures
from drapecap.core.kinematics.chain import KinematicChain
from drapecap.core.kinematics.skinning import Skin
from drapecap.core.kinematics.twist import log_so3
from drapecap.core.tracker.model import BodyModel
from drapecap.core.tracker.skirt_model import ClothState, SkirtModel, pelvis_rest_frame

from ..kinematics.synthetic_chain import lower_body


def tube(a, b, r, rings=10, cols=16):
    """Closed tube (capped cylinder) from a to b: (V, F)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    u = (b - a) / np.linalg.norm(b - a)
    e1 = np.cross(u, [0, 0, 1.0] if abs(u[2]) < 0.9 else [1.0, 0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(u, e1)
    phi = np.linspace(0, 2 * np.pi, cols, endpoint=False)
    circle = np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2
    V = [a + s * (b - a) + r * circle for s in np.linspace(0, 1, rings)]
    V = np.concatenate(V + [a[None], b[None]])
    F = []
    for i in range(rings - 1):
        for j in range(cols):
            p, q = i * cols + j, i * cols + (j + 1) % cols
            F += [[p, q, q + cols], [p, q + cols, p + cols]]
    ca, cb = rings * cols, rings * cols + 1
    for j in range(cols):
        F += [[ca, (j + 1) % cols, j], [cb, (rings - 1) * cols + j, (rings - 1) * cols + (j + 1) % cols]]
    return V, np.array(F)


def capsule_model(chain: KinematicChain | None = None) -> BodyModel:
    """The capsule legs of ``lower_body()``, on ``chain`` when given (the same joints, other DoFs)."""
    default, segments = lower_body()
    chain = chain or default
    Vs, Fs, W = [], [], []
    offset = 0
    for name, (a, b, r) in segments.items():
        V, F = tube(a, b, r)
        Vs.append(V)
        Fs.append(F + offset)
        W.append(np.full(len(V), chain.joint_index(name)))
        offset += len(V)
    skin = Skin(chain, np.concatenate(Vs), np.concatenate(W))
    return BodyModel(skin=skin, faces=np.concatenate(Fs), bone_of_joint={n: n for n in chain.names})


def ring_cameras(size=(320, 240), radius=3.5, height=1.2, count=4, f=380.0) -> list[Camera]:
    cams = []
    for k in range(count):
        a = np.deg2rad(30 + 360 * k / count)
        R, t = look_at([radius * np.cos(a), radius * np.sin(a), height], [0, 0, 0.65])
        K = [[f, 0, size[0] / 2 - 0.5 + 3], [0, f, size[1] / 2 - 0.5 - 2], [0, 0, 1]]
        cams.append(Camera(f"cam{k + 1}", K, [-0.05, 0.01, 0, 0], R, t, size))
    return cams


def high_fisheye_cameras(size=(320, 240)) -> list[Camera]:
    """Four cameras 2.2-2.6 m up looking down at irregular azimuths, wide equidistant fisheye lenses of unequal
    focal lengths (another layout and lens model than :func:`ring_cameras`)."""
    cams = []
    for k, (az, height, f, k1) in enumerate(((10, 2.45, 190.0, 0.04), (95, 2.2, 215.0, 0.02),
                                              (185, 2.6, 180.0, 0.05), (260, 2.3, 240.0, 0.01))):
        a = np.deg2rad(az)
        R, t = look_at([2.6 * np.cos(a), 2.6 * np.sin(a), height], [0, 0, 0.6])
        K = [[f, 0, size[0] / 2 - 0.5 - 2], [0, f, size[1] / 2 - 0.5 + 3], [0, 0, 1]]
        cams.append(Camera(f"fish{k + 1}", K, [k1, -0.01, 0.0, 0.0], R, t, size, fisheye=True))
    return cams


def backgrounds(cameras, seed=0) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    out = []
    for cam in cameras:
        w, h = cam.size
        base = np.array([120, 110, 95], float) + rng.normal(0, 4, 3)
        tex = rng.normal(0, 10, (h // 8 + 1, w // 8 + 1, 3)).repeat(8, 0).repeat(8, 1)[:h, :w]
        out.append(np.clip(base + tex, 0, 255).astype(np.uint8))
    return out


def render(model: BodyModel, cameras, plates, x, seed=0, noise=3.0) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    _, V = model.posed(x)
    images = []
    for cam, plate in zip(cameras, plates):
        img = plate.astype(float).copy()
        m = model.renderer.render(V, cam).mask
        img[m] = [190, 140, 120]
        img += rng.normal(0, noise, img.shape)
        images.append(np.clip(img, 0, 255).astype(np.uint8))
    return images


def walk_poses(model: BodyModel, frames: int, start_yaw_deg: float = 20.0) -> list[np.ndarray]:
    """A walking-like motion: hips swing, knees bend, the pelvis moves forward and turns a little."""
    chain = model.chain
    out = []
    for k in range(frames):
        ph = 2 * np.pi * k / 24
        x = chain.rest_pose()
        R = np.deg2rad(start_yaw_deg + 2 * k)
        from drapecap.core.kinematics.twist import exp_so3, log_se3

        M = np.eye(4)
        M[:3, :3] = exp_so3([0, 0, R])
        p0 = chain.rest_positions[0]
        M[:3, 3] = np.array([0.02 * k, -0.02 * k, 0.01 * np.sin(2 * ph)]) + p0 - M[:3, :3] @ p0
        x[:6] = log_se3(M)
        lay = chain.layout
        x[lay.index("thigh.L:0")] = -0.4 * np.sin(ph)
        x[lay.index("thigh.R:0")] = 0.4 * np.sin(ph)
        x[lay.index("shin.L:0")] = 0.5 + 0.4 * np.sin(ph + 1.0)
        x[lay.index("shin.R:0")] = 0.5 - 0.4 * np.sin(ph + 1.0)
        out.append(x)
    return out


def skirted(model: BodyModel, length: float = 0.5) -> BodyModel:
    """The capsule subject in a skirt from measures; the default length (0.5 m) hides the knees too."""
    grid = skirt_from_measures(0.85, 1.6, length, rings=12, columns=32, waist_height=-0.05)
    T = pelvis_rest_frame([0, 0, 1.0], [0, -1.0, 0], [0, 0, 1.0])
    skirt = SkirtModel.build(model.skin, model.faces, grid, T)
    return BodyModel(skin=model.skin, faces=model.faces, bone_of_joint=model.bone_of_joint, skirt=skirt)


def render_skirted(model: BodyModel, cameras, plates, x, wind: Wind | None, seed=0) -> list[np.ndarray]:
    """The legs and the skirt draped with ``wind`` filled flat over the plates, with pixel noise."""
    rng = np.random.default_rng(seed)
    posed = model.pose(x, ClothState(wind=wind))
    images = []
    for cam, plate in zip(cameras, plates):
        img = plate.astype(float).copy()
        img[model.renderer.render(posed.vertices, cam).mask] = [70, 90, 160]
        img += rng.normal(0, 3.0, img.shape)
        images.append(np.clip(img, 0, 255).astype(np.uint8))
    return images


def capsule_only(model: BodyModel) -> BodyModel:
    """The same body without the skirt (the cloth model off)."""
    return BodyModel(skin=model.skin, faces=model.faces, bone_of_joint=model.bone_of_joint)


def dof_errors_deg(model, poses, truth, names):
    """(frames, len(names)) absolute errors of the named DoFs, degrees."""
    idx = [model.chain.layout.index(n) for n in names]
    return np.array([np.rad2deg(np.abs(p[idx] - t[idx])) for p, t in zip(poses, truth)])


def knee_errors_deg(model, poses, truth):
    return dof_errors_deg(model, poses, truth, ("shin.L:0", "shin.R:0"))


def hip_flexion_errors_deg(model, poses, truth):
    return dof_errors_deg(model, poses, truth, ("thigh.L:0", "thigh.R:0"))


def thigh_world_errors_deg(model, poses, truth):
    """(frames, 2) angle of the rotation between each thigh's tracked and true world orientation, degrees: the
    thighs' pose whatever the pelvis' tilt (which a hip's flexion is measured from)."""
    idx = [model.chain.joint_index(n) for n in ("thigh.L", "thigh.R")]

    def world(xs):
        return np.array([model.chain.forward(x).joint_transforms[idx, :3, :3] for x in xs])

    rel = np.einsum("fkji,fkjl->fkil", world(poses), world(truth))  # R_p^T R_t per frame and thigh
    return np.rad2deg(np.linalg.norm(log_so3(rel), axis=-1))


def rough_start(model, x, seed=0):
    """The truth moved by ~5 cm, ~5 deg at the root and ~10 deg at every joint: a user's rough posing."""
    rng = np.random.default_rng(seed)
    delta = np.concatenate([rng.normal(0, np.deg2rad(5), 3), rng.normal(0, 0.05, 3),
                            rng.normal(0, np.deg2rad(10), model.chain.n_dofs)])
    return model.chain.clamp(model.chain.retract(x, delta))
