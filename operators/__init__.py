"""Blender operators: read bpy data into core types, call core, write back, report."""
