"""Zero-phase clean-up of sampled curves (tracked frames only). Pure numpy/scipy."""

from .rotations import filter_axis_angles, filter_quaternions, sign_continuous
from .runs import consecutive_runs
from .zero_phase import DEFAULT_ORDER, FilterError, lowpass_sos, min_run_length, zero_phase_lowpass

__all__ = ["DEFAULT_ORDER", "FilterError", "consecutive_runs", "filter_axis_angles", "filter_quaternions",
           "lowpass_sos", "min_run_length", "sign_continuous", "zero_phase_lowpass"]
