"""Root __init__.py: register / unregister are complete and repeatable."""

from __future__ import annotations

import pytest

bpy = pytest.importorskip("bpy")


def drapecap_type_names() -> set[str]:
    return {name for name in dir(bpy.types) if name.startswith("DRAPECAP_")}


class TestRegistration:
    def test_unregister_then_register_twice(self, registered):
        import drapecap

        full = drapecap_type_names()
        assert {"DRAPECAP_PT_cameras", "DRAPECAP_PT_footage", "DRAPECAP_OT_import_cameras"} <= full
        for _ in range(2):
            drapecap.unregister()
            assert drapecap_type_names() == set()
            assert not hasattr(bpy.types.Scene, "drapecap")
            assert not hasattr(bpy.ops.drapecap, "import_cameras") or "import_cameras" not in dir(bpy.ops.drapecap)
            drapecap.register()
            assert drapecap_type_names() == full
            assert hasattr(bpy.types.Scene, "drapecap")

    def test_sidebar_tab(self, registered):
        for name in ("DRAPECAP_PT_cameras", "DRAPECAP_PT_footage"):
            panel = getattr(bpy.types, name)
            assert (panel.bl_space_type, panel.bl_region_type, panel.bl_category) == ("VIEW_3D", "UI", "DrapeCap")
