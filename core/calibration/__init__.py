"""Calibration importers (Pose2Sim, anipose, FreeMoCap, Caliscope, EasyMocap, Qualisys, OpenCV) and
the Pose2Sim exporter. Pure numpy / OpenCV; see docs/formats.md for every convention.

Public API::

    load_calibration(path, fmt="auto", units="auto", up="+Z") -> Rig
    detect_format(path) -> str
    export_pose2sim(cameras, path) -> None
    Rig, CalibrationError
"""

from .detect import FORMATS, detect_format
from .errors import CalibrationError
from .export import export_pose2sim
from .load import load_calibration
from .rig import Rig
from .up_axis import UP_ROTATIONS

__all__ = ["CalibrationError", "FORMATS", "Rig", "UP_ROTATIONS", "detect_format", "export_pose2sim",
           "load_calibration"]
