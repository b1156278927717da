"""cli/batch_steps.py in this process: the per-take pipeline on a tiny take, skipped and failing steps."""

from __future__ import annotations

import json

import pytest

bpy = pytest.importorskip("bpy")

from drapecap.cli.batch import BatchSettings  # noqa: E402
from drapecap.cli.batch_steps import STEPS_FILE, Step, StepError, TakeJob, run_steps  # noqa: E402
from drapecap.core.take import read_angles_csv  # noqa: E402


@pytest.fixture(scope="module")
def take(tmp_path_factory, registered):
    from drapecap.sample_scenes import generate_tiny_take

    return generate_tiny_take(tmp_path_factory.mktemp("steps") / "walk", motion="walk", frames=2, size=(160, 120),
                              skirt=False, distortion=False, preroll=12)


def job(take, out, **settings) -> TakeJob:
    out.mkdir()
    return TakeJob(take=take, out=out, settings=BatchSettings(**settings).as_dict())


class TestRunSteps:
    def test_pipeline_with_filter_and_skipped_steps(self, take, tmp_path):
        j = job(take, tmp_path / "out", start_from_armature=True, icp_iterations=2, filter_hz=6.0,
                skip=("fbx", "overlays"))
        status = run_steps(j)
        assert j.frames == (13, 14) and j.seconds_per_frame > 0
        assert status["fbx"] == status["overlays"] == "skipped: --skip"
        assert status["track"] == status["filter"] == status["blend"] == status["bvh"] == status["angles"] == "done"
        assert not (j.out / "motion.fbx").exists() and not (j.out / "overlays").exists()
        frames, _ = read_angles_csv(j.out / "angles.csv")
        assert list(frames) == [13, 14]
        assert json.loads((j.out / STEPS_FILE).read_text()) == {"steps": status, "frames": [13, 14]}

    def test_missing_output_fails_the_step(self, take, tmp_path):
        j = job(take, tmp_path / "out")
        steps = (Step("writes", ("a.txt",), lambda jb: (jb.out / "a.txt").write_text("a") and None),
                 Step("forgets", ("b.txt",), lambda _job: None))
        with pytest.raises(StepError, match=rf"step forgets: b.txt not written to {j.out}"):
            run_steps(j, steps)
        assert not (j.out / STEPS_FILE).exists()
