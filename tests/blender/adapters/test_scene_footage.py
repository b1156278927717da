"""adapters/scene_footage.py: the one reader of the cameras' footage; "//" paths relative to the .blend; cache size."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")
import cv2  # noqa: E402

from drapecap.adapters import custom_properties as props  # noqa: E402
from drapecap.adapters.jobs import UserError  # noqa: E402
from drapecap.adapters.scene_cameras import camera_from_object, create_camera_object  # noqa: E402
from drapecap.adapters.scene_footage import SceneFootage, footage_path  # noqa: E402
from drapecap.core.camera import Camera  # noqa: E402

SIZE = (64, 48)


def write_sequence(folder, n: int) -> None:
    """Frames 1..n, frame i filled with grey level 10 i."""
    folder.mkdir(parents=True)
    for i in range(1, n + 1):
        cv2.imwrite(str(folder / f"{i:06d}.png"), np.full((SIZE[1], SIZE[0], 3), i * 10, np.uint8))


def camera_with_footage(scene, footage: str, offset: int = 0) -> bpy.types.Object:
    cam = Camera(name="cam_01", K=np.array([[50.0, 0, 31.5], [0, 50.0, 23.5], [0, 0, 1]]), dist=np.zeros(5),
                 R=np.eye(3), t=np.array([0.0, 0.0, 3.0]), size=SIZE)
    obj = create_camera_object(cam, scene.collection, scene)
    obj[props.FOOTAGE] = footage
    obj[props.FOOTAGE_OFFSET] = offset
    return obj


def rereads_from_cache(footage: SceneFootage) -> tuple[bool, bool]:
    """Read frames 1..5, then whether frames 3 and 1 come from the cache when read again."""
    for f in range(1, 6):
        footage.read(f)
    cache = footage.sources[0].cache
    out = []
    for f in (3, 1):
        hits = cache.hits
        footage.read(f)
        out.append(cache.hits == hits + 1)
    return out[0], out[1]


@pytest.fixture
def saved_blend(scene, tmp_path, monkeypatch):
    """The empty scene saved as <tmp>/project/scene.blend with footage in <tmp>/project/footage/cam_01, the
    working directory elsewhere."""
    project = tmp_path / "project"
    write_sequence(project / "footage" / "cam_01", 5)
    bpy.ops.wm.save_as_mainfile(filepath=str(project / "scene.blend"))
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    return project


class TestRelativePaths:
    def test_blend_relative_footage_is_read_from_beside_the_blend(self, saved_blend):
        """Both tracking and the overlays read the footage through this reader: a "//" path is relative to the
        saved .blend, not to the working directory (tracking once opened it as given, the overlays resolved it)."""
        obj = camera_with_footage(bpy.context.scene, "//footage/cam_01")
        assert footage_path(obj) == str(saved_blend / "footage" / "cam_01")
        footage = SceneFootage([obj], [camera_from_object(obj)], [2, 3])
        try:
            (image,) = footage.read(3)
        finally:
            footage.close()
        assert image.shape == (SIZE[1], SIZE[0], 3) and np.all(image == 30)

    def test_overlays_read_blend_relative_footage(self, saved_blend, tmp_path):
        from drapecap.adapters.jobs import run_job
        from drapecap.adapters.overlay import render_overlays

        camera_with_footage(bpy.context.scene, "//footage/cam_01")
        bpy.ops.mesh.primitive_cube_add(size=0.5)
        reports = []
        job = render_overlays(bpy.context, str(tmp_path / "out"), objects="Cube", frame_start=1, frame_end=2,
                              write_video=False)
        assert run_job(job, lambda level, message: reports.append((level, message)))
        assert sorted(p.name for p in (tmp_path / "out" / "cam_01").iterdir()) == ["000001.png", "000002.png"]

    def test_offset_and_range(self, saved_blend):
        obj = camera_with_footage(bpy.context.scene, "//footage/cam_01", offset=2)
        footage = SceneFootage([obj], [camera_from_object(obj)], [1, 3])
        try:
            (image,) = footage.read(1)
        finally:
            footage.close()
        assert np.all(image == 30)  # take frame 1 reads footage frame 1 + offset 2
        with pytest.raises(UserError, match=r"camera 'cam_01': footage cam_01 covers frames 1-3, shorter than "
                                            r"the frame range 1-4"):
            SceneFootage([obj], [camera_from_object(obj)], [1, 4])

    def test_missing_footage_names_the_path(self, saved_blend):
        obj = camera_with_footage(bpy.context.scene, "//footage/cam_02")
        with pytest.raises(UserError, match=r"footage/cam_02: footage does not exist"):
            SceneFootage([obj], [camera_from_object(obj)], [1, 2])


class TestCacheSize:
    def test_sources_keep_the_footage_cache_preference(self, saved_blend, monkeypatch):
        import drapecap.addon.preferences as preferences

        obj = camera_with_footage(bpy.context.scene, "//footage/cam_01")
        monkeypatch.setattr(preferences, "preferences", lambda context=None: SimpleNamespace(footage_cache_frames=3))
        footage = SceneFootage([obj], [camera_from_object(obj)], [1, 5])
        try:
            assert footage.sources[0].cache.size == 3
            assert rereads_from_cache(footage) == (True, False)  # frame 3 is among the last three, frame 1 not
        finally:
            footage.close()

    def test_default_without_the_installed_extension(self, saved_blend):
        obj = camera_with_footage(bpy.context.scene, "//footage/cam_01")
        footage = SceneFootage([obj], [camera_from_object(obj)], [1, 5])
        try:
            assert footage.sources[0].cache.size == 8
            assert rereads_from_cache(footage) == (True, True)
        finally:
            footage.close()
