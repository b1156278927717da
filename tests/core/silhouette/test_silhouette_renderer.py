"""Silhouettes of a sphere and a cube in front of a camera on the z axis, against analytic projections."""

import time

import numpy as np
import pytest

from drapecap.core.silhouette.silhouette_renderer import SilhouetteRenderer

CENTRE = np.array([319.5, 239.5])


def sphere_outline_radius(radius: float, distance: float, f: float = 800.0) -> float:
    a = np.arcsin(radius / distance)
    return f * np.tan(a)


class TestSilhouetteRenderer:
    def test_sphere_area_matches_analytic(self, sphere_mesh, make_axis_camera):
        v, f = sphere_mesh
        s = SilhouetteRenderer(f, len(v)).render(v, make_axis_camera(4.0))
        r = sphere_outline_radius(0.5, 4.0)
        assert s.mask.sum() == pytest.approx(np.pi * r * r, rel=0.01)

    def test_cube_area_matches_analytic(self, make_cube, make_axis_camera):
        v, f = make_cube(1.0)
        s = SilhouetteRenderer(f, len(v)).render(v, make_axis_camera(4.0))
        side = 800.0 / 3.5                      # front face at depth 3.5 m
        assert s.mask.sum() == pytest.approx(side * side, rel=0.01)

    def test_sphere_rim_on_outline(self, sphere_mesh, make_axis_camera):
        v, f = sphere_mesh
        s = SilhouetteRenderer(f, len(v)).render(v, make_axis_camera(4.0))
        r = sphere_outline_radius(0.5, 4.0)
        rad = np.linalg.norm(s.rim.uv - CENTRE, axis=1)
        assert len(s.rim) > 80                  # about one ring of vertices (2π r / edge ≈ 90)
        assert np.abs(rad - r).max() < 0.5
        ang = np.sort(np.arctan2(*(s.rim.uv - CENTRE).T[::-1]))
        assert np.diff(np.concatenate([ang, ang[:1] + 2 * np.pi])).max() < np.radians(10)   # whole outline
        np.testing.assert_array_equal(s.rim.points, v[s.rim.vertex_ids])

    def test_interior_vertices_never_rim(self, sphere_mesh, make_icosphere, make_axis_camera):
        # a small sphere in front of the big one: its contour generator is an interior fold
        v_big, f_big = sphere_mesh
        v_small, f_small = make_icosphere(3, 0.1, (0.05, 0.0, -0.8))
        v = np.concatenate([v_big, v_small])
        f = np.concatenate([f_big, f_small + len(v_big)])
        cam = make_axis_camera(4.0)
        s = SilhouetteRenderer(f, len(v)).render(v, cam)
        rad_all = np.linalg.norm(s.uv - CENTRE, axis=1)
        r = sphere_outline_radius(0.5, 4.0)
        assert not np.isin(np.flatnonzero(rad_all < r - 2.0), s.rim.vertex_ids).any()
        assert not (s.rim.vertex_ids >= len(v_big)).any()
        assert len(s.rim) > 80

    def test_mesh_through_camera_plane(self, make_icosphere, make_axis_camera):
        v, f = make_icosphere(3, 1.0, (0.0, 0.0, -4.0))     # sphere around the camera centre
        s = SilhouetteRenderer(f, len(v)).render(v, make_axis_camera(4.0))
        assert s.mask.shape == (480, 640)
        assert s.mask.mean() > 0.5                          # the front half fills most of the view

    def test_cull_backfaces_same_mask_for_closed_mesh(self, sphere_mesh, make_axis_camera):
        v, f = sphere_mesh
        cam = make_axis_camera(4.0)
        a = SilhouetteRenderer(f, len(v)).render(v, cam).mask
        b = SilhouetteRenderer(f, len(v), cull_backfaces=True).render(v, cam).mask
        assert (a ^ b).sum() <= 0.002 * a.sum()

    def test_mask_of_parts(self, sphere_mesh, make_icosphere, make_axis_camera):
        # a closed sphere (culled) and a double-sided one beside it: the parts' masks OR-ed are the whole mask
        v_big, f_big = sphere_mesh
        v_small, f_small = make_icosphere(3, 0.2, (0.45, 0.1, -0.6))
        v = np.concatenate([v_big, v_small])
        f = np.concatenate([f_big, f_small + len(v_big)])
        double = np.r_[np.zeros(len(f_big), bool), np.ones(len(f_small), bool)]
        r = SilhouetteRenderer(f, len(v), cull_backfaces=True, double_sided=double)
        cam = make_axis_camera(4.0)
        whole = r.render_mask(v, cam)
        big, small = r.render_mask(v, cam, slice(0, len(f_big))), r.render_mask(v, cam, slice(len(f_big), None))
        np.testing.assert_array_equal(big | small, whole)
        np.testing.assert_array_equal(big, SilhouetteRenderer(f_big, len(v_big), cull_backfaces=True).render_mask(v_big, cam))
        assert (small & ~big).sum() > 100  # the small sphere shows beside the big one

    def test_vertex_count_mismatch(self, sphere_mesh, make_axis_camera):
        v, f = sphere_mesh
        with pytest.raises(ValueError, match="body: 10 vertices"):
            SilhouetteRenderer(f, len(v), name="body").render(v[:10], make_axis_camera(4.0))

    def test_timing(self, make_icosphere, make_axis_camera):
        v, f = make_icosphere(5, 0.5)      # 20480 triangles
        rend = SilhouetteRenderer(f, len(v))
        cam = make_axis_camera(4.0)
        rend.render(v, cam)
        t0 = time.perf_counter()
        s = rend.render(v, cam)
        print(f"\nsilhouette of {len(f)} triangles: {1e3 * (time.perf_counter() - t0):.1f} ms, {len(s.rim)} rim points")
        assert len(s.rim) > 0


def tangent_circle_outline(center: np.ndarray, radius: float, cam, n: int = 2000) -> np.ndarray:
    """(n, 2) projection of the sphere's contour generator (exact outline, distortion included)."""
    o = cam.center
    axis = center - o
    dist = np.linalg.norm(axis)
    axis /= dist
    c = o + axis * dist * (1 - radius ** 2 / dist ** 2)
    rho = radius * np.sqrt(1 - radius ** 2 / dist ** 2)
    a = np.cross(axis, [0.0, 1.0, 0.0])
    a /= np.linalg.norm(a)
    b = np.cross(axis, a)
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    pts = c + rho * (np.cos(t)[:, None] * a + np.sin(t)[:, None] * b)
    return cam.project(pts)


def shoelace(poly: np.ndarray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


class TestRenderSilhouette:
    @pytest.mark.parametrize("dist", [(), (-0.25, 0.08, 0.0, 0.0, 0.0)])
    def test_off_axis_sphere_with_distortion(self, sphere_mesh, make_axis_camera, dist):
        v, f = sphere_mesh
        centre = np.array([0.9, -0.5, 0.5])
        cam = make_axis_camera(4.0, dist)
        s = SilhouetteRenderer(f, len(v)).render(v + centre, cam)
        outline = tangent_circle_outline(centre, 0.5, cam)
        assert s.mask.sum() == pytest.approx(shoelace(outline), rel=0.01)
        # rim points lie on the exact outline: distance to the densely sampled outline curve
        d = np.min(np.linalg.norm(s.rim.uv[:, None, :] - outline[None], axis=2), axis=1)
        assert len(s.rim) > 60 and d.max() < 0.5
