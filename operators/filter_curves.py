"""``drapecap.filter_curves``: zero-phase low-pass of the armature's tracked bone curves, in place."""

from __future__ import annotations

import bpy

from ..adapters.curve_filter import filter_curves
from ..adapters.operator_runner import ReportingOperatorMixin


class DRAPECAP_OT_filter_curves(ReportingOperatorMixin, bpy.types.Operator):
    """Zero-phase low-pass of the armature's tracked bone curves (Butterworth, forward and backward): no time shift, keys stay on their frames"""

    bl_idname = "drapecap.filter_curves"
    bl_label = "Filter Curves"
    bl_options = {"REGISTER", "UNDO"}

    armature: bpy.props.StringProperty(name="Armature", description="Armature whose keys to filter (empty: active)")
    cutoff_hz: bpy.props.FloatProperty(name="Cut-off", default=6.0, min=0.01, soft_max=20.0, unit="NONE",
                                       description="Cut-off frequency in Hz (-3 dB of one pass)")
    order: bpy.props.IntProperty(name="Order", default=4, min=1, max=8,
                                 description="Butterworth order of one pass (run forward and backward)")

    def run(self, context, report) -> None:
        filter_curves(context, self.armature, self.cutoff_hz, self.order, report=report)


CLASSES = (DRAPECAP_OT_filter_curves,)
