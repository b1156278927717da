"""``python -m drapecap synth``: clear refusals, progress output, a complete take or none."""

from __future__ import annotations

import pytest

from drapecap.cli import main

NO_LEGS = ("HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Yrotation Xrotation\nJOINT Spine\n{\n"
           "OFFSET 0 1 0\nCHANNELS 3 Zrotation Yrotation Xrotation\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\n}\n"
           "MOTION\nFrames: 2\nFrame Time: 0.0083333\n0 0 0 0 0 0\n0 0 0 0 0 0\n")


def refuse(argv: list[str], capsys) -> str:
    with pytest.raises(SystemExit) as info:
        main(["synth", *argv])
    assert info.value.code == 2
    return capsys.readouterr().err


class TestArguments:
    def test_unknown_motion(self, tmp_path, capsys):
        err = refuse(["--motion", "moonwalk", "--out", str(tmp_path / "t")], capsys)
        assert "unknown motion 'moonwalk'" in err and "bvh:PATH" in err

    def test_missing_bvh(self, tmp_path, capsys):
        err = refuse(["--motion", f"bvh:{tmp_path / 'none.bvh'}", "--out", str(tmp_path / "t")], capsys)
        assert "BVH file not found" in err and "none.bvh" in err

    @pytest.mark.parametrize("argv,needle", [(["--size", "640"], "640x480"), (["--frames", "0"], ">= 1"),
                                             (["--noise", "snow"], "invalid choice"),
                                             (["--layout", "square"], "invalid choice")])
    def test_bad_values(self, tmp_path, capsys, argv, needle):
        assert needle in refuse([*argv, "--out", str(tmp_path / "t")], capsys)

    def test_layout_choices_are_the_generators(self):
        from drapecap.cli.synth import LAYOUTS
        from drapecap.sample_scenes.rig import LAYOUTS as GENERATOR_LAYOUTS

        assert LAYOUTS == tuple(GENERATOR_LAYOUTS)

    def test_out_required(self, capsys):
        assert "--out" in refuse(["--motion", "walk"], capsys)


class TestRun:
    def test_bvh_without_legs(self, tmp_path, capsys):
        pytest.importorskip("bpy")
        bvh = tmp_path / "torso.bvh"
        bvh.write_text(NO_LEGS)
        assert main(["synth", "--motion", f"bvh:{bvh}", "--out", str(tmp_path / "t")]) == 2
        err = capsys.readouterr().err
        assert "torso.bvh: BVH has no usable legs" in err and "LeftUpLeg" in err
        assert not (tmp_path / "t").exists()

    def test_unreadable_bvh(self, tmp_path, capsys):
        pytest.importorskip("bpy")
        bvh = tmp_path / "junk.bvh"
        bvh.write_bytes(b"\x00\x01garbage")
        assert main(["synth", "--motion", f"bvh:{bvh}", "--out", str(tmp_path / "t")]) == 2
        assert "junk.bvh: not a BVH file" in capsys.readouterr().err
        assert not (tmp_path / "t").exists()

    def test_existing_output_refused(self, tmp_path, capsys):
        (tmp_path / "t").mkdir()
        assert main(["synth", "--out", str(tmp_path / "t")]) == 2
        assert "already exists" in capsys.readouterr().err

    def test_small_take_with_progress(self, tmp_path, capsys):
        pytest.importorskip("bpy")
        out = tmp_path / "t"
        code = main(["synth", "--motion", "knee_up", "--frames", "2", "--size", "32x24", "--no-skirt",
                     "--noise", "corrupt", "--layout", "high", "--preroll", "2", "--out", str(out)])
        assert code == 0
        text = capsys.readouterr().out
        assert "[synth" in text and "rendered frame 3 (1/2)" in text and "take written" in text
        toml = (out / "take.toml").read_text()
        assert 'skirt = ""' in toml and 'noise = "corrupt"' in toml and 'camera_layout = "high"' in toml
        assert not (out / "truth" / "skirt_vertices.npz").exists()
        assert len(list((out / "footage" / "cam_03").glob("*.png"))) == 2
