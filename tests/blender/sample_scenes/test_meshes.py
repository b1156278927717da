"""Subject geometry: body mesh size and weights, skirt grid tube dimensions, sole points."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.sample_scenes.anthropometry import Anthropometry, SkirtSpec
from drapecap.sample_scenes.meshes import body_mesh, ellipse_semi_axes, foot_sole_points, skirt_mesh, torso_profile


def ring_perimeter(ring: np.ndarray) -> float:
    return float(np.linalg.norm(np.roll(ring, -1, axis=0) - ring, axis=1).sum())


class TestEllipseSemiAxes:
    def test_circle_and_ramanujan(self):
        a, b = ellipse_semi_axes(2 * np.pi, 1.0)
        assert a == pytest.approx(1.0) and b == pytest.approx(1.0)
        a, b = ellipse_semi_axes(1.0, 1.4)
        t = np.linspace(0, 2 * np.pi, 20001)
        assert np.hypot(np.diff(a * np.cos(t)), np.diff(b * np.sin(t))).sum() == pytest.approx(1.0, rel=1e-4)
        assert a / b == pytest.approx(1.4)


class TestBodyMesh:
    def test_size_and_extent(self):
        body = Anthropometry()
        m = body_mesh(body)
        assert 2000 <= len(m.vertices) <= 6000
        assert m.vertices[:, 2].min() >= 0.0 and m.vertices[:, 2].max() == pytest.approx(body.torso_top)
        width = np.ptp(m.vertices[m.vertices[:, 2] > body.hip_joint_height - 0.1][:, 0])
        assert width == pytest.approx(body.hip_width, rel=0.1)

    def test_weights_normalised_and_named_after_bones(self):
        m = body_mesh(Anthropometry())
        assert set(m.groups) == {"pelvis", "spine", "thigh.L", "thigh.R", "shin.L", "shin.R", "foot.L", "foot.R"}
        np.testing.assert_allclose(sum(m.groups.values()), 1.0, atol=1e-12)
        knee_z = Anthropometry().hip_joint_height - Anthropometry().thigh_length
        near_left_knee = (np.abs(m.vertices[:, 2] - knee_z) < 0.01) & (m.vertices[:, 0] > 0.02)
        assert np.all(m.groups["thigh.L"][near_left_knee] > 0.2) and np.all(m.groups["shin.L"][near_left_knee] > 0.2)

    def test_measurements_scale_the_mesh(self):
        tall = Anthropometry(thigh_length=0.50, shank_length=0.48)
        assert body_mesh(tall).vertices[:, 2].max() > body_mesh(Anthropometry()).vertices[:, 2].max() + 0.14

    def test_bad_measurement(self):
        with pytest.raises(ValueError, match="Anthropometry.hip_girth"):
            Anthropometry(hip_girth=-1.0)


class TestSkirtMesh:
    def test_grid_tube_from_the_waist(self):
        body, spec = Anthropometry(), SkirtSpec()
        m = skirt_mesh(spec, body)
        assert m.vertices.shape == (spec.rings * spec.columns, 3)
        rings = m.vertices.reshape(spec.rings, spec.columns, 3)
        assert np.allclose(rings[0, :, 2], body.waist_height)
        assert ring_perimeter(rings[0]) == pytest.approx(spec.waist_circumference, rel=0.01)
        assert ring_perimeter(rings[-1]) == pytest.approx(spec.hem_circumference, rel=0.01)
        side = rings[:, 0]  # column 0 is the +X side
        assert np.linalg.norm(np.diff(side, axis=0), axis=1).sum() == pytest.approx(spec.length, rel=1e-6)
        assert m.groups["pin"].sum() == spec.columns * spec.pinned_rings
        assert len(m.faces) == (spec.rings - 1) * spec.columns

    def test_clears_the_hips(self):
        body = Anthropometry(hip_girth=1.10)
        rings = skirt_mesh(SkirtSpec(), body).vertices.reshape(14, 48, 3)
        girth, aspect, _back = torso_profile(body)
        for ring in rings:
            z = ring[0, 2]
            if z > body.hip_joint_height - 0.1:
                assert ring_perimeter(ring) > float(girth(z))

    def test_bad_spec(self):
        with pytest.raises(ValueError, match="pinned_rings"):
            SkirtSpec(pinned_rings=0)
        with pytest.raises(ValueError, match="waist girth"):
            skirt_mesh(SkirtSpec(waist_circumference=0.6), Anthropometry())


class TestFootSolePoints:
    def test_on_the_floor_at_rest(self):
        body = Anthropometry()
        p = foot_sole_points(body) + [0, 0, body.ankle_height]
        assert 0.0 < p[:, 2].min() < 0.01
        assert p[:, 1].min() == pytest.approx(-body.foot_forward)
