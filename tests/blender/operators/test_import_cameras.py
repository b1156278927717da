"""operators/import_cameras.py against every real calibration file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")
from bpy_extras.object_utils import world_to_camera_view  # noqa: E402
from mathutils import Vector  # noqa: E402

from drapecap.core.blender_camera import blender_normalized_to_pixels  # noqa: E402
from drapecap.core.calibration import load_calibration  # noqa: E402
from drapecap.adapters.camera_import import CAMERA_COLLECTION  # noqa: E402
from drapecap.adapters.scene_cameras import apply_camera_resolution, camera_from_object  # noqa: E402

from ..conftest import scene_snapshot  # noqa: E402

CALIBRATIONS = ["pose2sim_Calib_scene.toml", "qualisys_pose2sim_demo.qca.txt", "anipose_7cam_calibration.toml",
                "freemocap_test_camera_calibration.toml", "caliscope_camera_array.toml", "easymocap_intri.yml",
                "easymocap_anerf/extri.yml", "opencv_sample_out_camera_data.yml"]


def random_points_in_front(cam, n=200, seed=0):
    rng = np.random.default_rng(seed)
    w, h = cam.size
    uv = rng.uniform([0, 0], [w - 1, h - 1], (n, 2))
    c, d = cam.pixel_rays(uv, undistort=False)
    return c + d * rng.uniform(0.5, 10.0, (n, 1))


def import_file(path: Path, **kwargs):
    result = bpy.ops.drapecap.import_cameras(filepath=str(path), **kwargs)
    assert result == {"FINISHED"}
    return [o for o in bpy.data.collections[CAMERA_COLLECTION].objects]


class TestImportCameras:
    @pytest.mark.parametrize("name", CALIBRATIONS)
    def test_projection_matches_core_within_005px(self, scene, shared_data, name):
        path = shared_data / "calibration" / name
        rig = load_calibration(path)
        objects = {o["drapecap_camera"]: o for o in import_file(path)}
        assert sorted(objects) == sorted(c.name for c in rig.cameras)
        worst = 0.0
        for cam in rig.cameras:
            obj = objects[cam.name]
            scene.camera = obj
            apply_camera_resolution(scene, obj)
            bpy.context.view_layer.update()
            X = random_points_in_front(cam)
            ref = cam.project(X, distort=False)
            ndc = np.array([tuple(world_to_camera_view(scene, obj, Vector(x)))[:2] for x in X])
            err = np.abs(blender_normalized_to_pixels(ndc, cam.size) - ref).max()
            worst = max(worst, err)
        assert worst < 0.05, f"{name}: worst Blender-vs-core projection difference {worst:.4f} px"

    def test_objects_named_and_model_kept(self, scene, shared_data):
        path = shared_data / "calibration" / "pose2sim_Calib_scene.toml"
        rig = load_calibration(path)
        objs = import_file(path)
        assert [o.name for o in objs] == [c.name for c in rig.cameras]
        for cam in rig.cameras:
            back = camera_from_object(bpy.data.objects[cam.name])
            np.testing.assert_allclose(back.K, cam.K, rtol=1e-12)
            np.testing.assert_allclose(back.dist[: cam.dist.size], cam.dist, rtol=1e-12)
            np.testing.assert_allclose(back.R, cam.R, atol=1e-12)
            np.testing.assert_allclose(back.t, cam.t, atol=1e-12)
            assert back.size == cam.size

    def test_reimport_replaces(self, scene, shared_data):
        path = shared_data / "calibration" / "anipose_7cam_calibration.toml"
        import_file(path)
        import_file(path)
        assert len([o for o in bpy.data.objects if o.type == "CAMERA"]) == 7
        assert len(bpy.data.cameras) == 7
        assert len(bpy.data.collections[CAMERA_COLLECTION].objects) == 7

    def test_two_files_coexist(self, scene, shared_data):
        import_file(shared_data / "calibration" / "anipose_7cam_calibration.toml")
        import_file(shared_data / "calibration" / "pose2sim_Calib_scene.toml")
        assert len(bpy.data.collections[CAMERA_COLLECTION].objects) == 11

    def test_units_and_up_options(self, scene, shared_data):
        path = shared_data / "calibration" / "pose2sim_Calib_scene.toml"
        import_file(path, up_axis="-Y")
        rig = load_calibration(path, up="-Y")
        obj = bpy.data.objects[rig.cameras[0].name]
        np.testing.assert_allclose(np.array(obj.matrix_world.translation), rig.cameras[0].center, atol=1e-5)

    def test_moved_camera_is_read_from_matrix_world(self, scene, shared_data):
        """matrix_world is stale until the depsgraph updates: camera_from_object must see the move."""
        import_file(shared_data / "calibration" / "pose2sim_Calib_scene.toml")
        obj = bpy.data.objects["int_cam01_img"]
        before = camera_from_object(obj).center
        obj.location = (obj.location[0] + 1.0, obj.location[1], obj.location[2])
        after = camera_from_object(obj).center
        np.testing.assert_allclose(after - before, [1.0, 0.0, 0.0], atol=1e-5)


BAD_FILES = {
    "truncated.toml": '[cam_0]\nname = "a"\nmatrix = [[1, 0, 0], [0, 1',
    "wrong_shape.toml": '[cam_0]\nname = "a"\nsize = [640, 480]\nmatrix = [[1, 0, 0], [0, 1, 0]]\n'
                        'distortions = [0, 0, 0, 0]\nrotation = [0, 0, 0]\ntranslation = [0, 0, 0]\n',
    "non_numeric.toml": '[cam_0]\nname = "a"\nsize = [640, 480]\nmatrix = [[1, 0, 0], [0, "x", 0], [0, 0, 1]]\n'
                        'distortions = [0, 0, 0, 0]\nrotation = [0, 0, 0]\ntranslation = [0, 0, 0]\n',
    "no_cameras.qca.txt": "<?xml version='1.0'?><calibration><cameras></cameras></calibration>",
}


class TestImportCamerasBadInput:
    @pytest.mark.parametrize("name", sorted(BAD_FILES))
    def test_error_names_file_and_scene_unchanged(self, scene, shared_data, tmp_path, name):
        import_file(shared_data / "calibration" / "anipose_7cam_calibration.toml")
        before = scene_snapshot()
        bad = tmp_path / name
        bad.write_text(BAD_FILES[name])
        with pytest.raises(RuntimeError, match=name.replace(".", r"\.")):
            bpy.ops.drapecap.import_cameras(filepath=str(bad))
        assert scene_snapshot() == before

    def test_missing_file(self, scene, tmp_path):
        before = scene_snapshot()
        with pytest.raises(RuntimeError, match="nowhere.toml"):
            bpy.ops.drapecap.import_cameras(filepath=str(tmp_path / "nowhere.toml"))
        assert scene_snapshot() == before
