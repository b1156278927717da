"""Pure-numpy geometry of the synthetic subject: a skinned lower-body mesh and a grid-tube skirt.

The body is lofted elliptical tubes (lower torso, two legs, two feet) with capped ends; skinning
weights blend smoothly across hips, knees and ankles. Metres, Blender axes (+Z up, facing -Y).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import PchipInterpolator

from .anthropometry import Anthropometry, SkirtSpec


@dataclass
class MeshData:
    """vertices (N, 3) metres; faces: list of vertex-index tuples (quads and cap triangles);
    groups: vertex-group name -> (N,) weights in [0, 1]."""

    vertices: np.ndarray
    faces: list[tuple[int, ...]]
    groups: dict[str, np.ndarray]


def ellipse_semi_axes(circumference: np.ndarray, aspect: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Semi-axes (a, b), a = aspect * b, of ellipses with the given circumference (Ramanujan's formula)."""
    k = np.asarray(aspect, dtype=np.float64)
    b = np.asarray(circumference, dtype=np.float64) / (np.pi * (3 * (k + 1) - np.sqrt((3 * k + 1) * (k + 3))))
    return k * b, b


def _smoothstep(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3 - 2 * x)


def loft(centers: np.ndarray, a: np.ndarray, b: np.ndarray, u: np.ndarray, v: np.ndarray, n_around: int,
         cap_start: bool = True, cap_end: bool = True, offset: int = 0) -> tuple[np.ndarray, list[tuple[int, ...]]]:
    """A tube of elliptical rings: ring i is ``centers[i] + a[i] cos(t) u + b[i] sin(t) v``.

    Returns (R * n_around [+ caps], 3) vertices and faces (indices shifted by ``offset``); caps are
    triangle fans around an extra centre vertex.
    """
    t = 2 * np.pi * np.arange(n_around) / n_around
    ring = (a[:, None, None] * np.cos(t)[None, :, None] * u + b[:, None, None] * np.sin(t)[None, :, None] * v)
    verts = (centers[:, None, :] + ring).reshape(-1, 3)
    R = centers.shape[0]
    faces: list[tuple[int, ...]] = []
    for i in range(R - 1):
        for j in range(n_around):
            k = (j + 1) % n_around
            faces.append((offset + i * n_around + j, offset + i * n_around + k,
                          offset + (i + 1) * n_around + k, offset + (i + 1) * n_around + j))
    extra = []
    for cap, ring_index in ((cap_start, 0), (cap_end, R - 1)):
        if cap:
            c = offset + len(verts) + len(extra)
            extra.append(centers[ring_index])
            base = offset + ring_index * n_around
            faces.extend((c, base + (j + 1) % n_around, base + j) for j in range(n_around))
    if extra:
        verts = np.concatenate([verts, np.array(extra)])
    return verts, faces


def torso_profile(body: Anthropometry) -> tuple[PchipInterpolator, PchipInterpolator, PchipInterpolator]:
    """Lower-torso girth (m), width/depth aspect and backward centre offset (m) as functions of height z."""
    H, hip, waist = body.hip_joint_height, body.hip_girth, body.waist_girth
    s = body.height / 1.68
    z = np.array([H - 0.13 * s, H - 0.10 * s, H - 0.05 * s, H - 0.01 * s, H + 0.06 * s, H + 0.12 * s,
                  body.waist_height, body.torso_top])
    girth = np.array([0.45 * hip, 0.80 * hip, 0.98 * hip, hip, 0.95 * hip, 0.5 * (hip + waist) * 0.97,
                      waist, 1.08 * waist])
    aspect = np.array([1.6, 1.45, 1.40, 1.38, 1.36, 1.34, 1.32, 1.30])
    back = np.array([0.0, 0.01, 0.015, 0.015, 0.01, 0.005, 0.0, 0.0]) * s
    return PchipInterpolator(z, girth), PchipInterpolator(z, aspect), PchipInterpolator(z, back)


def foot_profile(body: Anthropometry, rings: int = 14) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The foot's rings along -Y: (R,) y (m, 0 = under the ankle), half widths, half heights, centre heights."""
    k = body.foot_length / 0.245
    ff = body.foot_forward
    y = np.array([0.065 * k, 0.03 * k, 0.0, -0.08 * k, -0.14 * k, -ff + 0.02 * k, -ff])
    width = np.array([0.05, 0.075, 0.085, 0.095, 0.10, 0.085, 0.05]) * k
    height = np.array([0.06, 0.085, 0.10, 0.07, 0.05, 0.035, 0.02]) * k
    cz = np.array([0.05, 0.055, 0.055, 0.04, 0.03, 0.022, 0.016]) * k
    yy = np.linspace(y[0], y[-1], rings)
    order = np.argsort(y)
    return (yy, PchipInterpolator(y[order], width[order] / 2)(yy), PchipInterpolator(y[order], height[order] / 2)(yy),
            PchipInterpolator(y[order], cz[order])(yy))


def foot_sole_points(body: Anthropometry) -> np.ndarray:
    """(K, 3) points on the underside of the rest foot mesh, relative to the ankle joint (metres, world axes)."""
    yy, half_w, half_h, czz = foot_profile(body)
    pts = [np.stack([f * half_w, yy, czz - np.sqrt(1 - f * f) * half_h], axis=1) for f in (-0.6, 0.0, 0.6)]
    # the heel's back and the toe tip also touch the floor when the foot rolls
    ends = np.array([[0.0, yy[0] + 0.0, czz[0]], [0.0, yy[-1], czz[-1]]])
    out = np.concatenate(pts + [ends])
    out[:, 2] -= body.ankle_height
    return out


def body_mesh(body: Anthropometry, around: int = 32, leg_around: int = 24) -> MeshData:
    """The skinned lower body (torso from crotch to above the waist, legs, feet); groups per bone."""
    H, T, S, hw = body.hip_joint_height, body.thigh_length, body.shank_length, body.hip_half_width
    s = body.height / 1.68
    ex, ey, ez = np.eye(3)
    parts: list[tuple[np.ndarray, list[tuple[int, ...]], dict[str, np.ndarray]]] = []
    n = 0

    # Lower torso.
    girth, aspect, back = torso_profile(body)
    z = np.linspace(H - 0.13 * s, body.torso_top, 26)
    a, b = ellipse_semi_axes(girth(z), aspect(z))
    centers = np.stack([np.zeros_like(z), back(z), z], axis=1)
    v, f = loft(centers, a, b, ex, ey, around, offset=n)
    side_l = _smoothstep((v[:, 0] + 0.02) / 0.04)
    to_thigh = 0.6 * _smoothstep((H - 0.02 * s - v[:, 2]) / (0.10 * s))
    to_spine = _smoothstep((v[:, 2] - (H + 0.10 * s)) / (0.12 * s))
    w = {"pelvis": (1 - to_thigh) * (1 - to_spine), "spine": (1 - to_thigh) * to_spine,
         "thigh.L": to_thigh * side_l, "thigh.R": to_thigh * (1 - side_l)}
    parts.append((v, f, w))
    n += len(v)

    # Legs along the (vertical) bones, s_leg = distance below the hip joint.
    knots = np.array([-0.07 * s, 0.04 * s, 0.25 * T, 0.6 * T, T - 0.04 * s, T, T + 0.04 * s, T + 0.3 * S,
                      T + 0.75 * S, T + S - 0.03 * s, T + S + 0.03 * s])
    g = body.thigh_girth
    girths = np.array([g, g, 0.92 * g, 0.80 * g, 1.02 * body.knee_girth, body.knee_girth, 0.98 * body.knee_girth,
                       body.calf_girth, 0.7 * body.calf_girth + 0.3 * body.ankle_girth, 1.05 * body.ankle_girth,
                       body.ankle_girth])
    sl = np.linspace(knots[0], knots[-1], 44)
    a, b = ellipse_semi_axes(PchipInterpolator(knots, girths)(sl), np.full_like(sl, 0.95))
    for side, sx in (("L", 1.0), ("R", -1.0)):
        centers = np.stack([np.full_like(sl, sx * hw), np.zeros_like(sl), H - sl], axis=1)
        v, f = loft(centers, a, b, ex, ey, leg_around, offset=n)
        depth = H - v[:, 2]
        thigh = _smoothstep((depth + 0.07 * s) / (0.12 * s))
        shin = _smoothstep((depth - (T - 0.05 * s)) / (0.10 * s))
        foot = _smoothstep((depth - (T + S - 0.04 * s)) / (0.06 * s))
        w = {"pelvis": 1 - thigh, f"thigh.{side}": thigh * (1 - shin), f"shin.{side}": thigh * shin * (1 - foot),
             f"foot.{side}": thigh * shin * foot}
        parts.append((v, f, w))
        n += len(v)

    # Feet along -Y from the heel to the toe tip.
    yy, half_w, half_h, czz = foot_profile(body)
    for side, sx in (("L", 1.0), ("R", -1.0)):
        centers = np.stack([np.full_like(yy, sx * hw), yy, czz], axis=1)
        v, f = loft(centers, half_w, half_h, ex, ez, 16, offset=n)
        parts.append((v, f, {f"foot.{side}": np.ones(len(v))}))
        n += len(v)

    vertices = np.concatenate([p[0] for p in parts])
    faces = [face for p in parts for face in p[1]]
    names = sorted({k for p in parts for k in p[2]})
    groups = {name: np.concatenate([p[2].get(name, np.zeros(len(p[0]))) for p in parts]) for name in names}
    total = sum(groups.values())
    groups = {k: w / total for k, w in groups.items()}
    return MeshData(vertices=vertices, faces=faces, groups=groups)


def skirt_mesh(skirt: SkirtSpec, body: Anthropometry, margin: float = 0.008) -> MeshData:
    """The skirt's grid tube: vertex ``r * columns + c`` is ring r (0 = waistband) and column c.

    Rings run from the body's waist down an A-line (circumference linear from waist to hem, width/depth
    aspect from the body's waist aspect to round at the hem); a ring is widened to clear the body by
    ``margin`` where the hips would poke through. Groups: 'pin' (the pinned waistband rings) and
    'pelvis' (every vertex; the Armature modifier carries the skirt before the cloth simulation).
    """
    girth, aspect, back = torso_profile(body)
    zw = body.waist_height
    if skirt.waist_circumference <= float(girth(zw)):
        raise ValueError(f"SkirtSpec.waist_circumference {skirt.waist_circumference} m must exceed the body's "
                         f"waist girth {float(girth(zw)):.3f} m")
    aspect_w = float(aspect(zw))
    t = np.linspace(0.0, 1.0, skirt.rings)
    circ = skirt.waist_circumference + (skirt.hem_circumference - skirt.waist_circumference) * t
    asp = aspect_w + (1.0 - aspect_w) * t
    a0, b0 = ellipse_semi_axes(circ, asp)
    a, b, y = a0, b0, np.zeros(skirt.rings)
    low = body.hip_joint_height - 0.13 * body.height / 1.68
    for _ in range(6):  # fixed point: ring drops <-> widening at those heights
        # Drop per ring so that the length along the surface at the side (column 0) equals skirt.length.
        seg = skirt.length / (skirt.rings - 1)
        dz = np.sqrt(np.maximum(seg ** 2 - np.diff(a) ** 2 - np.diff(y) ** 2, 1e-12))
        z = zw - np.concatenate([[0.0], np.cumsum(dz)])
        z_body = np.clip(z, low, body.torso_top)
        ba, bb = ellipse_semi_axes(girth(z_body), aspect(z_body))
        inside = (z > low + 0.03 * body.height / 1.68) & (np.arange(skirt.rings) >= skirt.pinned_rings)
        a = np.where(inside, np.maximum(a0, ba + margin), a0)
        b = np.where(inside, np.maximum(b0, bb + margin), b0)
        y = np.where(inside, back(z_body), 0.0)
    centers = np.stack([np.zeros_like(z), y, z], axis=1)
    ex, ey = np.eye(3)[0], np.eye(3)[1]
    v, f = loft(centers, a, b, ex, ey, skirt.columns, cap_start=False, cap_end=False)
    ring = np.repeat(np.arange(skirt.rings), skirt.columns)
    return MeshData(vertices=v, faces=f, groups={"pin": (ring < skirt.pinned_rings).astype(float),
                                                 "pelvis": np.ones(len(v))})
