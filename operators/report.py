"""``drapecap.export_report``: the angle plot (PNG) and the short report (Markdown, JSON) of a tracked armature.

The angles are the chain's on every tracked frame (``chain_angle_table``, as the angles CSV), the
confidence and silhouette IoU the tracker's keyed properties; the truth angles CSV is optional.
"""

from __future__ import annotations

from pathlib import Path

import bpy
import numpy as np

from ..core.report import PlotError, ReportError, build_report, plot_angles, write_report
from ..core.take import read_angles_csv
from ..core.take.errors import TakeError
from .results import ResultsError, _armature, _ResultsOperator, action_fcurves, scene_fps, tracked_angle_table
from .track import PROP_CONFIDENCE, PROP_ERROR

PLOT_NAME = "angles.png"


def keyed_values(obj: bpy.types.Object, prop: str, frames: list[int]) -> np.ndarray | None:
    """(F,) values of the custom property ``prop``'s F-curve on ``frames``, or None when it is not animated."""
    path = f'["{prop}"]'
    fc = next((fc for fc in action_fcurves(obj) if fc.data_path == path), None)
    return None if fc is None else np.array([fc.evaluate(f) for f in frames])


def _output_folder(directory: str) -> Path:
    if not directory:
        raise ResultsError("no output folder given")
    folder = Path(bpy.path.abspath(directory))
    if folder.exists() and not folder.is_dir():
        raise ResultsError(f"{folder}: exists and is not a folder")
    if not folder.parent.is_dir():
        raise ResultsError(f"{folder}: folder {folder.parent} does not exist")
    return folder


class DRAPECAP_OT_export_report(_ResultsOperator, bpy.types.Operator):
    """Write the knee / hip angle plot (PNG) and a short accuracy report (Markdown and JSON) of the tracked armature into a folder"""

    bl_idname = "drapecap.export_report"
    bl_label = "Export Plot and Report"

    armature: bpy.props.StringProperty(name="Armature", description="Tracked armature (empty: active)")
    directory: bpy.props.StringProperty(name="Folder", subtype="DIR_PATH",
                                        description="Folder to write angles.png, report.md and report.json into "
                                                    "(created if only it is missing)")
    truth_csv: bpy.props.StringProperty(name="Truth Angles", subtype="FILE_PATH",
                                        description="Optional ground-truth angles CSV (a take's truth/angles.csv)")
    bone_map: bpy.props.StringProperty(name="Bone Map", subtype="FILE_PATH",
                                       description="JSON {role: bone} for rigs whose bone names are not recognised")
    take_name: bpy.props.StringProperty(name="Take", description="Name in the title (empty: the armature's name)")
    seconds_per_frame: bpy.props.FloatProperty(name="Time per Frame", default=0.0, min=0.0, unit="TIME_ABSOLUTE",
                                               description="Tracking time per frame in seconds (0: not measured)")
    filter_folder: bpy.props.BoolProperty(default=True, options={"HIDDEN"})

    def invoke(self, context, event):
        if not self.directory and context.window is not None and not bpy.app.background:
            context.window_manager.fileselect_add(self)
            return {"RUNNING_MODAL"}
        return self.execute(context)

    def run(self, context) -> str:
        arm = _armature(context, self.armature)
        folder = _output_folder(self.directory)
        truth, source = None, None
        if self.truth_csv:
            source = bpy.path.abspath(self.truth_csv)
            try:
                truth = read_angles_csv(source)
            except TakeError as exc:
                raise ResultsError(str(exc)) from None
        frames, angles = tracked_angle_table(context, arm, self.bone_map)
        error = keyed_values(arm, PROP_ERROR, frames)
        name = self.take_name or arm.name
        fps = scene_fps(context.scene)
        try:
            report = build_report(name, np.array(frames), angles, fps=fps, truth=truth, truth_source=source or "truth",
                                  confidence=keyed_values(arm, PROP_CONFIDENCE, frames),
                                  silhouette_iou=None if error is None else 1.0 - error,
                                  seconds_per_frame=self.seconds_per_frame or None, files=[PLOT_NAME])
            folder.mkdir(exist_ok=True)
            plot_angles(folder / PLOT_NAME, np.array(frames), angles, name, truth=truth, fps=fps)
            write_report(folder, report)
        except (ReportError, PlotError) as exc:
            raise ResultsError(str(exc)) from None
        acc = report["accuracy"]
        lost = "" if acc is None else f"; {len(acc['lost_frames'])} lost frame(s) against the truth"
        return f"wrote {PLOT_NAME}, report.md and report.json into {folder} ({len(frames)} tracked frames{lost})"


CLASSES = (DRAPECAP_OT_export_report,)
