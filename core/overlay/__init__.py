"""Cloth overlays on the footage (paper Figs. 3, 12, 19): posed body and skirt drawn over each camera's
footage with its lens distortion, as PNG frames and a video per camera.

Fast path: ``draw_overlay`` projects and fills the meshes with OpenCV. Render path: a distortion-free
render (Blender, operators/overlay.py) distorted with ``lens`` and blended by ``composite_render``.
"""

from .composite import MASK_COVERAGE, composite_render
from .draw import ViewOverlay, draw_overlay
from .lens import distort_render, distortion_maps, overscan_camera
from .overlay_mesh import PALETTE, OverlayMesh, palette_colour
from .refine import refine_for_distortion
from .run import OverlayFrame, OverlaySummary, ViewDrawer, fast_drawer, overlay_frames, render_overlays
from .writer import VIDEO_CODECS, OverlayWriter, write_png_atomic

__all__ = ["MASK_COVERAGE", "OverlayFrame", "OverlayMesh", "OverlaySummary", "OverlayWriter", "PALETTE",
           "VIDEO_CODECS", "ViewDrawer", "ViewOverlay", "composite_render", "distort_render", "distortion_maps",
           "draw_overlay", "fast_drawer", "overlay_frames", "overscan_camera", "palette_colour",
           "refine_for_distortion", "render_overlays", "write_png_atomic"]
