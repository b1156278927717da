"""3D Viewport sidebar tab "DrapeCap": Cameras and Footage panels."""

from __future__ import annotations

import bpy

from ..adapters import custom_properties as props
from ..adapters.scene_cameras import scene_cameras


class _DrapeCapPanel:
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "DrapeCap"


class DRAPECAP_UL_footage(bpy.types.UIList):
    def draw_item(self, context, layout, data, item, icon, active_data, active_propname, index):
        row = layout.row(align=True)
        row.label(text=item.camera, icon="CAMERA_DATA")
        row.prop(item, "path", text="")
        row.prop(item, "offset", text="")


class DRAPECAP_PT_cameras(_DrapeCapPanel, bpy.types.Panel):
    bl_label = "Cameras"
    bl_idname = "DRAPECAP_PT_cameras"

    def draw(self, context):
        layout = self.layout
        layout.operator("drapecap.import_cameras", icon="IMPORT")
        cams = scene_cameras(context.scene)
        if not cams:
            layout.label(text="No calibrated cameras yet")
            return
        col = layout.column(align=True)
        for obj in cams:
            w, h = (int(v) for v in obj[props.CAMERA_SIZE])
            row = col.row(align=True)
            active = context.scene.camera == obj
            op = row.operator("drapecap.look_through", text=str(obj.get(props.CAMERA_NAME, obj.name)),
                              icon="VIEW_CAMERA" if active else "CAMERA_DATA", depress=active)
            op.camera = obj.name
            row.label(text=f"{w}x{h}")


class DRAPECAP_PT_footage(_DrapeCapPanel, bpy.types.Panel):
    bl_label = "Footage"
    bl_idname = "DRAPECAP_PT_footage"

    def draw(self, context):
        layout = self.layout
        settings = context.scene.drapecap
        layout.prop(settings, "footage_dir")
        layout.template_list("DRAPECAP_UL_footage", "", settings, "footage", settings, "footage_index", rows=4)
        layout.operator("drapecap.import_footage", icon="FILE_MOVIE")
        loaded = [o for o in scene_cameras(context.scene) if props.FOOTAGE in o]
        if loaded:
            layout.label(text=f"{len(loaded)} cameras with footage, frames "
                              f"{context.scene.frame_start}-{context.scene.frame_end}")
            for obj in loaded:
                if obj.get(props.FOOTAGE_OFFSET):
                    layout.label(text=f"{obj.name}: offset {obj[props.FOOTAGE_OFFSET]}")


class DRAPECAP_PT_track(_DrapeCapPanel, bpy.types.Panel):
    bl_label = "Track"
    bl_idname = "DRAPECAP_PT_track"

    def draw(self, context):
        layout = self.layout
        settings = context.scene.drapecap
        layout.prop(settings, "armature")
        layout.prop(settings, "body")
        layout.prop(settings, "skirt")
        sub = layout.row()
        sub.enabled = settings.skirt is not None
        sub.prop(settings, "ring_coupling")
        layout.prop(settings, "bone_map")
        layout.prop(settings, "use_armature_pose")
        row = layout.row(align=True)
        row.prop(context.scene, "frame_start", text="Start")
        row.prop(context.scene, "frame_end", text="End")
        col = layout.column()
        col.enabled = settings.armature is not None and settings.body is not None
        op = col.operator("drapecap.track", icon="ARMATURE_DATA")
        if settings.armature is not None and settings.body is not None:
            op.armature = settings.armature.name
            op.body = settings.body.name
            op.skirt = settings.skirt.name if settings.skirt is not None else ""
            op.bone_map = settings.bone_map
            op.use_armature_pose = settings.use_armature_pose
            op.ring_coupling = settings.ring_coupling
        arm = settings.armature
        if arm is not None and props.CONFIDENCE in arm:
            layout.label(text=f"Confidence at this frame: {arm[props.CONFIDENCE]:.2f}")


class DRAPECAP_PT_results(_DrapeCapPanel, bpy.types.Panel):
    bl_label = "Results"
    bl_idname = "DRAPECAP_PT_results"

    def draw(self, context):
        layout = self.layout
        settings = context.scene.drapecap
        arm = settings.armature
        if arm is None:
            layout.label(text="Pick the tracked armature in the Track panel")
            return
        box = layout.box()
        box.label(text="Filter Curves (zero-phase, keys stay on tracked frames)")
        row = box.row(align=True)
        row.prop(settings, "filter_cutoff_hz")
        op = row.operator("drapecap.filter_curves", text="Filter")
        op.armature, op.cutoff_hz = arm.name, settings.filter_cutoff_hz
        box = layout.box()
        box.label(text="Export")
        box.operator("drapecap.export_bvh", icon="EXPORT").armature = arm.name
        op = box.operator("drapecap.export_angles_csv", icon="EXPORT")
        op.armature, op.bone_map = arm.name, settings.bone_map
        box.operator("drapecap.export_fbx", icon="EXPORT").armature = arm.name
        op = box.operator("drapecap.export_report", icon="GRAPH")
        op.armature, op.bone_map = arm.name, settings.bone_map
        box = layout.box()
        box.label(text="Overlays on the footage (Folder: //overlays)")
        row = box.row(align=True)
        row.operator("drapecap.render_overlays", text="Fast", icon="IMAGE_DATA").method = "FAST"
        row.operator("drapecap.render_overlays", text="Render", icon="RENDER_STILL").method = "RENDER"
        box = layout.box()
        box.label(text="Retarget onto another rig")
        retarget = context.scene.drapecap_retarget
        box.prop(retarget, "target")
        box.prop(retarget, "bone_map")
        row = box.row()
        row.enabled = retarget.target is not None and retarget.target != arm
        op = row.operator("drapecap.retarget", icon="ARMATURE_DATA")
        op.source, op.source_bone_map, op.bone_map = arm.name, settings.bone_map, retarget.bone_map
        op.target = retarget.target.name if retarget.target is not None else ""


CLASSES = (DRAPECAP_UL_footage, DRAPECAP_PT_cameras, DRAPECAP_PT_footage, DRAPECAP_PT_track, DRAPECAP_PT_results)
