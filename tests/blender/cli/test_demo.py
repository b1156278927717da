"""``python -m drapecap demo`` (``make demo``) on a tiny take: every output, the accuracy table, the real rig."""

from __future__ import annotations

import pytest

bpy = pytest.importorskip("bpy")

from drapecap.cli import main  # noqa: E402


@pytest.fixture(scope="module")
def tiny_take(tmp_path_factory, registered):
    from drapecap.sample_scenes import generate_tiny_take

    return generate_tiny_take(tmp_path_factory.mktemp("demo") / "walk", motion="walk", frames=2, size=(160, 120),
                              skirt=True, distortion=False, preroll=12)


@pytest.mark.slow
def test_demo_writes_every_output_and_the_accuracy(tiny_take, shared_data, tmp_path, capsys):
    out = tmp_path / "demo"
    pose2sim = shared_data / "real" / "pose2sim_demo_singleperson"
    assert main(["demo", "--out", str(out), "--take", str(tiny_take), "--pose2sim-demo", str(pose2sim)]) == 0
    printed = capsys.readouterr().out
    for name in ("tracked.blend", "motion.bvh", "motion.fbx", "angles.csv", "angles.png", "report.md", "overlays"):
        assert (out / name).exists(), name
    assert "Accuracy of the baked armature against walk/truth/angles.csv" in printed
    assert "| walk | 2 |" in printed
    assert (out / "pose2sim_demo.blend").is_file() and "real Pose2Sim rig and footage" in printed
    for step in ("track", "filter", "blend", "bvh", "angles", "fbx", "report", "overlays"):
        assert f"demo: {step}: done" in printed, step
