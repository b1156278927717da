"""The short report of a tracked take: frames, accuracy against the truth, lost frames, confidence, timing, files.

``build_report`` returns a JSON-ready dict; ``report_markdown`` renders it; ``write_report`` writes both
(``report.md``, ``report.json``) atomically.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Iterable, Mapping

import numpy as np

from ..angles import ANGLE_COLUMNS, PELVIS_COLUMNS
from ..take.atomic import write_text_atomic
from ..tracker.metrics import LOST_KNEE_ERROR_DEG

METRE_COLUMNS = PELVIS_COLUMNS[:3]  # pelvis_x/y/z; every other column is in degrees
REPORT_FILES = ("report.md", "report.json")


class ReportError(ValueError):
    """Inputs of a report that do not fit together (names the truth file and the frames)."""


def untracked_runs(frames: np.ndarray) -> list[list[int]]:
    """[first, last] of every run of frames missing between the first and the last tracked frame."""
    frames = np.asarray(frames, dtype=np.int64)
    at = np.flatnonzero(np.diff(frames) > 1)
    return [[int(frames[i] + 1), int(frames[i + 1] - 1)] for i in at]


def column_errors(tracked: np.ndarray, truth: np.ndarray, column: str) -> np.ndarray:
    """(F,) absolute error of a column: metres for pelvis_x/y/z, else degrees wrapped to [0, 180]."""
    d = np.asarray(tracked, dtype=np.float64) - np.asarray(truth, dtype=np.float64)
    if column not in METRE_COLUMNS:
        d = (d + 180.0) % 360.0 - 180.0
    return np.abs(d)


def accuracy(frames: np.ndarray, angles: Mapping[str, np.ndarray], truth_frames: np.ndarray,
             truth: Mapping[str, np.ndarray], source: str) -> dict:
    """Per column mean / p95 / max error and worst frame, and the lost frames, against the truth.

    Columns are those of ANGLE_COLUMNS that both sides hold with finite values on every tracked frame
    (the chain has no knee adduction, for instance). Lost: either knee's flexion error above
    LOST_KNEE_ERROR_DEG. ReportError naming ``source`` when the truth lacks a tracked frame.
    """
    frames = np.asarray(frames, dtype=np.int64)
    truth_frames = np.asarray(truth_frames, dtype=np.int64)
    if truth_frames.size == 0:
        raise ReportError(f"{source}: no truth rows")
    rows = np.searchsorted(truth_frames, frames)
    found = (rows < truth_frames.size) & (truth_frames[np.minimum(rows, truth_frames.size - 1)] == frames)
    if not found.all():
        missing = frames[~found].tolist()
        shown = ", ".join(map(str, missing[:10])) + (", ..." if len(missing) > 10 else "")
        raise ReportError(f"{source}: no truth for tracked frame(s) {shown}")
    columns: dict[str, dict] = {}
    for c in ANGLE_COLUMNS:
        if c not in angles or c not in truth:
            continue
        mine, theirs = np.asarray(angles[c], dtype=np.float64), np.asarray(truth[c], dtype=np.float64)[rows]
        if not (np.all(np.isfinite(mine)) and np.all(np.isfinite(theirs))):
            continue
        e = column_errors(mine, theirs, c)
        columns[c] = {"unit": "m" if c in METRE_COLUMNS else "deg", "mean": float(e.mean()),
                      "p95": float(np.percentile(e, 95)), "max": float(e.max()), "worst_frame": int(frames[e.argmax()])}
    knees = [c for c in ("knee_flexion_L", "knee_flexion_R") if c in columns]
    if knees:
        knee = np.max([column_errors(angles[c], np.asarray(truth[c])[rows], c) for c in knees], axis=0)
        lost = frames[knee > LOST_KNEE_ERROR_DEG].tolist()
    else:
        lost = []
    return {"truth": source, "columns": columns, "lost_frames": [int(f) for f in lost],
            "lost_knee_error_deg": LOST_KNEE_ERROR_DEG}


def _stats(values: np.ndarray | None) -> dict | None:
    if values is None:
        return None
    v = np.asarray(values, dtype=np.float64)
    v = v[np.isfinite(v)]
    return {"mean": float(v.mean()), "min": float(v.min())} if v.size else None


def build_report(take_name: str, frames: np.ndarray, angles: Mapping[str, np.ndarray], *, fps: float | None = None,
                 truth: tuple[np.ndarray, Mapping[str, np.ndarray]] | None = None, truth_source: str = "truth",
                 confidence: np.ndarray | None = None, silhouette_iou: np.ndarray | None = None,
                 seconds_per_frame: float | None = None, files: Iterable[str] = ()) -> dict:
    """The report as a JSON-ready dict.

    Args:
        frames: (F,) tracked frame numbers, increasing.
        angles: column -> (F,) tracked values (degrees; pelvis_x/y/z metres), e.g. chain_angle_table.
        truth: truth frames (T,) and column -> (T,) (read_angles_csv); ``truth_source`` names it in messages.
        confidence, silhouette_iou: (F,) per tracked frame (the tracker's keyed properties), or None.
        seconds_per_frame: tracking time per frame if known.
        files: names of the files written with the report (the report's own files are added on writing).
    """
    frames = np.asarray(frames, dtype=np.int64).reshape(-1)
    if frames.size == 0:
        raise ReportError(f"take '{take_name}': no tracked frames to report")
    if np.any(np.diff(frames) <= 0):
        raise ReportError(f"take '{take_name}': tracked frame numbers must increase")
    for name, v in (("confidence", confidence), ("silhouette IoU", silhouette_iou)):
        if v is not None and np.asarray(v).size != frames.size:
            raise ReportError(f"take '{take_name}': {np.asarray(v).size} {name} values for {frames.size} frames")
    return {
        "take": take_name,
        "frames": {"count": int(frames.size), "first": int(frames[0]), "last": int(frames[-1]),
                   "untracked": untracked_runs(frames), "fps": None if fps is None else float(fps)},
        "accuracy": None if truth is None else accuracy(frames, angles, truth[0], truth[1], truth_source),
        "confidence": _stats(confidence),
        "silhouette_iou": _stats(silhouette_iou),
        "seconds_per_frame": None if seconds_per_frame is None else float(seconds_per_frame),
        "files": list(files),
    }


def _num(x: float | None, digits: int) -> str:
    return "n/a" if x is None or not math.isfinite(x) else f"{x:.{digits}f}"


def report_markdown(report: Mapping) -> str:
    """The report as Markdown: a facts table, the accuracy table and lost frames (when there is truth), the files."""
    f = report["frames"]
    gaps = f["untracked"]
    span = f"{f['first']}-{f['last']}" + (f", untracked: {', '.join(f'{a}-{b}' if a != b else str(a) for a, b in gaps)}"
                                          if gaps else ", no gaps")
    lines = [f"# DrapeCap report: {report['take']}", "", "| | |", "|---|---|",
             f"| tracked frames | {f['count']} ({span}) |"]
    if f["fps"] is not None:
        lines.append(f"| frame rate | {f['fps']:g} fps |")
    for key, label in (("confidence", "confidence"), ("silhouette_iou", "silhouette IoU")):
        s = report[key]
        lines.append(f"| mean {label} | " + ("n/a |" if s is None else f"{s['mean']:.3f} (min {s['min']:.3f}) |"))
    lines.append(f"| time per frame | {_num(report['seconds_per_frame'], 2)} s |" if report["seconds_per_frame"]
                 is not None else "| time per frame | not measured |")
    acc = report["accuracy"]
    lines.append("")
    if acc is None:
        lines += ["No ground truth given: no accuracy figures.", ""]
    else:
        lines += [f"## Accuracy against `{acc['truth']}`", "", "| column | mean | p95 | max | unit | worst frame |",
                  "|---|---:|---:|---:|---|---:|"]
        for c, e in acc["columns"].items():
            d = 3 if e["unit"] == "m" else 2
            lines.append(f"| {c} | {e['mean']:.{d}f} | {e['p95']:.{d}f} | {e['max']:.{d}f} | {e['unit']} | "
                         f"{e['worst_frame']} |")
        lost = acc["lost_frames"]
        lines += ["", f"Lost frames (knee flexion error > {acc['lost_knee_error_deg']:g} deg): {len(lost)} of "
                      f"{f['count']}" + (": " + ", ".join(map(str, lost)) if lost else ""), ""]
    if report["files"]:
        lines += ["## Files", ""] + [f"- `{name}`" for name in report["files"]] + [""]
    return "\n".join(lines)


def _json_ready(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _json_ready(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json_ready(v) for v in x]
    return x


def write_report(folder: Path | str, report: Mapping) -> list[Path]:
    """Write ``report.md`` and ``report.json`` into ``folder`` (which must exist), both listing themselves
    among the files; returns their paths."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ReportError(f"{folder}: folder does not exist")
    full = dict(report)
    full["files"] = list(report["files"]) + [n for n in REPORT_FILES if n not in report["files"]]
    paths = [folder / n for n in REPORT_FILES]
    write_text_atomic(paths[0], report_markdown(full))
    write_text_atomic(paths[1], json.dumps(_json_ready(full), indent=1, allow_nan=False) + "\n")
    return paths
