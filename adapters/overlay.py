"""The posed body and skirt drawn over every camera's footage (paper Figs. 3, 12, 19): :func:`render_overlays`.

For each DrapeCap camera with footage and each frame: ``<out>/<camera>/<frame:06d>.png`` and, when all
frames are done, ``<out>/<camera>.mp4`` (core/overlay/writer.py). The meshes are the listed objects
evaluated at each frame (armature-posed body, cloth or Mesh Cache skirt), so whatever drives them is drawn.

Methods:
    FAST    core/overlay: the evaluated meshes projected through the camera model (lens distortion
            included), filled, tinted and outlined with OpenCV.
    RENDER  Workbench renders of the objects (studio light, FXAA, transparent film) through a
            distortion-free overscan camera per view, distorted with the lens model and composited over
            the footage. Render settings, object colours and visibility are restored afterwards.
"""

from __future__ import annotations

import tempfile
from dataclasses import replace
from pathlib import Path

import bpy
import cv2
import numpy as np

from ..core.camera import Camera
from ..core.footage import FootageError
from ..core.overlay import (OverlayFrame, OverlayMesh, OverlayWriter, ViewOverlay, composite_render, distortion_maps,
                            fast_drawer, overlay_frames, overscan_camera, palette_colour)
from . import custom_properties as props
from .animation import scene_fps
from .jobs import Job, UserError
from .scene_cameras import camera_from_object, create_camera_object, scene_cameras
from .scene_footage import SceneFootage

RENDER_COLLECTION = "drapecap_overlay_cameras"
# Object types whose geometry renders; everything of these types not listed is hidden while rendering.
_GEOMETRY = {"MESH", "CURVE", "SURFACE", "META", "FONT", "CURVES", "POINTCLOUD", "VOLUME", "GREASEPENCIL",
             "GPENCIL", "EMPTY"}


def evaluated_mesh(obj: bpy.types.Object, depsgraph: bpy.types.Depsgraph) -> tuple[np.ndarray, np.ndarray]:
    """(V, 3) world vertices in metres and (T, 3) int triangles of ``obj`` evaluated in ``depsgraph``."""
    ev = obj.evaluated_get(depsgraph)
    me = ev.to_mesh()
    try:
        me.calc_loop_triangles()
        co = np.empty(len(me.vertices) * 3, dtype=np.float32)
        me.vertices.foreach_get("co", co)
        tri = np.empty(len(me.loop_triangles) * 3, dtype=np.int32)
        me.loop_triangles.foreach_get("vertices", tri)
        M = np.array(ev.matrix_world, dtype=np.float64)
    finally:
        ev.to_mesh_clear()
    return co.reshape(-1, 3).astype(np.float64) @ M[:3, :3].T + M[:3, 3], tri.reshape(-1, 3).astype(np.int64)


def srgb_to_linear(rgb: tuple[int, int, int]) -> tuple[float, float, float]:
    """0-255 sRGB -> 0-1 linear (object colours are linear; the Standard view transform shows them as sRGB)."""
    c = np.asarray(rgb, dtype=np.float64) / 255.0
    return tuple(float(v) for v in np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4))


def default_objects(scene: bpy.types.Scene) -> list[bpy.types.Object]:
    """The Track panel's body and skirt, then every other mesh deformed by or parented to its armature.

    Without a body or armature picked (a file tracked from the command line): every mesh deformed by or
    parented to any armature in the scene.
    """
    settings = scene.drapecap
    out = [o for o in (settings.body, getattr(settings, "skirt", None)) if o is not None and o.type == "MESH"]
    arms = [settings.armature] if settings.armature is not None else (
        [] if out else [o for o in scene.objects if o.type == "ARMATURE"])
    for obj in sorted(scene.objects, key=lambda o: o.name):
        if obj.type != "MESH" or obj in out:
            continue
        if obj.parent in arms or any(m.type == "ARMATURE" and m.object in arms for m in obj.modifiers):
            out.append(obj)
    return out


def resolve_objects(scene: bpy.types.Scene, names: str) -> list[bpy.types.Object]:
    """Mesh objects named in ``names`` (comma-separated), or ``default_objects``; UserError naming a bad one."""
    if not names.strip():
        objs = default_objects(scene)
        if not objs:
            raise UserError("no objects to draw: list them (e.g. 'body, skirt') or pick the body in the Track panel")
        return objs
    objs = []
    for name in (n.strip() for n in names.split(",")):
        if not name:
            continue
        obj = bpy.data.objects.get(name)
        if obj is None:
            raise UserError(f"object '{name}' does not exist in this file")
        if obj.type != "MESH":
            raise UserError(f"object '{name}' is not a mesh (it is {obj.type.lower()})")
        objs.append(obj)
    return objs


class _SceneState:
    """Attributes changed for the overlay render, restored by ``restore()`` (idempotent)."""

    def __init__(self) -> None:
        self._saved: list[tuple[object, str, object]] = []

    def set(self, owner: object, attr: str, value: object) -> None:
        old = getattr(owner, attr)
        if hasattr(old, "__len__") and not isinstance(old, str):
            old = tuple(old)  # arrays (colours) come back as live views of the property
        self._saved.append((owner, attr, old))
        setattr(owner, attr, value)

    def restore(self) -> None:
        for owner, attr, value in reversed(self._saved):
            try:
                setattr(owner, attr, value)
            except (ReferenceError, AttributeError, TypeError):
                pass  # the datablock went away meanwhile
        self._saved.clear()


class WorkbenchDrawer:
    """The RENDER method's view drawer: Workbench render of ``objects`` composited over the footage.

    ``apply()`` switches the scene to the overlay settings and creates one distortion-free overscan camera
    per view; ``close()`` removes them and restores everything.
    """

    def __init__(self, scene: bpy.types.Scene, objects: list[bpy.types.Object], cameras: list[Camera],
                 alpha: float, outline: bool) -> None:
        self.scene, self.objects, self.cameras = scene, objects, cameras
        self.alpha, self.outline = alpha, outline
        self._state = _SceneState()
        # per view: render camera object, overscan (w, h), pixel aspect (x, y), distortion maps or None
        self._views: list[tuple[bpy.types.Object, tuple[int, int], tuple[float, float],
                                tuple[np.ndarray, np.ndarray] | None]] = []
        # overscan cameras and lens maps first: a lens that cannot be rendered is refused before any change
        self._plan = []
        for cam in cameras:
            over, pad = overscan_camera(cam)
            self._plan.append((replace(over, name=f"{cam.name}_overlay"),
                               distortion_maps(cam, pad) if cam.has_distortion else None))
        self._dir = tempfile.TemporaryDirectory(prefix="drapecap-overlay-")
        self._png = str(Path(self._dir.name) / "view.png")
        self._applied = False

    def apply(self) -> None:
        scene, st = self.scene, self._state
        self._applied = True
        r, disp, sh = scene.render, scene.display, scene.display.shading
        for owner, attr, value in (
                (r, "engine", "BLENDER_WORKBENCH"), (r, "film_transparent", True), (r, "filepath", self._png),
                (r, "resolution_percentage", 100), (r, "use_compositing", False), (r, "use_sequencer", False),
                (r, "dither_intensity", 0.0), (disp, "render_aa", "FXAA"), (sh, "light", "STUDIO"),
                (sh, "color_type", "OBJECT"), (sh, "show_shadows", False), (sh, "show_cavity", False),
                (sh, "show_object_outline", False), (sh, "show_xray", False),
                (r.image_settings, "file_format", "PNG"), (r.image_settings, "color_mode", "RGBA"),
                (r.image_settings, "color_depth", "8"), (r.image_settings, "compression", 0),
                (scene.view_settings, "view_transform", "Standard"), (scene.view_settings, "look", "None"),
                (scene.view_settings, "exposure", 0.0), (scene.view_settings, "gamma", 1.0),
                (scene, "camera", scene.camera), (r, "resolution_x", r.resolution_x),
                (r, "resolution_y", r.resolution_y), (r, "pixel_aspect_x", r.pixel_aspect_x),
                (r, "pixel_aspect_y", r.pixel_aspect_y)):
            st.set(owner, attr, value)
        for k, obj in enumerate(self.objects):
            st.set(obj, "color", (*srgb_to_linear(palette_colour(k)), 1.0))
            st.set(obj, "hide_render", False)
        for obj in scene.objects:
            if obj not in self.objects and obj.type in _GEOMETRY and not obj.hide_render:
                st.set(obj, "hide_render", True)
        coll = bpy.data.collections.new(RENDER_COLLECTION)
        scene.collection.children.link(coll)
        for over, maps in self._plan:
            obj = create_camera_object(over, coll)
            aspect = tuple(float(v) for v in obj[props.CAMERA_PIXEL_ASPECT])
            for key in list(obj.keys()):  # a plain render camera, not listed as a DrapeCap camera
                del obj[key]
            self._views.append((obj, over.size, aspect, maps))
        bpy.context.view_layer.update()

    def render_rgba(self, index: int) -> np.ndarray:
        """(H, W, 4) uint8 RGBA Workbench render of view ``index`` at the current frame (overscan, undistorted)."""
        obj, (w, h), (ax, ay), _ = self._views[index]
        scene, r = self.scene, self.scene.render
        scene.camera = obj
        r.resolution_x, r.resolution_y = w, h
        r.pixel_aspect_x, r.pixel_aspect_y = ax, ay
        bpy.ops.render.render(write_still=True)
        img = cv2.imread(self._png, cv2.IMREAD_UNCHANGED)
        if img is None or img.ndim != 3 or img.shape[2] != 4:
            raise UserError(f"camera '{self.cameras[index].name}': the overlay render produced no RGBA image")
        return cv2.cvtColor(img, cv2.COLOR_BGRA2RGBA)

    def __call__(self, frame: int, index: int, camera: Camera, image: np.ndarray) -> ViewOverlay:
        if not self._applied:
            self.apply()
        if self.scene.frame_current != frame:
            self.scene.frame_set(frame)
        maps = self._views[index][3]
        return composite_render(image, self.render_rgba(index), camera, maps, alpha=self.alpha,
                                outline=(255, 255, 255) if self.outline else None)

    def close(self) -> None:
        for obj, *_ in self._views:
            data = obj.data
            bpy.data.objects.remove(obj)
            bpy.data.cameras.remove(data)
        self._views.clear()
        coll = bpy.data.collections.get(RENDER_COLLECTION)
        if coll is not None and not coll.objects:
            bpy.data.collections.remove(coll)
        self._state.restore()
        self._dir.cleanup()


def mesh_reader(context, objects: list[bpy.types.Object], alpha: float):
    """frame -> OverlayMeshes of ``objects`` evaluated at that frame (the scene is set to the frame)."""
    scene = context.scene

    def meshes_at(frame: int) -> list[OverlayMesh]:
        if scene.frame_current != frame:
            scene.frame_set(frame)
        depsgraph = context.evaluated_depsgraph_get()
        out = []
        for k, obj in enumerate(objects):
            v, tri = evaluated_mesh(obj, depsgraph)
            if len(tri):
                out.append(OverlayMesh(obj.name, v, tri, colour=palette_colour(k), alpha=alpha))
        return out

    return meshes_at


class OverlayJob(Job):
    """The overlays of a frame range, one frame of every view per step (made by :func:`render_overlays`)."""

    def __init__(self, scene: bpy.types.Scene, cameras: list[Camera], footage: SceneFootage, frames: list[int],
                 draw, drawer: WorkbenchDrawer | None, writer: OverlayWriter, out: Path, method: str,
                 warnings: list[str]) -> None:
        self.scene, self.footage, self.drawer, self.writer, self.out = scene, footage, drawer, writer, out
        self.method = method
        self.warnings = warnings
        self.total = len(frames)
        self.saved_frame = scene.frame_current
        self.view_seconds: list[float] = []
        self.items = _reporting(overlay_frames(cameras, footage.read, frames, draw, writer))

    def consume(self, item: OverlayFrame) -> None:
        self.view_seconds.extend(item.seconds.values())
        per_view = sum(item.seconds.values()) / max(1, len(item.seconds))
        print(f"drapecap: overlay frame {item.frame}: {per_view:.3f} s per view ({self.method.lower()}), "
              f"{item.total_seconds:.2f} s with reading and writing", flush=True)

    def close(self, cancelled: bool) -> str | None:
        self.footage.close()
        if self.drawer is not None:
            self.drawer.close()
        if self.scene.frame_current != self.saved_frame:
            self.scene.frame_set(self.saved_frame)
        if not self.view_seconds:
            return None
        mean = sum(self.view_seconds) / len(self.view_seconds)
        return (f"Overlays in {self.out} ({mean:.3f} s per view)"
                + ("" if cancelled or not self.writer.videos else
                   f", videos: {', '.join(p.name for p in self.writer.videos.values())}"))


def render_overlays(context, directory: str = "//overlays", objects: str = "", method: str = "FAST",
                    frame_start: int = 0, frame_end: int = 0, alpha: float = 0.6, outline: bool = True,
                    write_video: bool = True, write_masks: bool = False) -> OverlayJob:
    """The job drawing ``objects`` over every DrapeCap camera's footage into ``directory``.

    Args:
        directory: the output folder (``<camera>/<frame:06d>.png``, ``<camera>.mp4``; "//" relative to the .blend).
        objects: mesh object names, comma-separated ("": ``default_objects``).
        method: "FAST" (OpenCV) or "RENDER" (Workbench), see the module's docstring.
        frame_start, frame_end: the inclusive range (0: the scene's start / end).
        alpha: the meshes' opacity, 0..1; outline: draw the model's outline.
        write_video: also write ``<camera>.mp4``; write_masks: also write ``masks/<camera>/<frame>.png``.

    Cameras without footage are skipped (the job's ``warnings`` name them). Raises UserError naming what is
    wrong before anything is written or changed.
    """
    scene = context.scene
    start = frame_start or scene.frame_start
    end = frame_end or scene.frame_end
    if end < start:
        raise UserError(f"empty frame range {start}-{end}")
    if not directory or (directory.startswith("//") and not bpy.data.filepath):
        raise UserError("give an output folder (a relative '//' folder needs the .blend to be saved)")
    out = bpy.path.abspath(directory)
    meshes = resolve_objects(scene, objects)
    cams = scene_cameras(scene)
    with_footage = [o for o in cams if props.FOOTAGE in o]
    if not with_footage:
        raise UserError("no DrapeCap camera has footage: import cameras and footage first"
                        if cams else "the scene has no DrapeCap cameras: import a calibration first")
    warnings = [f"camera '{o.name}' has no footage: skipped" for o in cams if o not in with_footage]
    cameras = [camera_from_object(o) for o in with_footage]
    frames = list(range(start, end + 1))
    fps = scene_fps(scene)
    drawer = None
    if method == "RENDER":
        try:
            drawer = WorkbenchDrawer(scene, meshes, cameras, alpha, outline)
        except ValueError as exc:
            raise UserError(str(exc)) from None
        draw = drawer
    else:
        draw = fast_drawer(mesh_reader(context, meshes, alpha), outline=outline)
    try:
        footage = SceneFootage(with_footage, cameras, frames)
    except UserError:
        if drawer is not None:
            drawer.close()
        raise
    try:
        writer = OverlayWriter(out, fps, video=write_video, masks=write_masks)
    except (OSError, ValueError) as exc:
        footage.close()
        if drawer is not None:
            drawer.close()
        raise UserError(f"{out}: {exc}") from None
    return OverlayJob(scene, cameras, footage, frames, draw, drawer, writer, Path(out), method, warnings)


def _reporting(gen):
    """Errors of the drawing (bad meshes, unwritable files) end the run as a reported UserError."""
    try:
        yield from gen
    except (ValueError, OSError, FootageError) as exc:
        raise UserError(str(exc)) from None
