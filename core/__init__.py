"""DrapeCap core: pure numpy / scipy / OpenCV. Never imports bpy."""
