"""operators/overlay.py and adapters/overlay.py: overlays of the truth subject coincide with the truth masks (issue 6, must-show);
the render path's convention; files; cancel; bad input; the scene is left as it was."""

from __future__ import annotations

import json
import shutil
import time
from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

from drapecap.core.camera import Camera  # noqa: E402
from drapecap.core.overlay import OverlayMesh, draw_overlay  # noqa: E402
from drapecap.core.take import read_manifest  # noqa: E402

from ..addon.test_panels import FakeLayout  # noqa: E402
from ..conftest import scene_snapshot  # noqa: E402

IOU_MIN = 0.9
STRONG_DIST = np.array([-0.3, 0.08, 0.0, 0.0])  # the generator's k1 is -0.05..-0.08: too mild to tell apart


@pytest.fixture(scope="module")
def take(tmp_path_factory, registered):
    """3 frames of the dance with the simulated skirt, 320x240, lens distortion on; and its truth masks."""
    from drapecap.sample_scenes import generate_tiny_take
    from drapecap.sample_scenes.masks import render_masks

    path = generate_tiny_take(tmp_path_factory.mktemp("overlay") / "dance", frames=3, size=(320, 240), skirt=True,
                              distortion=True, preroll=12)
    return path, render_masks(path)


@pytest.fixture(scope="module")
def strong_take(take, tmp_path_factory):
    """The same take with a strong barrel lens in its calibration, and truth masks rendered through it
    (sample_scenes' own overscan render + remap). Only the masks are compared, so the footage can stay."""
    from drapecap.core.calibration.export import export_pose2sim
    from drapecap.core.calibration.load import load_calibration
    from drapecap.sample_scenes.masks import render_masks

    copy = tmp_path_factory.mktemp("strong") / "dance"
    shutil.copytree(take[0], copy)
    cams = [replace(c, dist=STRONG_DIST) for c in load_calibration(copy / "calibration.toml").cameras]
    export_pose2sim(cams, copy / "calibration.toml")
    return copy, render_masks(copy)


def open_truth(path: Path):
    """truth.blend (armature, body, baked cloth skirt, DrapeCap cameras) with the take's footage imported;
    the camera objects take the take's calibration.toml (which the strong-lens copy changes)."""
    from drapecap.core.calibration.load import load_calibration
    from drapecap.adapters.scene_cameras import write_camera

    m = read_manifest(path)
    bpy.ops.wm.open_mainfile(filepath=str(path / m.truth.blend))
    for cam in load_calibration(path / m.calibration).cameras:
        write_camera(bpy.data.objects[cam.name], cam)
    mapping = {cam: str((path / c.footage.format(frame=m.frame_start)).parent) for cam, c in m.cameras.items()}
    offsets = {cam: 1 - m.frame_start for cam in m.cameras}
    assert bpy.ops.drapecap.import_footage(mapping=json.dumps(mapping), offsets=json.dumps(offsets)) == {"FINISHED"}
    return m


def read_mask(out: Path, cam: str, frame: int) -> np.ndarray:
    img = cv2.imread(str(out / "masks" / cam / f"{frame:06d}.png"), cv2.IMREAD_UNCHANGED)
    assert img is not None, f"no mask for {cam} frame {frame}"
    return img > 0


def run(m, out: Path, method: str, **kw) -> tuple[set[str], float]:
    t = time.perf_counter()
    result = bpy.ops.drapecap.render_overlays(directory=str(out), objects=f"{m.body}, {m.skirt}", method=method,
                                              frame_start=m.frame_start, frame_end=m.frame_end, write_masks=True, **kw)
    return result, time.perf_counter() - t


def snapshot_without_render_result() -> dict:
    """scene_snapshot() without Blender's own 'Render Result' image, which any render creates."""
    snap = scene_snapshot()
    snap["images"] = [i for i in snap["images"] if i != "Render Result"]
    return snap


def render_state(scene) -> dict:
    r, sh = scene.render, scene.display.shading
    return {"engine": r.engine, "film": r.film_transparent, "aa": scene.display.render_aa, "color": sh.color_type,
            "res": (r.resolution_x, r.resolution_y), "camera": scene.camera.name if scene.camera else None,
            "format": r.image_settings.color_mode, "view": scene.view_settings.view_transform,
            "frame": scene.frame_current, "hidden": sorted(o.name for o in scene.objects if o.hide_render),
            "colours": {o.name: tuple(o.color) for o in scene.objects}}


class TestRenderOverlays:
    @pytest.mark.parametrize("method", ["FAST", "RENDER"])
    def test_model_masks_match_the_truth_masks(self, take, tmp_path, method):
        path, truth = take
        m = open_truth(path)
        scene = bpy.context.scene
        before = render_state(scene)
        snapshot = snapshot_without_render_result()
        out = tmp_path / method
        result, seconds = run(m, out, method)
        assert result == {"FINISHED"}
        cams = sorted(m.cameras)
        frames = list(m.frames)
        ious = {}
        for cam in cams:
            for f in frames:
                mask, tm = read_mask(out, cam, f), truth[(cam, f)]
                ious[(cam, f)] = (mask & tm).sum() / (mask | tm).sum()
        print(f"{method}: IoU with the truth masks per camera (frames {frames[0]}-{frames[-1]}):",
              {c: [round(float(ious[(c, f)]), 4) for f in frames] for c in cams},
              f"; {seconds / (len(frames) * len(cams)):.3f} s per view with reading and writing")
        assert min(ious.values()) >= IOU_MIN
        # files: a PNG per frame and camera, a video per camera with every frame
        for cam in cams:
            assert sorted(p.name for p in (out / cam).iterdir()) == [f"{f:06d}.png" for f in frames]
            cap = cv2.VideoCapture(str(out / f"{cam}.mp4"))
            n = 0
            while cap.read()[0]:
                n += 1
            cap.release()
            assert n == len(frames)
        assert not [p.name for p in out.rglob(".*")]                 # no temporary files left
        assert render_state(scene) == before and snapshot_without_render_result() == snapshot

    def test_a_strong_lens_is_honoured(self, strong_take, tmp_path):
        """With k1 = -0.3 both paths still match the truth, and clearly better than drawing without the
        distortion (which still reaches IoU ~0.97: the subject stays near the image centre)."""
        from drapecap.core.overlay import draw_overlay
        from drapecap.adapters.overlay import mesh_reader
        from drapecap.adapters.scene_cameras import camera_from_object

        path, truth = strong_take
        m = open_truth(path)
        iou = {}
        for method in ("FAST", "RENDER"):
            assert run(m, tmp_path / method, method)[0] == {"FINISHED"}
            iou[method] = {k: (read_mask(tmp_path / method, *k) & t).sum() / (read_mask(tmp_path / method, *k) | t).sum()
                           for k, t in truth.items()}
        meshes_at = mesh_reader(bpy.context, [bpy.data.objects[m.body], bpy.data.objects[m.skirt]], 0.5)
        iou["pinhole"] = {}
        for (cam, f), t in truth.items():
            c = camera_from_object(bpy.data.objects[cam])
            assert np.array_equal(c.dist, STRONG_DIST)
            blank = np.zeros((c.size[1], c.size[0], 3), np.uint8)
            mask = draw_overlay(blank, replace(c, dist=np.zeros(0)), meshes_at(f)).mask
            iou["pinhole"][(cam, f)] = (mask & t).sum() / (mask | t).sum()
        print("k1 = -0.3: IoU min / mean", {k: (round(float(min(v.values())), 4), round(float(np.mean(list(v.values()))), 4))
                                           for k, v in iou.items()})
        assert min(iou["FAST"].values()) >= IOU_MIN and min(iou["RENDER"].values()) >= IOU_MIN
        error = {n: np.array([1.0 - v[k] for k in truth]) for n, v in iou.items()}   # fraction of wrong pixels
        assert np.all(error["FAST"] < error["pinhole"]) and np.all(error["RENDER"] < error["pinhole"])
        assert error["FAST"].mean() < 0.6 * error["pinhole"].mean()    # measured 0.50
        assert error["RENDER"].mean() < 0.75 * error["pinhole"].mean()  # measured 0.64

    @pytest.mark.parametrize("dist, max_shift", [((), 0.02), ((-0.25, 0.06, 0.0, 0.0), 0.1)])
    def test_render_and_fast_paths_agree_on_a_triangle(self, scene, dist, max_shift):
        """A single triangle rendered by Workbench lands on the pixels the fast path (pinned to
        Camera.project in tests/core/overlay) fills: they differ only on the outline, and the centroids agree
        to a fraction of the half pixel a convention error would cost. Measured: pinhole 1 differing pixel
        of 17442, shift (0.004, 0.005) px; with the lens 44 of 16542, shift (0.058, 0.003) px (the bilinear
        remap of the render's aliased edge pixels)."""
        from drapecap.adapters.overlay import WorkbenchDrawer
        from drapecap.adapters.scene_cameras import create_camera_object

        K = np.array([[260.0, 0, 161.3], [0, 260.0, 118.6], [0, 0, 1]])
        cam = Camera("cam_t", K, np.array(dist), np.eye(3), np.zeros(3), (320, 240))
        create_camera_object(cam, scene.collection, scene)
        X = np.array([[-0.9, -0.55, 2.0], [0.85, -0.35, 2.2], [-0.2, 0.7, 1.8]])
        me = bpy.data.meshes.new("tri")
        me.from_pydata(X.tolist(), [], [(0, 1, 2)])
        obj = bpy.data.objects.new("tri", me)
        scene.collection.objects.link(obj)
        image = np.full((240, 320, 3), 90, np.uint8)
        drawer = WorkbenchDrawer(scene, [obj], [cam], alpha=0.6, outline=False)
        try:
            rendered = drawer(scene.frame_current, 0, cam, image).mask
        finally:
            drawer.close()
        fast = draw_overlay(image, cam, [OverlayMesh("tri", X, np.array([[0, 1, 2]]))]).mask
        iou = (rendered & fast).sum() / (rendered | fast).sum()
        outline = cv2.dilate(fast.astype(np.uint8), np.ones((3, 3), np.uint8)) != cv2.erode(
            fast.astype(np.uint8), np.ones((3, 3), np.uint8))
        off = (rendered != fast) & ~outline
        shift = np.argwhere(rendered).mean(axis=0) - np.argwhere(fast).mean(axis=0)   # (rows, columns) px
        print(f"render vs fast triangle: IoU {iou:.4f}, {int((rendered != fast).sum())} differing pixels "
              f"of {int(fast.sum())}, {int(off.sum())} off the outline, centroid shift {np.round(shift, 4)} px")
        assert fast.sum() > 5000 and iou > 0.99 and not off.any()
        assert np.abs(shift).max() < max_shift   # a half-pixel convention error would shift it by 0.5 px
        assert "tri_overlay" not in bpy.data.objects and "cam_t_overlay" not in bpy.data.objects

    def test_cancel_keeps_the_frames_written_and_writes_no_video(self, take, tmp_path, monkeypatch):
        import drapecap.adapters.overlay as overlay_module

        real = overlay_module.overlay_frames

        def one_then_escape(*args, **kwargs):
            gen = real(*args, **kwargs)
            try:
                yield next(gen)
                raise KeyboardInterrupt  # what ESC amounts to: the loop stops between frames
            finally:
                gen.close()

        monkeypatch.setattr(overlay_module, "overlay_frames", one_then_escape)
        path, _ = take
        m = open_truth(path)
        before = render_state(bpy.context.scene)
        result, _ = run(m, tmp_path / "c", "RENDER")
        assert result == {"CANCELLED"}
        out = tmp_path / "c"
        assert sorted(p.name for p in (out / "cam_01").iterdir()) == [f"{m.frame_start:06d}.png"]
        assert not list(out.glob("*.mp4")) and not list(out.rglob(".*"))
        assert render_state(bpy.context.scene) == before

    def test_default_objects_are_the_body_and_the_meshes_its_armature_deforms(self, take):
        from drapecap.adapters.overlay import default_objects

        path, _ = take
        m = open_truth(path)
        s = bpy.context.scene.drapecap
        assert [o.name for o in default_objects(bpy.context.scene)] == [m.body, m.skirt]   # nothing picked
        s.armature, s.body = bpy.data.objects[m.armature], bpy.data.objects[m.body]
        assert [o.name for o in default_objects(bpy.context.scene)] == [m.body, m.skirt]
        s.armature = None
        assert [o.name for o in default_objects(bpy.context.scene)] == [m.body]              # the body only

    @pytest.mark.parametrize("kwargs, message", [
        (dict(objects="nobody"), "object 'nobody' does not exist"),
        (dict(objects="subject_armature"), r"object 'subject_armature' is not a mesh \(it is armature\)"),
        (dict(frame_start=14, frame_end=13), "empty frame range 14-13"),
        (dict(frame_start=1, frame_end=20), "covers frames"),
    ])
    def test_bad_input_is_reported_and_nothing_written(self, take, tmp_path, kwargs, message, capsys):
        path, _ = take
        m = open_truth(path)
        args = dict(directory=str(tmp_path / "bad"), objects=f"{m.body},{m.skirt}") | kwargs
        with pytest.raises(RuntimeError, match=message):
            bpy.ops.drapecap.render_overlays(**args)
        assert not (tmp_path / "bad").exists()

    def test_a_lens_the_render_cannot_cover_is_refused_before_anything_is_written(self, take, tmp_path):
        from drapecap.adapters.scene_cameras import camera_from_object, write_camera

        m = open_truth(take[0])
        obj = bpy.data.objects["cam_02"]
        write_camera(obj, replace(camera_from_object(obj), dist=np.array([-2.5, 0.0, 0.0, 0.0])))
        before = render_state(bpy.context.scene)
        with pytest.raises(RuntimeError, match="camera 'cam_02': dist cannot be inverted at the image border"):
            run(m, tmp_path / "fold", "RENDER")
        assert not (tmp_path / "fold").exists() and render_state(bpy.context.scene) == before

    def test_scene_without_footage(self, scene, tmp_path):
        with pytest.raises(RuntimeError, match="no objects to draw"):
            bpy.ops.drapecap.render_overlays(directory=str(tmp_path))
        me = bpy.data.objects.new("m", bpy.data.meshes.new("m"))
        scene.collection.objects.link(me)
        with pytest.raises(RuntimeError, match="the scene has no DrapeCap cameras"):
            bpy.ops.drapecap.render_overlays(directory=str(tmp_path), objects="m")
        with pytest.raises(RuntimeError, match="needs the .blend to be saved"):
            bpy.ops.drapecap.render_overlays(objects="m")        # default '//overlays' in an unsaved file


class TestMeshReader:
    def test_a_mesh_cache_skirt_is_read_at_each_frame_in_world_metres(self, scene, tmp_path):
        """The tracker writes the draped skirt as a Mesh Cache (.pc2): the overlay draws the cached shape."""
        from drapecap.core.meshcache import PC2Writer
        from drapecap.adapters.overlay import mesh_reader

        me = bpy.data.meshes.new("skirt")
        me.from_pydata([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)], [], [(0, 1, 2, 3)])
        obj = bpy.data.objects.new("skirt", me)
        obj.location = (0.5, -2.0, 1.0)
        scene.collection.objects.link(obj)
        local = {f: np.array([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)], float) + [0.1 * f, 0.0, 0.2 * f]
                 for f in (1, 2, 3)}
        with PC2Writer(tmp_path / "skirt.pc2", 4, start_frame=1.0) as w:
            for f in (1, 2, 3):
                w.append(local[f])
        mod = obj.modifiers.new("cache", "MESH_CACHE")
        mod.cache_format, mod.filepath, mod.frame_start = "PC2", str(tmp_path / "skirt.pc2"), 1.0
        mod.forward_axis, mod.up_axis = "POS_Y", "POS_Z"
        meshes_at = mesh_reader(bpy.context, [obj], 0.5)
        for f in (3, 1, 2):
            (mesh,) = meshes_at(f)
            np.testing.assert_allclose(mesh.vertices, local[f] + [0.5, -2.0, 1.0], atol=1e-6)
            assert mesh.triangles.shape == (2, 3) and mesh.colour == (70, 160, 255)


class TestResultsPanel:
    def test_has_both_overlay_buttons(self, scene):
        arm = bpy.data.objects.new("rig", bpy.data.armatures.new("rig"))
        scene.collection.objects.link(arm)
        scene.drapecap.armature = arm
        layout = FakeLayout()
        bpy.types.DRAPECAP_PT_results.draw(type("P", (), {"layout": layout})(), bpy.context)
        assert layout.operators.count("drapecap.render_overlays") == 2
