"""core/overlay/draw.py: the half-pixel convention, lens distortion, front-to-back order, tint and outline."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.overlay.draw import check_image, draw_overlay, front_labels, project_mesh
from drapecap.core.overlay.lens import pixel_grid
from drapecap.core.overlay.overlay_mesh import OverlayMesh

from .conftest import SIZE, TRIANGLE_UV, inside_triangle, lift, pinhole

GREY = 100


def footage() -> np.ndarray:
    return np.full((SIZE[1], SIZE[0], 3), GREY, np.uint8)


def triangle_mesh(uv=TRIANGLE_UV, depth=2.0, **kw) -> OverlayMesh:
    return OverlayMesh("tri", lift(uv, depth), np.array([[0, 1, 2]]), **kw)


def square_mesh(u0, v0, u1, v1, depth, name) -> OverlayMesh:
    uv = np.array([[u0, v0], [u1, v0], [u1, v1], [u0, v1]], float)
    return OverlayMesh(name, lift(uv, depth), np.array([[0, 1, 2], [0, 2, 3]]))


class TestDrawOverlay:
    def test_triangle_covers_the_pixel_centres_inside_its_projection(self, camera):
        mesh = triangle_mesh()
        uv = camera.project(mesh.vertices)
        np.testing.assert_allclose(uv, TRIANGLE_UV, atol=1e-9)
        view = draw_overlay(footage(), camera, [mesh])
        expected = inside_triangle(pixel_grid(SIZE), uv).reshape(SIZE[1], SIZE[0])
        assert np.array_equal(view.mask, expected)
        # by hand: centres u >= 21, v >= 11, u + v <= 70 -> columns u = 21..59 hold 39, 38, ..., 1 pixels
        assert view.mask.sum() == 780
        vs, us = np.nonzero(view.mask)
        assert (us.min(), us.max(), vs.min(), vs.max()) == (21, 59, 11, 49)

    @pytest.mark.parametrize("dist, fisheye", [((-0.35, 0.08, 0.0, 0.0), False), ((-0.2, 0.02, 0.0, 0.0), True)])
    def test_distortion_bends_the_edges_when_refined(self, dist, fisheye):
        cam = pinhole(dist=dist, fisheye=fisheye)
        mesh = triangle_mesh(uv=np.array([[2.3, 2.3], [96.2, 2.3], [2.3, 76.2]]))
        ideal = cam.project(mesh.vertices, distort=False)
        grid = pixel_grid(SIZE)
        source = cam.undistort_pixels(grid)
        expected = inside_triangle(source, ideal)
        # ignore centres whose ideal position is within 0.2 px of an edge (rounding of the straight fills)
        a, b, c = ideal
        dist = np.min([np.abs(np.cross(q - p, source - p)) / np.linalg.norm(q - p) for p, q in ((a, b), (b, c), (c, a))],
                      axis=0)
        clear = (dist > 0.2).reshape(SIZE[1], SIZE[0])
        expected = expected.reshape(SIZE[1], SIZE[0])
        refined = draw_overlay(footage(), cam, [mesh], max_edge_px=4.0).mask
        straight = draw_overlay(footage(), cam, [mesh], max_edge_px=1e9).mask
        assert np.array_equal(refined[clear], expected[clear])
        assert np.count_nonzero(straight[clear] != expected[clear]) > 50   # unrefined chords cut the curve

    def test_front_mesh_wins_whatever_the_order(self, camera):
        near = square_mesh(30.5, 20.5, 60.5, 50.5, 1.5, "near")
        far = square_mesh(40.5, 30.5, 80.5, 70.5, 3.0, "far")
        a = draw_overlay(footage(), camera, [near, far]).labels
        b = draw_overlay(footage(), camera, [far, near]).labels
        overlap = (slice(31, 51), slice(41, 61))
        assert np.all(a[overlap] == 1) and np.all(b[overlap] == 2)
        assert a[60, 70] == 2 and b[60, 70] == 1 and a[25, 35] == 1 and a[5, 5] == 0
        assert np.array_equal(a > 0, b > 0)

    def test_tint_and_outline_colours(self, camera):
        mesh = square_mesh(20.5, 20.5, 60.5, 50.5, 2.0, "sq")
        mesh.colour, mesh.alpha = (200, 0, 50), 0.25
        view = draw_overlay(footage(), camera, [mesh])
        blended = np.round(0.75 * GREY + 0.25 * np.array([200, 0, 50]))
        assert np.array_equal(view.image[35, 40], blended)           # interior: tinted
        assert np.array_equal(view.image[21, 40], [200, 0, 50])      # first row inside: outline
        assert np.array_equal(view.image[20, 40], [GREY] * 3)        # outside untouched
        plain = draw_overlay(footage(), camera, [mesh], outline=False)
        assert np.array_equal(plain.image[21, 40], blended)
        assert np.array_equal(plain.mask, view.mask) and view.mask.sum() == 40 * 30

    def test_triangles_behind_the_camera_are_dropped(self, camera):
        behind = OverlayMesh("behind", lift(TRIANGLE_UV, -2.0), np.array([[0, 1, 2]]))
        view = draw_overlay(footage(), camera, [behind])
        assert not view.mask.any() and np.array_equal(view.image, footage())

    def test_wrong_footage_size_names_the_camera(self, camera):
        with pytest.raises(ValueError, match=r"camera 'cam_a': footage must be \(80, 100, 3\) uint8"):
            draw_overlay(np.zeros((80, 99, 3), np.uint8), camera, [triangle_mesh()])


class TestCheckImage:
    def test_accepts_the_camera_size_only(self, camera):
        assert check_image(footage(), camera).shape == (80, 100, 3)
        with pytest.raises(ValueError, match="cam_a"):
            check_image(footage().astype(np.float32), camera)


class TestFrontLabels:
    def test_empty_input_gives_no_labels(self, camera):
        assert not front_labels([], camera.size).any()

    def test_covers_the_pixel_centres_of_the_triangle(self, camera):
        labels = front_labels([project_mesh(triangle_mesh(), camera)], camera.size)
        expected = inside_triangle(pixel_grid(SIZE), TRIANGLE_UV).reshape(SIZE[1], SIZE[0])
        assert np.array_equal(labels == 1, expected) and labels.max() == 1

    @pytest.mark.parametrize("chunk", [1 << 21, 7])
    def test_crossing_surfaces_split_where_their_depths_cross(self, camera, chunk):
        """A plane at 2 m and a plane tilted from 1.5 m (left) to 2.5 m (right): no triangle order can draw
        this. 1/z is linear in u on the tilted plane, so the depths cross at u = 20.5 + 0.625 * 60.4 = 58.25."""
        flat = square_mesh(10.5, 20.5, 90.5, 60.5, 2.0, "flat")
        uv = np.array([[20.5, 30.5], [80.9, 30.5], [80.9, 50.5], [20.5, 50.5]])
        depth = np.array([1.5, 2.5, 2.5, 1.5])
        tilted = OverlayMesh("tilted", np.column_stack([(uv - [50.0, 40.0]) / 100.0 * depth[:, None], depth]),
                             np.array([[0, 1, 2], [0, 2, 3]]))
        labels = front_labels([project_mesh(m, camera) for m in (flat, tilted)], camera.size, chunk=chunk)
        rows = labels[31:51]
        assert np.all(rows[:, 21:59] == 2) and np.all(rows[:, 59:81] == 1) and np.all(rows[:, 11:21] == 1)
        assert np.all(labels[21:31, 11:91] == 1) and labels[10, 50] == 0
