"""The angle plot (PNG) and the short report (Markdown, JSON) of a tracked armature.

The angles are the chain's on every tracked frame (``angle_table.tracked_angle_table``, as the angles CSV),
the confidence and silhouette IoU the tracker's keyed properties; the truth angles CSV is optional.
"""

from __future__ import annotations

from pathlib import Path

import bpy
import numpy as np

from ..core.report import PlotError, ReportError, build_report, plot_angles, write_report
from ..core.rig.errors import RigError
from ..core.take import read_angles_csv
from ..core.take.errors import TakeError
from . import custom_properties as props
from .angle_table import tracked_angle_table
from .animation import find_armature, keyed_values, scene_fps
from .jobs import Report, UserError, silent, user_errors

PLOT_NAME = "angles.png"


def _output_folder(directory: str) -> Path:
    if not directory:
        raise UserError("no output folder given")
    folder = Path(bpy.path.abspath(directory))
    if folder.exists() and not folder.is_dir():
        raise UserError(f"{folder}: exists and is not a folder")
    if not folder.parent.is_dir():
        raise UserError(f"{folder}: folder {folder.parent} does not exist")
    return folder


def export_report(context, armature: str, directory: str, truth_csv: str = "", bone_map: str = "",
                  take_name: str = "", seconds_per_frame: float = 0.0, report: Report = silent) -> Path:
    """Write angles.png, report.md and report.json of the tracked armature into ``directory``; returns the folder.

    Args:
        armature: the tracked armature's name (empty: the active object).
        directory: the output folder ("//" relative to the .blend), created if only it is missing.
        truth_csv: an optional ground-truth angles CSV (a take's truth/angles.csv).
        bone_map: JSON {role: bone} file for rigs whose bone names are not recognised.
        take_name: the name in the title (empty: the armature's name).
        seconds_per_frame: the tracking time per frame in seconds (0: not measured).

    Raises:
        UserError, nothing written, on bad input.
    """
    with user_errors(RigError, OSError, TakeError, ReportError, PlotError):
        arm = find_armature(context, armature)
        folder = _output_folder(directory)
        truth, source = None, None
        if truth_csv:
            source = bpy.path.abspath(truth_csv)
            truth = read_angles_csv(source)
        frames, angles = tracked_angle_table(context, arm, bone_map)
        error = keyed_values(arm, props.SILHOUETTE_ERROR, frames)
        name = take_name or arm.name
        fps = scene_fps(context.scene)
        summary = build_report(name, np.array(frames), angles, fps=fps, truth=truth, truth_source=source or "truth",
                               confidence=keyed_values(arm, props.CONFIDENCE, frames),
                               silhouette_iou=None if error is None else 1.0 - error,
                               seconds_per_frame=seconds_per_frame or None, files=[PLOT_NAME])
        folder.mkdir(exist_ok=True)
        plot_angles(folder / PLOT_NAME, np.array(frames), angles, name, truth=truth, fps=fps)
        write_report(folder, summary)
    acc = summary["accuracy"]
    lost = "" if acc is None else f"; {len(acc['lost_frames'])} lost frame(s) against the truth"
    report("INFO", f"wrote {PLOT_NAME}, report.md and report.json into {folder} ({len(frames)} tracked frames{lost})")
    return folder
