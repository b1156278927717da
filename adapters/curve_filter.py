"""Zero-phase low-pass of an armature's keyed pose-bone curves (Butterworth, forward and backward), in place.

No time shift: the keys stay on their frames, only their values (and handles) move. Quaternion and
axis-angle channels are filtered as a unit.
"""

from __future__ import annotations

import re

import bpy
import numpy as np

from ..core.filtering import (FilterError, consecutive_runs, filter_axis_angles, filter_quaternions,
                              min_run_length, zero_phase_lowpass)
from .animation import action_fcurves, find_armature, scene_fps
from .jobs import Report, UserError, silent

_BONE_PATH = re.compile(r'^pose\.bones\["(?P<bone>(?:[^"\\]|\\.)+)"\]\.'
                        r'(?P<prop>rotation_quaternion|rotation_axis_angle|rotation_euler|location)$')
_UNIT_PROPS = {"rotation_quaternion": filter_quaternions, "rotation_axis_angle": filter_axis_angles}


def filter_curves(context, armature: str, cutoff_hz: float = 6.0, order: int = 4, report: Report = silent) -> int:
    """Low-pass every pose-bone rotation / location curve of the armature named ``armature`` (empty: active).

    ``cutoff_hz``: the -3 dB frequency of one pass (Hz, at the scene's frame rate); ``order``: the
    Butterworth order of one pass. Returns the number of curves filtered. Raises UserError (nothing
    changed) for a missing armature, one without keyed bone curves, or inconsistent keys.
    """
    arm = find_armature(context, armature)
    new, short = filtered_curve_values(arm, scene_fps(context.scene), cutoff_hz, order)
    for fc, values in new:
        _set_values(fc, values)
    context.view_layer.update()
    note = f"; {short} run(s) shorter than {min_run_length(order)} frames left as they were" if short else ""
    report("INFO", f"filtered {len(new)} curves of '{arm.name}' at {cutoff_hz:g} Hz{note}")
    return len(new)


def _keys(fc) -> tuple[np.ndarray, np.ndarray]:
    co = np.empty(2 * len(fc.keyframe_points))
    fc.keyframe_points.foreach_get("co", co)
    co = co.reshape(-1, 2)
    return co[:, 0], co[:, 1]


def _set_values(fc, values: np.ndarray) -> None:
    """Move each key (and its handles with it) to the new value; frames and key count unchanged."""
    for k, v in zip(fc.keyframe_points, values):
        d = float(v) - k.co[1]
        k.co[1] = float(v)
        k.handle_left[1] += d
        k.handle_right[1] += d
    fc.update()


def filtered_curve_values(obj: bpy.types.Object, fps: float, cutoff_hz: float, order: int
                          ) -> tuple[list[tuple[object, np.ndarray]], int]:
    """(fcurve, new values) for every pose-bone rotation / location curve, and the number of runs too short to filter.

    Quaternion and axis-angle channels are filtered as a unit (their four curves must share frames).
    Raises UserError naming the bone and channel on inconsistent keys; nothing is written.
    """
    groups: dict[tuple[str, str], dict[int, object]] = {}
    for fc in action_fcurves(obj):
        m = _BONE_PATH.match(fc.data_path)
        if m and len(fc.keyframe_points):
            groups.setdefault((m["bone"], m["prop"]), {})[fc.array_index] = fc
    if not groups:
        raise UserError(f"armature '{obj.name}' has no keyed pose-bone rotation or location curves")
    out: list[tuple[object, np.ndarray]] = []
    short = 0
    for (bone, prop), by_index in sorted(groups.items()):
        where = f"armature '{obj.name}', bone '{bone}', {prop}"
        try:
            if prop in _UNIT_PROPS:
                if sorted(by_index) != [0, 1, 2, 3]:
                    raise UserError(f"{where}: keyed channels {sorted(by_index)}, need all four to filter "
                                       f"the rotation as a unit")
                curves = [by_index[i] for i in range(4)]
                keyed = [_keys(fc) for fc in curves]
                frames = keyed[0][0]
                if any(k[0].shape != frames.shape or not np.array_equal(k[0], frames) for k in keyed):
                    raise UserError(f"{where}: the four channels are keyed on different frames")
                new = _UNIT_PROPS[prop](np.column_stack([k[1] for k in keyed]), frames, fps, cutoff_hz, order)
                out += [(fc, new[:, i]) for i, fc in enumerate(curves)]
                runs = [consecutive_runs(frames)]
            else:
                runs = []
                for fc in by_index.values():
                    frames, values = _keys(fc)
                    out.append((fc, zero_phase_lowpass(values, frames, fps, cutoff_hz, order)))
                    runs.append(consecutive_runs(frames))
        except FilterError as exc:
            raise UserError(str(exc)) from None
        except ValueError as exc:  # frames not whole or not increasing
            raise UserError(f"{where}: {exc}") from None
        short += sum(r.stop - r.start < min_run_length(order) for rr in runs for r in rr)
    return out, short
