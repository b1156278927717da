"""operators/overlay.py: overlays of the truth subject coincide with the truth masks (issue 6, must-show);
the render path's convention; files; cancel; bad input; the scene is left as it was."""

from __future__ import annotations

import json
import time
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


@pytest.fixture(scope="module")
def take(tmp_path_factory, registered):
    """3 frames of the dance with the simulated skirt, 320x240, lens distortion on; and its truth masks."""
    from drapecap.sample_scenes import generate_tiny_take
    from drapecap.sample_scenes.masks import render_masks

    path = generate_tiny_take(tmp_path_factory.mktemp("overlay") / "dance", frames=3, size=(320, 240), skirt=True,
                              distortion=True, preroll=12)
    return path, render_masks(path)


def open_truth(path: Path):
    """truth.blend (armature, body, baked cloth skirt, DrapeCap cameras) with the take's footage imported."""
    m = read_manifest(path)
    bpy.ops.wm.open_mainfile(filepath=str(path / m.truth.blend))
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

    def test_render_and_fast_paths_agree_on_a_triangle_with_distortion(self, scene, tmp_path):
        """A single triangle rendered by Workbench lands on the pixels the fast path (pinned to
        Camera.project in tests/core/overlay) fills: they differ only on the outline."""
        from drapecap.operators.overlay import WorkbenchDrawer
        from drapecap.operators.scene_cameras import create_camera_object

        K = np.array([[260.0, 0, 161.3], [0, 260.0, 118.6], [0, 0, 1]])
        cam = Camera("cam_t", K, np.array([-0.25, 0.06, 0.0, 0.0]), np.eye(3), np.zeros(3), (320, 240))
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
        print(f"render vs fast triangle: IoU {iou:.4f}, {int((rendered != fast).sum())} differing pixels "
              f"of {int(fast.sum())}, {int(off.sum())} off the outline")
        assert fast.sum() > 5000 and iou > 0.99 and not off.any()
        assert "tri_overlay" not in bpy.data.objects and "cam_t_overlay" not in bpy.data.objects

    def test_cancel_keeps_the_frames_written_and_writes_no_video(self, take, tmp_path, monkeypatch):
        import drapecap.operators.overlay as overlay_module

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
        from drapecap.operators.overlay import default_objects

        path, _ = take
        m = open_truth(path)
        s = bpy.context.scene.drapecap
        s.armature, s.body = bpy.data.objects[m.armature], bpy.data.objects[m.body]
        assert [o.name for o in default_objects(bpy.context.scene)] == [m.body, m.skirt]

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

    def test_scene_without_footage(self, scene, tmp_path):
        with pytest.raises(RuntimeError, match="no objects to draw"):
            bpy.ops.drapecap.render_overlays(directory=str(tmp_path))
        me = bpy.data.objects.new("m", bpy.data.meshes.new("m"))
        scene.collection.objects.link(me)
        with pytest.raises(RuntimeError, match="the scene has no DrapeCap cameras"):
            bpy.ops.drapecap.render_overlays(directory=str(tmp_path), objects="m")
        with pytest.raises(RuntimeError, match="needs the .blend to be saved"):
            bpy.ops.drapecap.render_overlays(objects="m")        # default '//overlays' in an unsaved file


class TestResultsPanel:
    def test_has_both_overlay_buttons(self, scene):
        arm = bpy.data.objects.new("rig", bpy.data.armatures.new("rig"))
        scene.collection.objects.link(arm)
        scene.drapecap.armature = arm
        layout = FakeLayout()
        bpy.types.DRAPECAP_PT_results.draw(type("P", (), {"layout": layout})(), bpy.context)
        assert layout.operators.count("drapecap.render_overlays") == 2
