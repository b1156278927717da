"""Per-frame vertex positions for Blender's Mesh Cache modifier: the .pc2 point-cache format."""

from .pc2 import PC2Error, PC2Writer, read_pc2

__all__ = ["PC2Error", "PC2Writer", "read_pc2"]
