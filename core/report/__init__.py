"""Results of a tracked take for people: the angle plot (PNG, drawn with OpenCV) and a short report."""

from .plot import PANELS, SIDE_COLOURS, AxesBox, PlotError, plot_angles

__all__ = ["PANELS", "SIDE_COLOURS", "AxesBox", "PlotError", "plot_angles"]
