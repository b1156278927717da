"""bpy: re-render a take from its truth.blend through the cameras of its calibration.toml.

The cameras come from the take's calibration file (not from the generator's objects), so these
renders check the whole chain: calibration export -> Blender cameras -> distortion remap. Modes:
    "mask"     flat white body and skirt, all else black (floor and walls still occlude): the
               ground-truth silhouettes of the visible subject;
    "footage"  the footage's own settings (what the stored footage should equal, before degradation);
    "recolour" footage settings with the subject flat green: pixels that differ from the footage are
               exactly where the subject is visible in it (shadows and background do not change).
"""

from __future__ import annotations

from pathlib import Path

import bpy
import numpy as np

from ..core.calibration.load import load_calibration
from ..core.take import read_manifest
from .render import Renderer, make_views, remove_views
from .stage import footage_settings, mask_settings

MODES = ("mask", "footage", "recolour")
RECOLOUR_RGB = (0.0, 1.0, 0.0)


def _recolour(objects: list[bpy.types.Object]) -> None:
    for obj in objects:
        for slot in obj.material_slots:
            mat = slot.material
            mat.diffuse_color = (*RECOLOUR_RGB, 1.0)
            if mat.node_tree is not None:
                for node in mat.node_tree.nodes:
                    if node.type == "BSDF_PRINCIPLED":
                        node.inputs["Base Color"].default_value = (*RECOLOUR_RGB, 1.0)


def render_truth(take: Path | str, mode: str = "mask", frames: list[int] | None = None,
                 cameras: list[str] | None = None) -> dict[tuple[str, int], np.ndarray]:
    """(camera, frame) -> (h, w, 3) uint8 BGR render of the take's truth.blend in ``mode``.

    Opens the take's truth.blend (replacing the current Blender file).
    """
    if mode not in MODES:
        raise ValueError(f"unknown render mode {mode!r}; expected one of {MODES}")
    take = Path(take)
    m = read_manifest(take)
    bpy.ops.wm.open_mainfile(filepath=str(take / m.truth.blend))
    scene = bpy.context.scene
    subject = [bpy.data.objects[n] for n in (m.body, m.skirt) if n]
    if mode == "mask":
        mask_settings(scene, subject)
    else:
        footage_settings(scene)
        if mode == "recolour":
            _recolour(subject)
    rig = load_calibration(take / m.calibration)
    views = make_views([c for c in rig.cameras if cameras is None or c.name in cameras], scene)
    renderer = Renderer(scene)
    out: dict[tuple[str, int], np.ndarray] = {}
    try:
        for f in frames if frames is not None else list(m.frames):
            scene.frame_set(int(f))
            for view in views:
                out[(view.camera.name, int(f))] = renderer.render(view)
    finally:
        renderer.close()
        remove_views(views)
    return out


def render_coverage(take: Path | str, frames: list[int] | None = None,
                    cameras: list[str] | None = None) -> dict[tuple[str, int], np.ndarray]:
    """(camera, frame) -> (h, w) float32 in [0, 1]: the fraction of each pixel covered by the visible subject."""
    return {k: img.max(axis=2).astype(np.float32) / 255.0 for k, img in render_truth(take, "mask", frames, cameras).items()}


def render_masks(take: Path | str, frames: list[int] | None = None,
                 cameras: list[str] | None = None) -> dict[tuple[str, int], np.ndarray]:
    """(camera, frame) -> (h, w) bool ground-truth silhouette of body and skirt (coverage >= 50 %)."""
    return {k: c >= 0.5 for k, c in render_coverage(take, frames, cameras).items()}
