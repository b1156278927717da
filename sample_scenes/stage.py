"""bpy: the capture room (textured floor and walls), Workbench render settings, and a mask mode.

Workbench with image textures, studio lighting and its directional shadow (cast by the subject onto
the floor) is fast here (about 0.4 s per 640x480 view, rendered at 1280x960 and box-filtered). Floor and wall colours are close
to, but distinguishable from, the skin and skirt colours (see subject.SKIN_RGB / SKIRT_RGB).
"""

from __future__ import annotations

import bpy
import numpy as np

STAGE_COLLECTION = "drapecap_stage"
FLOOR_RGB = (0.42, 0.40, 0.37)
WALL_RGB = (0.55, 0.52, 0.47)
LIGHT_DIRECTION = (0.45, 0.35, 0.82)  # towards the light, Blender world axes
SHADOW_INTENSITY = 0.55


def _texture(name: str, size: int, base: tuple[float, float, float], tile: int, seed: int,
             variation: float) -> bpy.types.Image:
    """A packed RGBA image: square tiles with darker joints and per-tile brightness (no per-pixel grain,
    which would only bloat the footage PNGs)."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:size, 0:size]
    tiles = (size // tile) ** 2
    tile_id = (yy // tile) * (size // tile) + xx // tile
    shade = 1.0 + variation * rng.standard_normal(tiles)[tile_id]
    joint = ((xx % tile) < 3) | ((yy % tile) < 3)
    value = shade * np.where(joint, 0.85, 1.0)
    rgba = np.ones((size, size, 4), dtype=np.float32)
    rgba[..., :3] = np.clip(np.asarray(base)[None, None, :] * value[..., None], 0, 1)
    img = bpy.data.images.new(name, size, size, alpha=False)
    img.pixels.foreach_set(rgba.ravel())
    img.pack()
    return img


def _textured_material(name: str, image: bpy.types.Image) -> bpy.types.Material:
    mat = bpy.data.materials.new(name)
    if mat.node_tree is None:  # Blender < 5 creates materials without nodes
        mat.use_nodes = True
    nodes = mat.node_tree.nodes
    tex = nodes.new("ShaderNodeTexImage")
    tex.image = image
    bsdf = next(n for n in nodes if n.type == "BSDF_PRINCIPLED")
    mat.node_tree.links.new(tex.outputs["Color"], bsdf.inputs["Base Color"])
    nodes.active = tex
    mat.diffuse_color = (*np.mean(np.asarray(image.pixels[:4000]).reshape(-1, 4)[:, :3], axis=0), 1.0)
    return mat


def _quad(name: str, corners: np.ndarray, uv_scale: tuple[float, float], mat: bpy.types.Material,
          collection: bpy.types.Collection) -> bpy.types.Object:
    me = bpy.data.meshes.new(name)
    me.from_pydata(corners.tolist(), [], [(0, 1, 2, 3)])
    uv = me.uv_layers.new(name="UVMap")
    su, sv = uv_scale
    for loop, (u, v) in zip(uv.data, ((0, 0), (su, 0), (su, sv), (0, sv))):
        loop.uv = (u, v)
    me.materials.append(mat)
    obj = bpy.data.objects.new(name, me)
    collection.objects.link(obj)
    return obj


def build_stage(scene: bpy.types.Scene, room_half: float = 6.0, wall_height: float = 3.2) -> bpy.types.Collection:
    """Floor (z = 0) and four walls at +-room_half metres, in their own collection."""
    coll = bpy.data.collections.new(STAGE_COLLECTION)
    scene.collection.children.link(coll)
    floor_mat = _textured_material("floor", _texture("floor_texture", 512, FLOOR_RGB, 128, 1, 0.05))
    wall_mat = _textured_material("wall", _texture("wall_texture", 512, WALL_RGB, 256, 2, 0.03))
    r, H = room_half, wall_height
    _quad("floor", np.array([[-r, -r, 0], [r, -r, 0], [r, r, 0], [-r, r, 0]], float), (r, r), floor_mat, coll)
    walls = [((-r, r), (r, r)), ((r, r), (r, -r)), ((r, -r), (-r, -r)), ((-r, -r), (-r, r))]
    for i, ((x0, y0), (x1, y1)) in enumerate(walls):
        corners = np.array([[x0, y0, 0], [x1, y1, 0], [x1, y1, H], [x0, y0, H]], float)
        _quad(f"wall_{i + 1}", corners, (2 * r / 1.5, H / 1.5), wall_mat, coll)
    return coll


def footage_settings(scene: bpy.types.Scene) -> None:
    """Workbench, textures, studio light with shadows, standard view transform, PNG RGB.

    Blender's own anti-aliasing is off: render.py supersamples 2x2 and box-filters instead, so the
    edge pixels of footage and masks mix by the same geometric coverage.
    """
    scene.render.engine = "BLENDER_WORKBENCH"
    scene.display.render_aa = "OFF"
    sh = scene.display.shading
    sh.light = "STUDIO"
    sh.color_type = "TEXTURE"
    sh.show_shadows = True
    sh.shadow_intensity = SHADOW_INTENSITY
    sh.show_cavity = False
    sh.show_specular_highlight = False
    scene.display.light_direction = LIGHT_DIRECTION
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.render.film_transparent = False
    scene.render.dither_intensity = 0.0  # exact, noise-free 8-bit output (masks must be 0 off the subject)
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "RGB"
    scene.render.image_settings.compression = 0
    scene.render.use_compositing = False
    scene.render.use_sequencer = False
    if scene.world is None:
        scene.world = bpy.data.worlds.new("drapecap_world")
    scene.world.color = (0.3, 0.3, 0.3)


def mask_settings(scene: bpy.types.Scene, subject: list[bpy.types.Object]) -> None:
    """Flat white subject, everything else flat black (the floor and walls still occlude), no shadows:
    a silhouette render of the visible subject (grey edge pixels = partial coverage)."""
    footage_settings(scene)
    sh = scene.display.shading
    sh.light = "FLAT"
    sh.color_type = "OBJECT"
    sh.show_shadows = False
    scene.world.color = (0.0, 0.0, 0.0)
    for obj in scene.objects:
        obj.color = (1.0, 1.0, 1.0, 1.0) if obj in subject else (0.0, 0.0, 0.0, 1.0)
