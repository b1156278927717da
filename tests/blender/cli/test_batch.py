"""``python -m drapecap batch`` end to end (issue 6's batch must-show).

Three tiny takes (2 frames, 160x120, no skirt), ``b_broken`` without cam_03's footage folder. The batch is
run as a subprocess and killed (SIGKILL) once ``a_walk`` is done, ``b_broken`` has failed and ``c_walk``'s
tracking has started; the rerun completes ``c_walk``; a third run skips both good takes. The tracker runs
with ``--start-from-armature --icp-iterations 2``: the batch machinery is under test here, not the
tracker's accuracy (tests/blender/operators/test_track.py), and the first-frame search would cost ~30 s
per take.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

bpy = pytest.importorskip("bpy")

from drapecap.cli.batch_steps import STEPS  # noqa: E402
from drapecap.core.bvh import read_bvh  # noqa: E402
from drapecap.core.take import read_angles_csv  # noqa: E402

FAST = ["--start-from-armature", "--icp-iterations", "2"]
GOOD = ("a_walk", "c_walk")
KILL_WHEN = "  c_walk | drapecap batch: tracking frames"
TIMEOUT_S = 240


@dataclass
class Run:
    returncode: int
    stdout: str
    seconds: float


@dataclass
class Runs:
    out: Path
    killed: Run
    after_kill: list[str]
    worker_pid: int
    worker_gone: bool
    rerun: Run
    third: Run
    blend_mtime_after_rerun: dict[str, float]
    blend_mtime_after_third: dict[str, float]


def batch_argv(takes: Path, out: Path) -> list[str]:
    return [sys.executable, "-m", "drapecap", "batch", str(takes), "--out", str(out), *FAST]


def run_batch(takes: Path, out: Path) -> Run:
    start = time.perf_counter()
    p = subprocess.run(batch_argv(takes, out), capture_output=True, text=True, timeout=TIMEOUT_S)
    print(p.stdout[-4000:], p.stderr[-2000:])
    return Run(p.returncode, p.stdout, time.perf_counter() - start)


def process_gone(pid: int, wait_s: float = 15.0) -> bool:
    """True once ``pid`` no longer runs (exited, or a zombie nobody reaped yet)."""
    deadline = time.monotonic() + wait_s
    while time.monotonic() < deadline:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except (FileNotFoundError, ProcessLookupError):
            return True
        if state in ("Z", "X"):
            return True
        time.sleep(0.2)
    return False


def kill_during(takes: Path, out: Path) -> tuple[Run, int]:
    """Run the batch and SIGKILL it when ``KILL_WHEN`` is printed; (its output, the running worker's pid)."""
    start = time.perf_counter()
    proc = subprocess.Popen(batch_argv(takes, out), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines, worker = [], 0
    try:
        for line in proc.stdout:
            lines.append(line)
            if line.startswith("  c_walk | worker pid "):
                worker = int(line.split()[4].rstrip(":"))
            if line.startswith(KILL_WHEN):
                os.kill(proc.pid, signal.SIGKILL)
                break
            if time.perf_counter() - start > TIMEOUT_S:
                break
    finally:
        proc.kill()
        proc.wait()
        proc.stdout.close()
    print("".join(lines)[-4000:])
    return Run(proc.returncode, "".join(lines), time.perf_counter() - start), worker


def blend_mtimes(out: Path) -> dict[str, float]:
    return {t: (out / t / "tracked.blend").stat().st_mtime for t in GOOD if (out / t / "tracked.blend").exists()}


@pytest.fixture(scope="module")
def runs(tmp_path_factory, registered) -> Runs:
    from drapecap.sample_scenes import generate_tiny_take

    root = tmp_path_factory.mktemp("batch")
    takes = root / "takes"
    for name in ("a_walk", "b_broken", "c_walk"):
        generate_tiny_take(takes / name, motion="walk", frames=2, size=(160, 120), skirt=False, distortion=False,
                           preroll=12)
    shutil.rmtree(takes / "b_broken" / "footage" / "cam_03")
    out = root / "out"
    killed, worker = kill_during(takes, out)
    after_kill = sorted(p.name for p in out.iterdir())
    gone = process_gone(worker) if worker else False
    rerun = run_batch(takes, out)
    mtimes = blend_mtimes(out)
    third = run_batch(takes, out)
    print(f"killed run {killed.seconds:.1f} s, rerun {rerun.seconds:.1f} s, third run {third.seconds:.1f} s")
    return Runs(out, killed, after_kill, worker, gone, rerun, third, mtimes, blend_mtimes(out))


def summary_row(stdout: str, take: str) -> str:
    rows = [ln for ln in stdout.splitlines() if ln.split()[:1] == [take]]
    assert rows, stdout[-2000:]
    return rows[-1]


class TestKilledBatch:
    def test_killed_mid_take(self, runs):
        assert runs.killed.returncode == -signal.SIGKILL
        assert "batch: [1/3] a_walk: done in" in runs.killed.stdout
        assert "batch: [2/3] b_broken: FAILED" in runs.killed.stdout  # did not stop the batch
        assert "batch: [3/3] c_walk: started" in runs.killed.stdout

    def test_finished_take_kept_unfinished_one_partial(self, runs):
        assert runs.after_kill == [".c_walk.partial", "a_walk", "b_broken.failed"]

    def test_worker_stops_with_the_batch(self, runs):
        assert runs.worker_pid > 0 and runs.worker_gone


class TestRerun:
    def test_exit_status_nonzero_summary(self, runs):
        assert runs.rerun.returncode == 1
        assert "3 takes: 1 done, 1 skipped, 1 failed" in runs.rerun.stdout

    def test_finished_take_skipped_killed_one_completed(self, runs):
        assert "batch: [1/3] a_walk: skipped: already done" in runs.rerun.stdout
        assert "a_walk | worker pid" not in runs.rerun.stdout
        assert summary_row(runs.rerun.stdout, "c_walk").split()[1:3] == ["done", "2"]

    def test_broken_take_reported_naming_the_camera(self, runs):
        row = summary_row(runs.rerun.stdout, "b_broken")
        assert row.split()[1] == "FAILED"
        assert row.rstrip().endswith("b_broken/footage/cam_03: footage does not exist"), row
        log = (runs.out / "b_broken.failed" / "log.txt").read_text()
        assert "footage/cam_03: footage does not exist" in log and "FAILED after" in log

    def test_no_partial_folder_left(self, runs):
        assert sorted(p.name for p in runs.out.iterdir()) == ["a_walk", "b_broken.failed", "c_walk", "summary.txt"]

    @pytest.mark.parametrize("take", GOOD)
    def test_good_takes_have_all_outputs(self, runs, take):
        folder = runs.out / take
        marker = json.loads((folder / "done.json").read_text())
        assert marker["frames"] == [13, 14]
        assert marker["settings"]["icp_iterations"] == 2 and marker["settings"]["start_from_armature"]
        for name in ("tracked.blend", "motion.bvh", "angles.csv", "log.txt", "done.json"):
            assert name in marker["outputs"] and (folder / name).is_file(), name
        for step in STEPS:
            assert marker["steps"][step.name] == "done", step.name
            assert all((folder / p).exists() for p in step.outputs), step.name
        frames, _ = read_angles_csv(folder / "angles.csv")
        assert list(frames) == [13, 14]
        assert read_bvh(folder / "motion.bvh").motion.shape[0] == 2

    @pytest.mark.parametrize("take", GOOD)
    def test_log_has_a_line_per_frame(self, runs, take):
        log = (runs.out / take / "log.txt").read_text()
        assert "drapecap: frame 13: IoU" in log and "drapecap: frame 14: IoU" in log
        assert log.rstrip().splitlines()[-1].startswith(f"batch: [3/3] {take}: done in"
                                                        if take == "c_walk" else f"batch: [1/3] {take}: done in")


class TestThirdRun:
    def test_both_finished_takes_skipped(self, runs):
        for take in GOOD:
            assert f"{take}: skipped: already done" in runs.third.stdout
            assert f"{take} | worker pid" not in runs.third.stdout
        assert runs.blend_mtime_after_third == runs.blend_mtime_after_rerun and len(runs.blend_mtime_after_third) == 2

    def test_still_fails_for_the_broken_take(self, runs):
        assert runs.third.returncode == 1
        assert "3 takes: 0 done, 2 skipped, 1 failed" in runs.third.stdout
