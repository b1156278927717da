"""adapters/skirt_cache.py through tracking with the cloth model: the skirt draped in the fit, written as a Mesh Cache, wind keyed."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

from drapecap.cli.blender_session import save_blend  # noqa: E402
from drapecap.cli.track import prepare_scene, resolve_inputs  # noqa: E402
from drapecap.core.meshcache import read_pc2  # noqa: E402
from drapecap.adapters.animation import action_fcurves  # noqa: E402
from drapecap.adapters import custom_properties as props
from drapecap.adapters.skirt_cache import MODIFIER_NAME  # noqa: E402

from ..conftest import scene_snapshot  # noqa: E402


@pytest.fixture(scope="module")
def skirt_take(tmp_path_factory, registered):
    """3 frames of the procedural walk with the physically simulated skirt, 320x240, lens distortion on."""
    from drapecap.sample_scenes import generate_tiny_take

    return generate_tiny_take(tmp_path_factory.mktemp("track_skirt") / "walk", motion="walk", frames=3,
                              size=(320, 240), skirt=True, distortion=True, preroll=12)


def prepared(take):
    spec = resolve_inputs(argparse.Namespace(take=str(take)))
    a, b = prepare_scene(spec)
    return spec, a, b


def evaluated_world_vertices(obj) -> np.ndarray:
    dg = bpy.context.evaluated_depsgraph_get()
    ev = obj.evaluated_get(dg)
    me = ev.to_mesh()
    co = np.empty(len(me.vertices) * 3)
    me.vertices.foreach_get("co", co)
    ev.to_mesh_clear()
    M = np.array(ev.matrix_world)
    return co.reshape(-1, 3) @ M[:3, :3].T + M[:3, 3]


class TestTrackWithSkirt:
    def test_skirt_cache_plays_the_draped_shape(self, skirt_take, tmp_path):
        spec, a, b = prepared(skirt_take)
        cache = tmp_path / "skirt.pc2"
        result = bpy.ops.drapecap.track(armature=spec["armature"], body=spec["body"], skirt=spec["skirt"],
                                        cache_path=str(cache), frame_start=a, frame_end=a + 1, icp_iterations=3)
        assert result == {"FINISHED"}
        skirt = bpy.data.objects[spec["skirt"]]
        P, start, rate = read_pc2(cache)
        assert P.shape == (2, len(skirt.data.vertices), 3) and start == a and rate == 1.0
        mod = skirt.modifiers[0]
        assert mod.name == MODIFIER_NAME and mod.type == "MESH_CACHE"
        # the skirt's own deformers are off (they would move the cached shape again), and recorded
        others = [m for m in skirt.modifiers if m.name != MODIFIER_NAME]
        assert others and not any(m.show_viewport or m.show_render for m in others)
        assert set(skirt[props.DISABLED_MODIFIERS].split(", ")) == {m.name for m in others}
        # what Blender shows at each frame is the cached (draped) shape, in world space
        M = np.array(skirt.matrix_world)
        for i, frame in enumerate((a, a + 1)):
            bpy.context.scene.frame_set(frame)
            shown = evaluated_world_vertices(skirt)
            expected = P[i].astype(float) @ M[:3, :3].T + M[:3, 3]
            assert np.abs(shown - expected).max() < 1e-5
        # the draped skirt hangs from the waist: its top is near the pelvis, its hem lower
        z = P[0][:, 2]
        assert z.max() - z.min() > 0.3
        arm = bpy.data.objects[spec["armature"]]
        paths = {fc.data_path for fc in action_fcurves(arm)}
        assert {'["drapecap_wind_heading"]', '["drapecap_wind_force"]'} <= paths
        # saved beside the cache, the .blend finds it through a relative path (the folder can move)
        out = save_blend(tmp_path / "tracked.blend")
        bpy.ops.wm.open_mainfile(filepath=str(out))
        mod = bpy.data.objects[spec["skirt"]].modifiers[MODIFIER_NAME]
        assert mod.filepath == "//skirt.pc2"
        assert Path(bpy.path.abspath(mod.filepath)).resolve() == cache.resolve()

    def test_skirt_not_a_mesh_is_refused(self, skirt_take):
        spec, a, b = prepared(skirt_take)
        before = scene_snapshot()
        with pytest.raises(RuntimeError, match="skirt 'Camera_none' is not a mesh"):
            bpy.ops.drapecap.track(armature=spec["armature"], body=spec["body"], skirt="Camera_none")
        assert scene_snapshot() == before
        assert bpy.data.objects[spec["armature"]].animation_data is None
        assert not bpy.data.objects[spec["skirt"]].modifiers.get(MODIFIER_NAME)


class TestRingCouplingOption:
    def test_ring_coupling_reaches_the_tracker_settings(self, skirt_take, tmp_path, monkeypatch):
        from drapecap.adapters import tracking

        seen = []

        def fake_track(model, cameras, read_images, frames, settings, **kwargs):
            seen.append(settings)
            return iter(())

        monkeypatch.setattr(tracking, "track", fake_track)
        spec, a, b = prepared(skirt_take)
        for coupling in (0, 5):
            job = tracking.track_armature(bpy.context.scene, spec["armature"], spec["body"], skirt=spec["skirt"],
                                          cache_path=str(tmp_path / f"skirt_{coupling}.pc2"), frame_start=a,
                                          frame_end=a, ring_coupling=coupling)
            job.close(cancelled=True)
        assert [s.cloth.ring_coupling_every for s in seen] == [0, 5]  # 0: the paper's draping

    def test_operator_and_panel_setting(self, registered):
        props = bpy.ops.drapecap.track.get_rna_type().properties
        assert props["ring_coupling"].default == 0 and props["ring_coupling"].hard_min == 0
        assert bpy.context.scene.drapecap.ring_coupling == 0
