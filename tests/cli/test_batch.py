"""cli/batch.py without Blender: finding takes, the done marker, failure reasons, the worker's command line,
streaming a child's output, publishing folders atomically, the summary."""

from __future__ import annotations

import argparse
import io
import json
import sys
import types
from pathlib import Path

import pytest

from drapecap.cli import batch
from drapecap.cli.batch import (DONE_FILE, BatchError, BatchSettings, TakePaths, TakeResult, failure_reason,
                                find_takes, needs_run, run_child, settings_from_args, summary_table,
                                worker_command)
from drapecap.cli.batch_steps import STEP_NAMES


def make_take(folder: Path) -> Path:
    folder.mkdir(parents=True)
    (folder / "take.toml").write_text("format = 'drapecap-take'\n", encoding="utf-8")
    return folder


def parse(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    batch.add_arguments(parser)
    return parser.parse_args(argv)


class TestFindTakes:
    def test_take_folders_sorted_others_ignored(self, tmp_path):
        b, a = make_take(tmp_path / "b"), make_take(tmp_path / "a")
        make_take(tmp_path / ".hidden")
        (tmp_path / "no_manifest").mkdir()
        (tmp_path / "file.txt").write_text("x")
        assert find_takes(tmp_path) == [a.resolve(), b.resolve()]

    def test_a_take_folder_is_a_batch_of_one(self, tmp_path):
        take = make_take(tmp_path / "walk")
        assert find_takes(take) == [take.resolve()]

    def test_no_takes_names_the_folder(self, tmp_path):
        (tmp_path / "empty").mkdir()
        with pytest.raises(BatchError, match=r"empty: no take folders \(subfolders with take.toml\)"):
            find_takes(tmp_path / "empty")
        with pytest.raises(BatchError, match="missing: no such folder"):
            find_takes(tmp_path / "missing")


class TestSettingsFromArgs:
    def test_round_trip_through_worker_options(self, tmp_path):
        s = BatchSettings(frames="3:9", no_cloth=True, no_segmentation=True, start_from_armature=True,
                          icp_iterations=4, ring_coupling=5, bone_map=str(tmp_path / "map.json"), filter_hz=6.5,
                          skip=("fbx", "overlays"))
        assert settings_from_args(parse(["takes", "--out", "o", *s.argv()])) == s

    def test_defaults_give_no_options(self):
        assert BatchSettings().argv() == []
        assert settings_from_args(parse(["takes", "--out", "o"])) == BatchSettings()

    def test_bad_options_named(self):
        with pytest.raises(BatchError, match=r"--frames '3-9': expected A:B"):
            settings_from_args(parse(["t", "--out", "o", "--frames", "3-9"]))
        with pytest.raises(BatchError, match=r"unknown step\(s\) fbxx \(steps: track, filter"):
            settings_from_args(parse(["t", "--out", "o", "--skip", "bvh,fbxx"]))
        with pytest.raises(BatchError, match="--skip track"):
            settings_from_args(parse(["t", "--out", "o", "--skip", "track"]))
        with pytest.raises(BatchError, match="--ring-coupling -1: expected 0"):
            settings_from_args(parse(["t", "--out", "o", "--ring-coupling", "-1"]))


class TestNeedsRun:
    def test_new_done_changed_forced(self, tmp_path):
        final = tmp_path / "walk"
        s = BatchSettings(icp_iterations=3)
        assert needs_run(final, s, force=False) == (True, "not done yet")
        final.mkdir()
        (final / DONE_FILE).write_text(json.dumps({"settings": s.as_dict(), "finished": "then"}))
        run, why = needs_run(final, s, force=False)
        assert not run and why.startswith("already done") and "then" in why
        assert needs_run(final, s, force=True) == (True, "--force")
        run, why = needs_run(final, BatchSettings(icp_iterations=4), force=False)
        assert run and why.startswith("done with other settings") and "'icp_iterations': 3" in why

    def test_unreadable_marker_is_not_done(self, tmp_path):
        (tmp_path / DONE_FILE).write_text("{truncated")
        assert needs_run(tmp_path, BatchSettings(), force=False) == (True, "not done yet")


class TestFailureReason:
    def test_last_drapecap_line_without_prefixes(self):
        lines = ["Traceback ...", "drapecap: Error: /t/footage/cam_03: footage does not exist", "noise"]
        assert failure_reason(lines, 1) == "/t/footage/cam_03: footage does not exist"
        assert failure_reason(["drapecap batch: step fbx: motion.fbx not written"], 1) == \
            "step fbx: motion.fbx not written"

    def test_other_lines_signal_timeout_status(self):
        assert failure_reason(["", "ValueError: bad", " "], 1) == "ValueError: bad"
        assert failure_reason([], -9) == "worker killed by signal 9"
        assert failure_reason(["drapecap: x"], -11) == "worker killed by signal 11 (x)"
        assert failure_reason([], -9, timed_out=30.0) == "timed out after 30 s"
        assert failure_reason([], 3) == "worker exited with status 3"


class TestWorkerCommand:
    def test_python_module(self, tmp_path, monkeypatch):
        monkeypatch.delitem(sys.modules, "bpy", raising=False)
        argv, env = worker_command(tmp_path / "walk", tmp_path / ".walk.partial", BatchSettings(icp_iterations=2))
        assert argv == [sys.executable, "-m", "drapecap", "batch", str(tmp_path / "walk"), "--out",
                        str(tmp_path / ".walk.partial"), "--worker", "--icp-iterations", "2"]
        assert env["PYTHONUNBUFFERED"] == "1"
        first = Path(env["PYTHONPATH"].split(":")[0])
        assert (first / "drapecap" / "cli" / "batch.py").is_file()

    def test_inside_blender_the_binary(self, tmp_path, monkeypatch):
        fake = types.SimpleNamespace(app=types.SimpleNamespace(binary_path="/opt/blender/blender"))
        monkeypatch.setitem(sys.modules, "bpy", fake)
        argv, _ = worker_command(tmp_path / "walk", tmp_path / "o", BatchSettings())
        assert argv[:6] == ["/opt/blender/blender", "-b", "--command", "drapecap", "batch", str(tmp_path / "walk")]


class TestRunChild:
    SCRIPT = ("import sys; print('drapecap: frame 7: IoU 0.9'); print('drapecap: frame 8: IoU 0.8');"
              "print('drapecap: Error: cam_02: bad', file=sys.stderr); sys.exit(3)")

    def test_lines_logged_frames_counted_stderr_kept(self, capsys):
        log = io.StringIO()
        rc, errors, timed_out = run_child([sys.executable, "-c", self.SCRIPT], None, log, "w | ", 2)
        assert (rc, errors, timed_out) == (3, ["drapecap: Error: cam_02: bad"], 0.0)
        text = log.getvalue()
        assert "drapecap: frame 7: IoU 0.9\n" in text and "drapecap: Error: cam_02: bad\n" in text
        assert text.startswith("worker pid ")
        out = capsys.readouterr().out
        assert "w | [1/2] drapecap: frame 7" in out and "w | [2/2] drapecap: frame 8" in out

    def test_timeout_kills(self):
        rc, _, timed_out = run_child([sys.executable, "-c", "import time; time.sleep(30)"], None, io.StringIO(),
                                     "", 1, timeout=0.5)
        assert rc < 0 and timed_out == 0.5


class TestPublish:
    def test_partial_replaces_final_and_failed(self, tmp_path):
        paths = TakePaths(tmp_path / "walk")
        assert (paths.partial.name, paths.old.name, paths.failed.name) == (".walk.partial", ".walk.old",
                                                                           "walk.failed")
        for folder, text in ((paths.final, "old"), (paths.partial, "new"), (paths.failed, "log")):
            folder.mkdir()
            (folder / "f.txt").write_text(text)
        batch._publish(paths)
        assert (paths.final / "f.txt").read_text() == "new"
        assert not paths.partial.exists() and not paths.old.exists() and not paths.failed.exists()

    def test_leftovers_cleared_complete_folder_restored(self, tmp_path):
        paths = TakePaths(tmp_path / "walk")
        paths.partial.mkdir()
        paths.old.mkdir()
        (paths.old / DONE_FILE).write_text("{}")
        batch.clear_leftovers(paths)  # killed between moving the old folder aside and the rename
        assert not paths.partial.exists() and not paths.old.exists()
        assert (paths.final / DONE_FILE).is_file()

    def test_failed_take_keeps_its_log(self, tmp_path):
        paths = TakePaths(tmp_path / "walk")
        paths.partial.mkdir()
        (paths.partial / "log.txt").write_text("why")
        batch._publish_failed(paths)
        assert (paths.failed / "log.txt").read_text() == "why" and not paths.partial.exists()


class TestSummaryTable:
    def test_rows_and_counts(self):
        table = summary_table([TakeResult("walk", "done", 12.34, 3, log="/o/walk/log.txt"),
                               TakeResult("dance", "skipped", log="/o/dance/log.txt"),
                               TakeResult("broken", "FAILED", 1.5, reason="footage/cam_03: missing")])
        lines = table.splitlines()
        assert lines[0].split() == ["take", "status", "frames", "seconds", "reason", "/", "log"]
        assert lines[1].split() == ["walk", "done", "3", "12.3", "/o/walk/log.txt"]
        assert lines[2].split() == ["dance", "skipped", "-", "-", "/o/dance/log.txt"]
        assert lines[3].split() == ["broken", "FAILED", "-", "1.5", "footage/cam_03:", "missing"]
        assert lines[4] == "3 takes: 1 done, 1 skipped, 1 failed"


class TestSteps:
    def test_names_in_pipeline_order(self):
        assert STEP_NAMES == ("track", "filter", "blend", "bvh", "angles", "fbx", "report", "overlays")


FAKE_WORKER = r"""
import json, sys
from pathlib import Path
take, out = Path(sys.argv[1]), Path(sys.argv[2])
with open(take.parent / "calls.txt", "a") as f:
    f.write(take.name + "\n")
print("drapecap: frame 1: IoU 0.9", flush=True)
if "bad" in take.name:
    print("drapecap: Error: " + str(take / "footage" / "cam_02") + ": footage does not exist", file=sys.stderr)
    sys.exit(1)
(out / "tracked.blend").write_text("blend")
(out / ".steps.json").write_text(json.dumps({"steps": {"track": "done"}, "frames": [1, 2]}))
"""


def write_take(folder: Path) -> Path:
    from drapecap.core.take import CameraFootage, TakeManifest, dumps_manifest

    folder.mkdir(parents=True)
    m = TakeManifest(name=folder.name, fps=30.0, frame_start=1, frame_end=2, calibration="c.toml",
                     subject="s.blend", armature="arm", body="body",
                     cameras={"cam_01": CameraFootage("footage/cam_01/{frame:06d}.png")})
    (folder / "take.toml").write_text(dumps_manifest(m), encoding="utf-8")
    return folder


@pytest.fixture
def fake_worker(monkeypatch):
    """The batch with a stand-in worker (a few lines of Python instead of Blender)."""
    monkeypatch.setattr(batch, "worker_command",
                        lambda take, out, settings: ([sys.executable, "-c", FAKE_WORKER, str(take), str(out)], None))


def calls(takes: Path) -> list[str]:
    path = takes / "calls.txt"
    return path.read_text().split() if path.exists() else []


class TestRunBatch:
    def test_failure_does_not_stop_the_others(self, tmp_path, fake_worker):
        takes, out = tmp_path / "takes", tmp_path / "out"
        for name in ("a", "b_bad", "c"):
            write_take(takes / name)
        results = batch.run_batch(takes, out, BatchSettings())
        assert [(r.name, r.status) for r in results] == [("a", "done"), ("b_bad", "FAILED"), ("c", "done")]
        assert results[1].reason == f"{takes.resolve() / 'b_bad' / 'footage' / 'cam_02'}: footage does not exist"
        assert sorted(p.name for p in out.iterdir()) == ["a", "b_bad.failed", "c", "summary.txt"]
        marker = json.loads((out / "a" / DONE_FILE).read_text())
        assert marker["outputs"] == ["log.txt", "tracked.blend", DONE_FILE]
        assert marker["steps"] == {"track": "done"} and marker["settings"] == BatchSettings().as_dict()
        assert "drapecap: frame 1: IoU 0.9" in (out / "a" / "log.txt").read_text()
        assert "footage does not exist" in (out / "b_bad.failed" / "log.txt").read_text()
        assert (out / "summary.txt").read_text().splitlines()[-1] == "3 takes: 2 done, 0 skipped, 1 failed"

    def test_rerun_skips_force_and_new_settings_rerun(self, tmp_path, fake_worker):
        takes, out = tmp_path / "takes", tmp_path / "out"
        write_take(takes / "a")
        batch.run_batch(takes, out, BatchSettings())
        [skipped] = batch.run_batch(takes, out, BatchSettings())
        assert (skipped.status, skipped.frames, skipped.log) == ("skipped", 2, str(out / "a" / "log.txt"))
        assert calls(takes) == ["a"]
        assert [r.status for r in batch.run_batch(takes, out, BatchSettings(), force=True)] == ["done"]
        assert [r.status for r in batch.run_batch(takes, out, BatchSettings(filter_hz=6.0))] == ["done"]
        assert calls(takes) == ["a", "a", "a"]
        assert json.loads((out / "a" / DONE_FILE).read_text())["settings"]["filter_hz"] == 6.0
        assert sorted(p.name for p in out.iterdir()) == ["a", "summary.txt"]

    def test_left_partial_removed_and_take_run(self, tmp_path, fake_worker):
        takes, out = tmp_path / "takes", tmp_path / "out"
        write_take(takes / "a")
        (out / ".a.partial").mkdir(parents=True)
        (out / ".a.partial" / "tracked.blend").write_text("half")
        assert [r.status for r in batch.run_batch(takes, out, BatchSettings())] == ["done"]
        assert (out / "a" / "tracked.blend").read_text() == "blend" and not (out / ".a.partial").exists()

    def test_output_folder_must_not_be_the_takes_folder(self, tmp_path, fake_worker):
        takes = tmp_path / "takes"
        write_take(takes / "a")
        for folder in (takes, takes / "a"):  # a batch of takes, and a batch of one take
            with pytest.raises(BatchError, match="the output folder of take a would be the take folder itself"):
                batch.run_batch(folder, takes, BatchSettings())
        assert (takes / "a" / "take.toml").is_file() and calls(takes) == []

    def test_bad_manifest_fails_naming_file_and_field(self, tmp_path, fake_worker):
        takes, out = tmp_path / "takes", tmp_path / "out"
        (takes / "a").mkdir(parents=True)
        (takes / "a" / "take.toml").write_text('format = "drapecap-take"\nversion = 1\n')
        [result] = batch.run_batch(takes, out, BatchSettings())
        assert result.status == "FAILED" and calls(takes) == []
        assert result.reason == f"{takes.resolve() / 'a' / 'take.toml'}: cameras: missing or empty: a take needs " \
                                "at least one camera"
        assert result.reason in (out / "a.failed" / "log.txt").read_text()


class TestRun:
    def test_exit_status(self, tmp_path, fake_worker, capsys):
        takes = tmp_path / "takes"
        write_take(takes / "a")
        args = parse([str(takes), "--out", str(tmp_path / "out")])
        assert batch.run(args) == 0
        write_take(takes / "b_bad")
        assert batch.run(args) == 1
        assert batch.run(parse([str(tmp_path / "none"), "--out", str(tmp_path / "out")])) == 2
        assert "none: no such folder" in capsys.readouterr().err
