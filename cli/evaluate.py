"""Accuracy tables of tracked takes against their ground truth (used by ``demo`` and bench/)."""

from __future__ import annotations

import os
import platform
import sys
from pathlib import Path

import numpy as np

COLUMNS = ("knee_flexion", "hip_flexion", "hip_abduction", "hip_internal_rotation", "ankle_dorsiflexion",
           "ankle_adduction", "ankle_inversion")
STAGES = ("read", "segment", "silhouette", "correspond", "solve", "drape", "total")


def evaluate_poses(subject, frames: list[int], poses: np.ndarray, truth_csv: Path) -> dict[str, float]:
    """Mean / p95 errors per joint angle and lost frames of (F, P) chain poses against ``angles.csv``."""
    from ..core.take import read_angles_csv
    from ..core.tracker.metrics import angle_errors, chain_angles_deg, summary

    truth_frames, truth = read_angles_csv(truth_csv)
    rows = np.searchsorted(truth_frames, frames)
    if np.any(rows >= len(truth_frames)) or np.any(truth_frames[np.minimum(rows, len(truth_frames) - 1)] != frames):
        raise ValueError(f"{truth_csv}: does not hold every tracked frame {frames[0]}-{frames[-1]}")
    return summary(angle_errors(chain_angles_deg(subject, poses), {k: v[rows] for k, v in truth.items()}))


def print_table(rows: dict[str, dict], stages: bool = True) -> None:
    """Markdown table: one row per take (with the skirt columns when a row has them)."""
    head = ["take", "frames"] + [f"{c} mean / p95 (deg)" for c in COLUMNS] + ["lost", "IoU", "s/frame"]
    if stages:
        head += [f"{s} s" for s in STAGES[:-1]]
    skirt = any("skirt_vertex_mm" in r for r in rows.values())
    if skirt:
        head += ["skirt vertex error (mm)", "skirt surface distance (mm)", "one draping mean / max (ms)"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for name, r in rows.items():
        cells = [name, str(r["frames"])] + [f"{r[c + '_mean']:.2f} / {r[c + '_p95']:.2f}" for c in COLUMNS] + \
                [f"{int(r['lost_frames'])}", f"{r.get('iou', float('nan')):.3f}", f"{r['t_total']:.2f}"]
        if stages:
            cells += [f"{r.get('t_' + s, float('nan')):.3f}" for s in STAGES[:-1]]
        if skirt:
            cells += [f"{r.get('skirt_vertex_mm', float('nan')):.1f}", f"{r.get('skirt_surface_mm', float('nan')):.1f}",
                      f"{r.get('drape_ms', float('nan')):.1f} / {r.get('drape_ms_max', float('nan')):.1f}"]
        print("| " + " | ".join(cells) + " |")
    print(f"\nmachine: {platform.machine()}, {os.cpu_count()} cores, Python {sys.version.split()[0]}", flush=True)
