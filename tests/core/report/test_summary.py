"""core/report/summary.py: untracked runs, wrapped errors, accuracy figures and lost frames, Markdown and JSON."""

from __future__ import annotations

import json

import numpy as np
import pytest

from drapecap.core.angles import ANGLE_COLUMNS
from drapecap.core.report.summary import (ReportError, accuracy, build_report, column_errors, report_markdown,
                                          untracked_runs, write_report)

FRAMES = np.arange(11, 31)  # 20 tracked frames


def truth_table(frames: np.ndarray) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(7)
    return {c: rng.uniform(-30, 60, frames.size) for c in ANGLE_COLUMNS}


def tracked_from(truth: dict[str, np.ndarray], rows: slice) -> dict[str, np.ndarray]:
    """Tracked = truth, knee_flexion_L off by 0, 1, ..., 19 deg, pelvis_x off by 2 cm, knee adduction unknown."""
    out = {c: v[rows].copy() for c, v in truth.items()}
    out["knee_flexion_L"] += np.arange(FRAMES.size, dtype=np.float64)
    out["pelvis_x"] -= 0.02
    out["knee_adduction_L"][:] = np.nan
    return out


class TestUntrackedRuns:
    def test_gaps(self):
        assert untracked_runs(np.array([1, 2, 5, 6, 9, 10])) == [[3, 4], [7, 8]]
        assert untracked_runs(np.array([4, 5, 6])) == []


class TestColumnErrors:
    def test_degrees_wrap_metres_do_not(self):
        assert np.allclose(column_errors([179.0, 10.0], [-179.0, 30.0], "pelvis_yaw"), [2.0, 20.0])
        assert np.allclose(column_errors([179.0], [-179.0], "pelvis_x"), [358.0])


class TestAccuracy:
    def test_figures_and_lost_frames(self):
        truth_frames = np.arange(1, 41)  # the truth covers more than the tracked frames
        truth = truth_table(truth_frames)
        angles = tracked_from(truth, slice(10, 30))
        acc = accuracy(FRAMES, angles, truth_frames, truth, "truth/angles.csv")
        knee = acc["columns"]["knee_flexion_L"]
        assert knee == {"unit": "deg", "mean": 9.5, "p95": pytest.approx(18.05), "max": 19.0, "worst_frame": 30}
        assert acc["columns"]["pelvis_x"]["unit"] == "m"
        assert acc["columns"]["pelvis_x"]["mean"] == pytest.approx(0.02)
        assert acc["columns"]["knee_flexion_R"]["max"] == 0.0
        assert "knee_adduction_L" not in acc["columns"] and "knee_adduction_R" in acc["columns"]
        assert acc["lost_frames"] == list(range(22, 31))  # errors 11..19 deg > 10
        assert acc["truth"] == "truth/angles.csv"

    def test_truth_must_hold_every_tracked_frame(self):
        truth_frames = np.arange(11, 25)
        with pytest.raises(ReportError, match=r"truth/angles\.csv: no truth for tracked frame\(s\) 25, 26, 27, 28"):
            accuracy(FRAMES, tracked_from(truth_table(FRAMES), slice(None)), truth_frames,
                     truth_table(truth_frames), "truth/angles.csv")


class TestBuildReport:
    def test_fields(self):
        frames = np.array([1, 2, 3, 6, 7])
        truth = truth_table(np.arange(1, 8))
        angles = {c: v[frames - 1] for c, v in truth.items()}
        r = build_report("walk", frames, angles, fps=60.0, truth=(np.arange(1, 8), truth), truth_source="t.csv",
                         confidence=np.array([0.9, 0.8, 0.7, 0.9, 1.0]), silhouette_iou=np.full(5, 0.85),
                         seconds_per_frame=1.5, files=["angles.png"])
        assert r["frames"] == {"count": 5, "first": 1, "last": 7, "untracked": [[4, 5]], "fps": 60.0}
        assert r["confidence"] == {"mean": pytest.approx(0.86), "min": 0.7}
        assert r["silhouette_iou"] == {"mean": pytest.approx(0.85), "min": 0.85}
        assert r["accuracy"]["lost_frames"] == [] and r["accuracy"]["columns"]["hip_flexion_R"]["max"] == 0.0
        assert r["seconds_per_frame"] == 1.5 and r["files"] == ["angles.png"]

    def test_without_truth_or_timing(self):
        r = build_report("walk", FRAMES, {})
        assert r["accuracy"] is None and r["confidence"] is None and r["seconds_per_frame"] is None
        text = report_markdown(r)
        assert "No ground truth given" in text and "| time per frame | not measured |" in text

    def test_bad_input(self):
        with pytest.raises(ReportError, match="take 'walk': no tracked frames"):
            build_report("walk", np.array([], dtype=int), {})
        with pytest.raises(ReportError, match="take 'walk': 3 confidence values for 20 frames"):
            build_report("walk", FRAMES, {}, confidence=np.ones(3))


class TestReportMarkdown:
    def test_tables(self):
        truth = truth_table(FRAMES)
        r = build_report("knee bend", FRAMES, tracked_from(truth, slice(None)), truth=(FRAMES, truth),
                         truth_source="truth/angles.csv", seconds_per_frame=2.25)
        text = report_markdown(r)
        assert text.startswith("# DrapeCap report: knee bend\n")
        assert "| tracked frames | 20 (11-30, no gaps) |" in text
        assert "| time per frame | 2.25 s |" in text
        assert "## Accuracy against `truth/angles.csv`" in text
        assert "| knee_flexion_L | 9.50 | 18.05 | 19.00 | deg | 30 |" in text
        assert "| pelvis_x | 0.020 | 0.020 | 0.020 | m |" in text
        assert "Lost frames (knee flexion error > 10 deg): 9 of 20: 22, 23, 24, 25, 26, 27, 28, 29, 30" in text


class TestWriteReport:
    def test_markdown_and_json_list_themselves(self, tmp_path):
        r = build_report("walk", FRAMES, {}, confidence=np.full(FRAMES.size, np.nan), files=["angles.png"])
        md, js = write_report(tmp_path, r)
        assert (md.name, js.name) == ("report.md", "report.json")
        data = json.loads(js.read_text())
        assert data["files"] == ["angles.png", "report.md", "report.json"]
        assert data["confidence"] is None and data["frames"]["count"] == 20
        assert "- `report.json`" in md.read_text()
        assert sorted(p.name for p in tmp_path.iterdir()) == ["report.json", "report.md"]

    def test_missing_folder(self, tmp_path):
        with pytest.raises(ReportError, match="folder does not exist"):
            write_report(tmp_path / "nope", build_report("walk", FRAMES, {}))
