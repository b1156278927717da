"""``drapecap.import_footage``: per camera a video or image sequence, shown as its background."""

from __future__ import annotations

import json

import bpy

from ..adapters.footage_import import import_footage
from ..adapters.jobs import UserError
from ..adapters.operator_runner import ReportingOperatorMixin


class DRAPECAP_OT_import_footage(ReportingOperatorMixin, bpy.types.Operator):
    """Load one video or image sequence per camera as that camera's background"""

    bl_idname = "drapecap.import_footage"
    bl_label = "Import Footage"
    bl_options = {"REGISTER", "UNDO"}

    directory: bpy.props.StringProperty(name="Folder", subtype="DIR_PATH",
                                        description="Folder with one video or image folder per camera")
    mapping: bpy.props.StringProperty(
        name="Mapping", description='JSON {"camera": "path"} for cameras whose footage is named differently')
    offsets: bpy.props.StringProperty(name="Offsets", description='JSON {"camera": frames}: per-camera frame offset')

    def invoke(self, context, event):
        if not self.directory:
            self.directory = context.scene.drapecap.footage_dir
        if self.directory or len(context.scene.drapecap.footage):
            return self.execute(context)
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def run(self, context, report) -> None:
        try:
            explicit = json.loads(self.mapping) if self.mapping else None
            offsets = json.loads(self.offsets) if self.offsets else None
        except json.JSONDecodeError as exc:
            raise UserError(f"mapping/offsets is not valid JSON: {exc}") from None
        import_footage(context.scene, self.directory, explicit, offsets, report=report)


CLASSES = (DRAPECAP_OT_import_footage,)
