"""addon/panels.py: every panel draws against the real scene properties and operator properties."""

from __future__ import annotations

import pytest

bpy = pytest.importorskip("bpy")


class FakeOperatorProperties:
    """Accepts only the operator's real properties, as Blender's OperatorProperties does."""

    def __init__(self, idname: str):
        module, name = idname.split(".")
        rna = getattr(getattr(bpy.ops, module), name).get_rna_type()
        object.__setattr__(self, "_names", {p.identifier for p in rna.properties})
        object.__setattr__(self, "_idname", idname)

    def __setattr__(self, key, value):
        if key not in self._names:
            raise AttributeError(f"{self._idname} has no property '{key}'")


class FakeLayout:
    """Records what a panel draws; checks that every prop exists on its data."""

    def __init__(self):
        self.operators: list[str] = []
        self.props: list[str] = []

    def operator(self, idname, **kwargs):
        self.operators.append(idname)
        return FakeOperatorProperties(idname)

    def prop(self, data, name, **kwargs):
        assert hasattr(data, name), f"{data!r} has no property '{name}'"
        self.props.append(name)

    def row(self, **kwargs):
        return self

    column = box = row

    def label(self, **kwargs):
        pass

    def template_list(self, *args, **kwargs):
        pass

    enabled = True


class TestPanels:
    @pytest.mark.parametrize("name", ["DRAPECAP_PT_cameras", "DRAPECAP_PT_footage", "DRAPECAP_PT_track",
                                      "DRAPECAP_PT_results"])
    def test_draw_with_a_tracked_armature(self, scene, name):
        arm = bpy.data.objects.new("rig", bpy.data.armatures.new("rig"))
        body = bpy.data.objects.new("body", bpy.data.meshes.new("body"))
        scene.collection.objects.link(arm)
        scene.collection.objects.link(body)
        scene.drapecap.armature, scene.drapecap.body = arm, body
        layout = FakeLayout()
        panel = type("P", (), {"layout": layout})()
        getattr(bpy.types, name).draw(panel, bpy.context)
        assert layout.operators or layout.props
