"""adapters/scene_cameras.py: a real render agrees with core's projection (the half-pixel trap)."""

from __future__ import annotations

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")
import cv2  # noqa: E402

from drapecap.core.camera import Camera, look_at  # noqa: E402
from drapecap.adapters.scene_cameras import apply_camera_resolution, create_camera_object  # noqa: E402


def add_square(center, normal, size):
    bpy.ops.mesh.primitive_plane_add(size=size, location=center)
    obj = bpy.context.active_object
    z = np.asarray(normal, float) / np.linalg.norm(normal)
    x = np.cross([0, 0, 1.0], z)
    x = x / np.linalg.norm(x) if np.linalg.norm(x) > 1e-9 else np.array([1.0, 0, 0])
    y = np.cross(z, x)
    from mathutils import Matrix

    obj.matrix_world = Matrix.Translation(center) @ Matrix(np.stack([x, y, z], axis=1).tolist()).to_4x4()
    return obj


class TestRenderMatchesProjection:
    def test_square_centroid(self, scene, tmp_path):
        w, h = 160, 120
        R, t = look_at([0.4, -3.0, 1.1], [0.05, 0.0, 1.0])
        cam = Camera("render_cam", [[180.0, 0, 71.3], [0, 185.0, 63.8], [0, 0, 1]], [], R, t, (w, h))
        col = bpy.data.collections.new("cams")
        scene.collection.children.link(col)
        obj = create_camera_object(cam, col, scene)
        scene.camera = obj
        apply_camera_resolution(scene, obj)
        centre = np.array([0.1, 0.0, 1.05])
        add_square(centre, cam.center - centre, 0.25)
        scene.render.engine = "BLENDER_WORKBENCH"
        scene.display.shading.light = "FLAT"
        scene.display.shading.color_type = "SINGLE"
        scene.display.shading.single_color = (1.0, 1.0, 1.0)
        scene.display.render_aa = "8"
        scene.view_settings.view_transform = "Standard"
        world = bpy.data.worlds.new("w")
        world.color = (0, 0, 0)
        scene.world = world
        scene.render.image_settings.file_format = "PNG"
        scene.render.filepath = str(tmp_path / "square.png")
        bpy.ops.render.render(write_still=True)
        img = cv2.imread(str(tmp_path / "square.png"), cv2.IMREAD_GRAYSCALE).astype(float)
        assert img.shape == (h, w)
        wgt = img / 255.0
        vv, uu = np.mgrid[0:h, 0:w]
        measured = np.array([(wgt * uu).sum(), (wgt * vv).sum()]) / wgt.sum()
        # The square's centroid in the image is not exactly the projection of its centre (perspective),
        # so compare with the area centroid of the projected square's polygon.
        half = 0.125
        M = np.array(bpy.data.objects["Plane"].matrix_world)
        corners = np.array([M @ [sx * half * 2 / 2, sy * half * 2 / 2, 0, 1] for sx, sy in
                            [(-1, -1), (1, -1), (1, 1), (-1, 1)]])[:, :3]
        poly = cam.project(corners)
        x, y = poly[:, 0], poly[:, 1]
        cross = x * np.roll(y, -1) - np.roll(x, -1) * y
        area = cross.sum() / 2
        expected = np.array([((x + np.roll(x, -1)) * cross).sum(), ((y + np.roll(y, -1)) * cross).sum()]) / (6 * area)
        err = np.abs(measured - expected).max()
        assert err < 0.1, f"render centroid {measured} vs projected {expected}: {err:.3f} px"
