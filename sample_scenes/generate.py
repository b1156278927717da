"""bpy: generate a complete synthetic ground-truth take folder (docs/take_format.md).

Blender frames 1..P are the cloth's pre-roll (the subject blends from the rest pose into the first
pose while the skirt settles); the take is frames P+1..P+N, and footage files carry those frame numbers.
Everything is written into a temporary folder that is renamed to the target only when complete.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable

import bpy
import cv2
import numpy as np

from ..core.angles import body_angles
from ..core.calibration.export import export_pose2sim
from ..core.camera import Camera
from ..core.take import (CameraFootage, TakeManifest, TakeTruth, atomic_directory, dumps_manifest,
                         write_angles_csv, write_skirt_vertices, write_text_atomic)
from ..core.take.manifest import FRAME_FIELD, TAKE_FILE
from ..adapters.scene_cameras import create_camera_object
from .animate import add_cloth, bake_cloth, keyframe_motion, simulate
from .anthropometry import Anthropometry, SkirtSpec
from .degrade import NOISES, corrupt_frames, degrade
from .meshes import body_mesh, skirt_mesh
from .motions import FPS, make_motion, with_preroll
from .render import Renderer, make_views, remove_views
from .rig import fit_ring, layout_table, ring_cameras, subject_points
from .stage import build_stage, footage_settings
from .subject import ARMATURE_NAME, BODY_NAME, SKIRT_NAME, build_subject

CALIBRATION_FILE = "calibration.toml"
SUBJECT_FILE = "subject.blend"
TRUTH_BLEND = "truth/truth.blend"
ANGLES_FILE = "truth/angles.csv"
SKIRT_FILE = "truth/skirt_vertices.npz"
CAMERA_COLLECTION = "drapecap_cameras"


@dataclass
class TakeSettings:
    """What to generate.

    Attributes:
        motion: "walk" | "dance" | "knee_up" | "knee_bend" | "bvh:PATH".
        frames: take length at 60 fps (a BVH may give fewer).
        size: (width, height) of the footage in pixels.
        skirt: False for the no-skirt variant.
        noise: None | "pixels" | "boxes" | "corrupt" | "paper" (noise, boxes and a corrupted run).
        distortion: lens distortion on the footage (and in the calibration): mild radial on the "ring", about
            twice that on the "high" layout, three times with some tangential on the "low" one.
        layout: the cameras' layout (sample_scenes.rig.LAYOUTS): "ring" (the paper's), "high" or "low".
        seed: seed of the degradations.
        preroll: cloth settling frames before the take.
        png_compression: 0-9 for the footage PNGs.
    """

    motion: str = "walk"
    frames: int = 240
    size: tuple[int, int] = (640, 480)
    skirt: bool = True
    noise: str | None = None
    distortion: bool = False
    layout: str = "ring"
    seed: int = 0
    preroll: int = 60
    png_compression: int = 3
    body: Anthropometry = field(default_factory=Anthropometry)
    skirt_spec: SkirtSpec = field(default_factory=SkirtSpec)

    def check(self) -> None:
        """ValueError naming the bad setting."""
        if self.frames < 1:
            raise ValueError(f"frames must be >= 1, got {self.frames}")
        w, h = self.size
        if w < 16 or h < 16:
            raise ValueError(f"size must be at least 16x16 pixels, got {w}x{h}")
        if self.noise is not None and self.noise not in NOISES:
            raise ValueError(f"unknown noise {self.noise!r}; choose one of {', '.join(NOISES)}")
        layout_table(self.layout)
        if self.preroll < 0:
            raise ValueError(f"preroll must be >= 0, got {self.preroll}")


def _fit_cameras(settings: TakeSettings, motion) -> tuple[list[Camera], float]:
    body = settings.body
    bm = body_mesh(body)
    names = sorted(bm.groups)
    W = np.stack([bm.groups[n] for n in names], axis=1)
    pts, bones = [bm.vertices[::2]], [np.asarray(names)[W.argmax(axis=1)][::2]]
    if settings.skirt:
        sk = skirt_mesh(settings.skirt_spec, body)
        v = sk.vertices.copy()
        v[:, :2] *= 1.35  # room for the skirt swinging out
        pts.append(v)
        bones.append(np.full(len(v), "pelvis"))
    points = subject_points(motion, body, np.concatenate(pts), list(np.concatenate(bones)))
    radius, target = fit_ring(points, settings.size, target_z=0.62 * body.hip_joint_height, layout=settings.layout)
    return ring_cameras(radius, settings.size, target, settings.distortion, center_xy=target[:2],
                        layout=settings.layout), radius


def _save_copy(path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    bpy.ops.wm.save_as_mainfile(filepath=str(path), copy=True, compress=True)


def _build_scene(tmp: Path, settings: TakeSettings, full, last: int, cameras: list[Camera], radius: float):
    """Fresh file: subject (saved as subject.blend in rest pose), animation, cloth, stage, cameras."""
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)  # keeps add-ons and preferences
    scene = bpy.context.scene
    subject = build_subject(settings.body, settings.skirt_spec if settings.skirt else None, scene.collection)
    _save_copy(tmp / SUBJECT_FILE)
    scene.render.fps, scene.render.fps_base = int(FPS), 1.0
    scene.frame_start, scene.frame_end = 1, last
    keyframe_motion(subject.armature, full, 1)
    if subject.skirt is not None:
        add_cloth(subject.skirt, subject.body, 1, last)
    build_stage(scene, room_half=max(6.0, radius + 2.0))
    footage_settings(scene)
    cam_coll = bpy.data.collections.new(CAMERA_COLLECTION)
    scene.collection.children.link(cam_coll)
    for cam in cameras:
        create_camera_object(cam, cam_coll, scene, source=CALIBRATION_FILE)
    return scene, subject


def _write_truth(tmp: Path, settings: TakeSettings, scene, subject, first: int, last: int,
                 progress: Callable[[str], None]) -> None:
    """Simulate every frame, bake the cloth, write angles.csv, skirt_vertices.npz and truth.blend."""
    t_sim = time.perf_counter()
    mats, verts = simulate(scene, subject.armature, subject.skirt, 1, last, first, progress)
    if subject.skirt is not None:
        bake_cloth(scene, subject.skirt)
    progress(f"simulation: {time.perf_counter() - t_sim:.1f} s for {last} frames")
    frames = np.arange(first, last + 1)
    (tmp / "truth").mkdir()
    write_angles_csv(tmp / ANGLES_FILE, frames, FPS, body_angles(mats))
    if verts is not None:
        faces = np.array([p.vertices[:] for p in subject.skirt.data.polygons], dtype=np.int32)
        write_skirt_vertices(tmp / SKIRT_FILE, frames, verts, faces, settings.skirt_spec.rings,
                             settings.skirt_spec.columns)
    scene.frame_set(first)
    _save_copy(tmp / TRUTH_BLEND)


def _render_footage(tmp: Path, settings: TakeSettings, scene, subject, cameras: list[Camera], first: int,
                    last: int, corrupted: set[int], progress: Callable[[str], None]) -> None:
    """background/<camera>.png (subject hidden) and footage/<camera>/<frame>.png for every take frame."""
    views = make_views(cameras, scene)
    renderer = Renderer(scene)
    png = [cv2.IMWRITE_PNG_COMPRESSION, int(settings.png_compression),
           cv2.IMWRITE_PNG_STRATEGY, cv2.IMWRITE_PNG_STRATEGY_FILTERED]

    def write(path: Path, img: np.ndarray) -> None:
        if not cv2.imwrite(str(path), img, png):
            raise OSError(f"{path}: could not write the image")

    try:
        (tmp / "background").mkdir()
        hidden = [o for o in (subject.body, subject.skirt) if o is not None]
        for o in hidden:
            o.hide_render = True
        scene.frame_set(first)
        for view in views:
            write(tmp / "background" / f"{view.camera.name}.png", renderer.render(view))
        for o in hidden:
            o.hide_render = False
        for view in views:
            (tmp / "footage" / view.camera.name).mkdir(parents=True)
        t_render = time.perf_counter()
        n = last - first + 1
        for k, f in enumerate(range(first, last + 1)):
            scene.frame_set(f)
            for i, view in enumerate(views):
                img = degrade(renderer.render(view), settings.noise, settings.seed, i, f, corrupted)
                write(tmp / "footage" / view.camera.name / f"{f:06d}.png", img)
            if k % 10 == 0 or k == n - 1:
                per = (time.perf_counter() - t_render) / (k + 1)
                progress(f"rendered frame {f} ({k + 1}/{n}), {per:.2f} s per {len(views)}-view frame")
    finally:
        renderer.close()
        remove_views(views)


def _manifest(name: str, settings: TakeSettings, cameras: list[Camera], first: int, last: int, radius: float,
              corrupted: set[int], seconds: float) -> TakeManifest:
    synthetic = {"generator": "drapecap.sample_scenes", "motion": settings.motion, "skirt": settings.skirt,
                 "noise": settings.noise or "none", "distortion": settings.distortion, "seed": settings.seed,
                 "preroll_frames": settings.preroll, "camera_layout": settings.layout, "camera_ring_radius_m": radius,
                 "corrupt_frames": sorted(corrupted), "generation_seconds": round(seconds, 1),
                 "anthropometry": {k: float(v) for k, v in asdict(settings.body).items()}}
    if settings.skirt:
        synthetic["skirt_spec"] = asdict(settings.skirt_spec)
    return TakeManifest(
        name=name, fps=FPS, frame_start=first, frame_end=last, calibration=CALIBRATION_FILE,
        subject=SUBJECT_FILE, armature=ARMATURE_NAME, body=BODY_NAME, skirt=SKIRT_NAME if settings.skirt else "",
        cameras={c.name: CameraFootage(footage=f"footage/{c.name}/{FRAME_FIELD}.png",
                                       background=f"background/{c.name}.png") for c in cameras},
        truth=TakeTruth(blend=TRUTH_BLEND, angles=ANGLES_FILE, skirt_vertices=SKIRT_FILE if settings.skirt else ""),
        synthetic=synthetic)


def generate_take(out: Path | str, settings: TakeSettings | None = None, overwrite: bool = False,
                  progress: Callable[[str], None] = print) -> Path:
    """Write a take folder at ``out`` (see module docstring); returns its path.

    Raises ValueError (bad settings), motions.MotionError (unknown motion, unusable BVH) and
    FileExistsError (``out`` exists and not ``overwrite``) before anything is written.
    """
    t_start = time.perf_counter()
    settings = settings or TakeSettings()
    settings.check()
    out = Path(out)
    if out.exists() and not overwrite:
        raise FileExistsError(f"{out}: already exists (use overwrite to replace it)")
    motion = make_motion(settings.motion, settings.frames, settings.body)
    n = motion.n_frames
    if n < settings.frames:
        progress(f"note: the motion has only {n} frames at {FPS:g} fps (asked for {settings.frames})")
    full = with_preroll(motion, settings.preroll, settings.body)
    first, last = settings.preroll + 1, settings.preroll + n
    cameras, radius = _fit_cameras(settings, full)
    w, h = settings.size
    lens = " with distortion" if settings.distortion else ""
    progress(f"cameras: {settings.layout} layout of radius {radius:.1f} m, {w}x{h}{lens}")
    corrupted = (set(corrupt_frames(range(first, last + 1), settings.seed)) if settings.noise in ("corrupt", "paper")
                 else set())
    with atomic_directory(out, overwrite=overwrite) as tmp:
        scene, subject = _build_scene(tmp, settings, full, last, cameras, radius)
        _write_truth(tmp, settings, scene, subject, first, last, progress)
        _render_footage(tmp, settings, scene, subject, cameras, first, last, corrupted, progress)
        export_pose2sim(cameras, tmp / CALIBRATION_FILE)
        manifest = _manifest(out.name, settings, cameras, first, last, radius, corrupted,
                             time.perf_counter() - t_start)
        write_text_atomic(tmp / TAKE_FILE, dumps_manifest(manifest))
    progress(f"take written to {out} in {time.perf_counter() - t_start:.1f} s ({n} frames x {len(cameras)} cameras, "
             f"{w}x{h})")
    return out


def generate_tiny_take(out: Path | str, motion: str = "dance", frames: int = 4, size: tuple[int, int] = (160, 120),
                       skirt: bool = True, distortion: bool = True, noise: str | None = None, preroll: int = 24,
                       overwrite: bool = True, progress: Callable[[str], None] = lambda _msg: None) -> Path:
    """A take small enough for tests (a few seconds): by default 4 frames, 160x120, skirt, distortion."""
    return generate_take(out, TakeSettings(motion=motion, frames=frames, size=size, skirt=skirt, noise=noise,
                                           distortion=distortion, preroll=preroll), overwrite=overwrite,
                         progress=progress)


DEMO_DIR = Path(__file__).resolve().parent / "demo_take"
DEMO_SETTINGS = TakeSettings(motion="walk", frames=60, size=(640, 480), skirt=True, preroll=24, png_compression=9)


def generate_demo_take(out: Path | str = DEMO_DIR, progress: Callable[[str], None] = print) -> Path:
    """The committed sample ``sample_scenes/demo_take``: one 1 s walk cycle, 4 cameras, 640x480, skirt (~14 MB)."""
    return generate_take(out, DEMO_SETTINGS, overwrite=True, progress=progress)
