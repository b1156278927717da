"""``python -m drapecap import``: the real Pose2Sim demo's calibration and videos into a .blend; bad input exits 1."""

from __future__ import annotations

import pytest

bpy = pytest.importorskip("bpy")

from drapecap.cli import main  # noqa: E402


@pytest.fixture
def pose2sim_demo(shared_data, registered):
    return shared_data / "real" / "pose2sim_demo_singleperson"


class TestImportCommand:
    def test_calibration_and_footage_into_a_blend(self, pose2sim_demo, tmp_path, capsys):
        out = tmp_path / "demo.blend"
        assert main(["import", "--calibration", str(pose2sim_demo / "calibration" / "Calib.qca.txt"),
                     "--footage", str(pose2sim_demo / "videos"), "--out", str(out)]) == 0
        printed = capsys.readouterr().out
        assert "drapecap: Imported 4 cameras from Calib.qca.txt" in printed and "drapecap: Footage for 4 cameras" in printed
        assert out.is_file() and "wrote" in printed and "4 cameras" in printed
        bpy.ops.wm.open_mainfile(filepath=str(out), load_ui=False)
        cams = [o for o in bpy.data.objects if o.type == "CAMERA"]
        assert len(cams) == 4 and all(o.data.background_images for o in cams)

    def test_missing_footage_exits_with_the_reason(self, pose2sim_demo, tmp_path, capsys):
        with pytest.raises(SystemExit) as info:
            main(["import", "--calibration", str(pose2sim_demo / "calibration" / "Calib.qca.txt"),
                  "--footage", str(tmp_path / "none"), "--out", str(tmp_path / "x.blend")])
        assert info.value.code == 1
        assert "none: footage folder does not exist" in capsys.readouterr().err
        assert not (tmp_path / "x.blend").exists()
