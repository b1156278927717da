"""Results of a tracked take for people: the angle plot (PNG, drawn with OpenCV) and a short report."""

from .plot import PANELS, SIDE_COLOURS, AxesBox, PlotError, plot_angles
from .summary import REPORT_FILES, ReportError, build_report, report_markdown, write_report

__all__ = ["PANELS", "REPORT_FILES", "SIDE_COLOURS", "AxesBox", "PlotError", "ReportError", "build_report",
           "plot_angles", "report_markdown", "write_report"]
