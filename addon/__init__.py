"""Blender UI side: properties, panels, preferences."""
