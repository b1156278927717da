"""A generated take: folder layout, truth angles == truth.blend's armature, cloth-driven skirt, atomicity."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

from drapecap.core.angles import ANGLE_COLUMNS, body_angles  # noqa: E402
from drapecap.core.calibration.load import load_calibration  # noqa: E402
from drapecap.core.take import read_angles_csv, read_manifest, read_skirt_vertices  # noqa: E402
from drapecap.sample_scenes import TakeSettings, generate_take  # noqa: E402
from drapecap.sample_scenes.animate import evaluated_vertices  # noqa: E402
from drapecap.sample_scenes.subject import bone_world_matrices  # noqa: E402


class TestGenerateTake:
    def test_folder_layout(self, tiny_take: Path):
        m = read_manifest(tiny_take)
        assert m.fps == 60.0 and len(m.frames) == 4 and m.frame_start == 25  # 24 pre-roll frames
        assert sorted(m.cameras) == ["cam_01", "cam_02", "cam_03", "cam_04"]
        for cam in m.cameras:
            for f in m.frames:
                assert m.footage_path(tiny_take, cam, f).is_file()
            assert (tiny_take / m.cameras[cam].background).is_file()
        for rel in (m.calibration, m.subject, m.truth.blend, m.truth.angles, m.truth.skirt_vertices):
            assert (tiny_take / rel).is_file(), rel
        assert not [p for p in tiny_take.parent.iterdir() if p.name.startswith(".partial")]

    def test_calibration_round_trip(self, tiny_take: Path):
        rig = load_calibration(tiny_take / "calibration.toml")
        assert [c.name for c in rig.cameras] == ["cam_01", "cam_02", "cam_03", "cam_04"]
        ring = np.mean([c.center[:2] for c in rig.cameras], axis=0)
        for cam in rig.cameras:
            assert cam.size == (160, 120)
            assert -0.1 <= cam.dist[0] <= -0.05  # mild barrel distortion
            assert 3.0 - 1e-9 <= np.linalg.norm(cam.center[:2] - ring) <= 4.5 and 1.0 <= cam.center[2] <= 1.5
            assert 600 * 160 / 640 <= cam.K[0, 0] <= 700 * 160 / 640

    def test_subject_file_is_rest_pose_without_animation(self, tiny_take: Path):
        m = read_manifest(tiny_take)
        bpy.ops.wm.open_mainfile(filepath=str(tiny_take / m.subject))
        arm = bpy.data.objects[m.armature]
        assert arm.animation_data is None or arm.animation_data.action is None
        assert not bpy.data.actions
        for pb in arm.pose.bones:
            np.testing.assert_allclose(np.array(pb.matrix_basis), np.eye(4), atol=1e-7)
        body, skirt = bpy.data.objects[m.body], bpy.data.objects[m.skirt]
        assert {g.name for g in body.vertex_groups} >= {"pelvis", "thigh.L", "shin.R", "foot.L"}
        assert any(mod.type == "ARMATURE" and mod.object == arm for mod in body.modifiers)
        assert 2000 <= len(body.data.vertices) <= 6000
        assert len(skirt.data.vertices) == skirt["drapecap_rings"] * skirt["drapecap_columns"]

    def test_angles_csv_matches_truth_armature(self, tiny_take: Path):
        m = read_manifest(tiny_take)
        frames, csv = read_angles_csv(tiny_take / m.truth.angles)
        np.testing.assert_array_equal(frames, np.array(m.frames))
        bpy.ops.wm.open_mainfile(filepath=str(tiny_take / m.truth.blend))
        scene, arm = bpy.context.scene, bpy.data.objects[m.armature]
        worst = 0.0
        for i, f in enumerate(frames):
            scene.frame_set(int(f))
            angles = body_angles(bone_world_matrices(arm))
            for c in ANGLE_COLUMNS:
                worst = max(worst, abs(float(angles[c]) - csv[c][i]))
        assert worst < 1e-6
        assert np.ptp(csv["pelvis_yaw"]) > 1.0  # the motion really moves

    def test_skirt_is_driven_by_baked_cloth(self, tiny_take: Path):
        m = read_manifest(tiny_take)
        truth = read_skirt_vertices(tiny_take / m.truth.skirt_vertices)
        bpy.ops.wm.open_mainfile(filepath=str(tiny_take / m.truth.blend))
        scene, skirt = bpy.context.scene, bpy.data.objects[m.skirt]
        cloth = [mod for mod in skirt.modifiers if mod.type == "CLOTH"]
        assert len(cloth) == 1 and cloth[0].point_cache.is_baked
        assert cloth[0].point_cache.frame_start == 1 and cloth[0].point_cache.frame_end >= m.frame_end
        assert cloth[0].settings.vertex_group_mass == "pin"
        f = m.frame_end
        scene.frame_set(f)
        simulated = evaluated_vertices(skirt, bpy.context.evaluated_depsgraph_get())
        np.testing.assert_allclose(simulated, truth["vertices"][-1], atol=1e-6)
        cloth[0].show_viewport = False  # the same skirt carried rigidly by the pelvis only
        scene.frame_set(f)
        rigid = evaluated_vertices(skirt, bpy.context.evaluated_depsgraph_get())
        moved = np.linalg.norm(simulated - rigid, axis=1)
        cols = int(truth["columns"])
        assert moved[:cols].max() < 1e-4  # the pinned waistband follows the pelvis
        assert moved[-cols:].max() > 0.01  # the hem hangs where the simulation put it

    def test_refuses_unknown_motion_before_writing(self, tmp_path: Path):
        from drapecap.sample_scenes.motions import MotionError

        with pytest.raises(MotionError, match="unknown motion 'fly'"):
            generate_take(tmp_path / "x", TakeSettings(motion="fly", frames=2))
        assert not (tmp_path / "x").exists()

    def test_failure_leaves_no_take(self, tmp_path: Path, monkeypatch):
        import drapecap.sample_scenes.generate as gen

        def boom(*_a, **_k):
            raise RuntimeError("disk full")

        monkeypatch.setattr(gen, "export_pose2sim", boom)
        with pytest.raises(RuntimeError, match="disk full"):
            generate_take(tmp_path / "take", TakeSettings(motion="walk", frames=1, size=(32, 24), skirt=False,
                                                          preroll=2), progress=lambda _m: None)
        assert list(tmp_path.iterdir()) == []


class TestBvhTake:
    def test_retargeted_xia_walk_has_gait_shaped_knee_curves(self, tmp_path: Path, shared_data: Path):
        from scipy.signal import find_peaks

        bvh = shared_data / "mocap" / "xia_neutral_01_000.bvh"  # 327 frames at 120 fps: 164 at 60 fps
        out = generate_take(tmp_path / "xia", TakeSettings(motion=f"bvh:{bvh}", frames=240, size=(32, 24),
                                                           skirt=False, preroll=4), progress=lambda _m: None)
        frames, a = read_angles_csv(out / "truth" / "angles.csv")
        assert frames.size == 164
        for side in ("L", "R"):
            knee = a[f"knee_flexion_{side}"]
            swing, _ = find_peaks(knee, height=40.0, distance=30)
            assert len(swing) >= 2 and np.all((knee[swing] > 50.0) & (knee[swing] < 75.0)), (side, knee[swing])
            for p, q in zip(swing, swing[1:]):
                between, _ = find_peaks(knee[p:q], prominence=3.0)
                # exactly one loading-response peak between swings: two peaks per gait cycle
                assert between.size == 1 and 5.0 < knee[p + between[0]] < 30.0, (side, knee[p:q][between])
                assert 0.8 < (q - p) / 60.0 < 1.6
