"""``python -m drapecap track TAKE --out OUT.blend``: track a take (or explicit files) and bake the armature."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from .blender_session import exit_on_user_error, log, open_blend, report, run_job_or_exit, save_blend

# calibrations are read Z-up (as ``import --up`` defaults), whatever the extension's Default Up Axis preference says
UP_AXIS = "+Z"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("take", nargs="?", help="take folder (with take.toml)")
    parser.add_argument("--out", required=True, help="the .blend to write")
    parser.add_argument("--frames", default="", help="A:B inclusive (default: the take's range)")
    parser.add_argument("--no-cloth", action="store_true", help="track without the cloth model")
    add_ring_coupling_argument(parser)
    parser.add_argument("--calibration", help="calibration file (instead of a take folder)")
    parser.add_argument("--footage", help="folder with one video or numbered image folder per camera")
    parser.add_argument("--subject", help="the subject .blend (armature + skinned body)")
    parser.add_argument("--armature", help="armature object name in the subject file")
    parser.add_argument("--body", help="body mesh object name in the subject file")
    parser.add_argument("--skirt", default="", help="skirt mesh object name in the subject file: draped in the fit (paper §4)")
    parser.add_argument("--background", default="", help="folder with one <camera>.png plate per camera")
    parser.add_argument("--bone-map", default="", help="JSON {role: bone} for unrecognised bone names")
    parser.add_argument("--no-segmentation", action="store_true", help="use background-plate differences only")


def add_ring_coupling_argument(parser: argparse.ArgumentParser) -> None:
    """``--ring-coupling N`` (``track`` and ``batch``): the draping option ``DrapeParams.ring_coupling_every``."""
    parser.add_argument("--ring-coupling", type=int, default=0, metavar="N",
                        help="pull the skirt's rings together every N draping iterations (0: off, the paper's draping; "
                             "better on raised thighs, 2-3x the draping time)")


def ring_coupling_problem(n: int) -> str | None:
    """Why ``--ring-coupling n`` is refused, or None when it is fine."""
    return None if n >= 0 else f"--ring-coupling {n}: expected 0 (off) or a positive iteration count"


def _inputs(args: argparse.Namespace) -> dict:
    """Resolve a take folder or the explicit arguments into one description."""
    if args.take:
        from ..core.take import read_manifest

        root = Path(args.take).resolve()
        m = read_manifest(root)
        return {
            "calibration": root / m.calibration, "subject": root / m.subject, "armature": m.armature,
            "body": m.body, "skirt": m.skirt, "frames": (m.frame_start, m.frame_end), "fps": m.fps, "truth_angles":
                root / m.truth.angles if m.truth.angles else None,
            "mapping": {cam: str((root / c.footage.format(frame=m.frame_start)).parent) for cam, c in m.cameras.items()},
            # footage files carry the take's frame numbers: the first file is scene frame ``frame_start``
            "offsets": {cam: 1 - m.frame_start for cam in m.cameras},
            "backgrounds": {cam: str(root / c.background) for cam, c in m.cameras.items() if c.background},
        }
    missing = [n for n in ("calibration", "footage", "subject", "armature", "body") if not getattr(args, n)]
    if missing:
        raise SystemExit(f"drapecap track: give a take folder, or --{' --'.join(missing)}")
    bg = Path(args.background) if args.background else None
    return {"calibration": Path(args.calibration), "subject": Path(args.subject), "armature": args.armature,
            "body": args.body, "skirt": args.skirt, "frames": None, "directory": str(Path(args.footage).resolve()),
            "background_dir": bg}


def resolve_inputs(args: argparse.Namespace) -> dict:
    """The take folder or explicit arguments, resolved; SystemExit(1) with the reason when invalid."""
    from ..core.take import TakeError

    try:
        return _inputs(args)
    except TakeError as exc:
        log(f"drapecap track: {exc}")
        raise SystemExit(1) from None


def prepare_scene(spec: dict, frames: str = "") -> tuple[int, int]:
    """Open the subject, import cameras, footage and plates; returns the frame range to track."""
    import bpy

    from ..adapters.camera_import import import_cameras
    from ..adapters.footage_import import import_footage

    open_blend(spec["subject"])
    scene = bpy.context.scene
    with exit_on_user_error():
        import_cameras(scene, str(spec["calibration"]), up_axis=UP_AXIS, report=report)
        if "mapping" in spec:
            import_footage(scene, mapping=spec["mapping"], offsets=spec["offsets"], report=report)
        else:
            import_footage(scene, directory=spec["directory"], report=report)
    _set_backgrounds(spec)
    if spec.get("fps"):
        scene.render.fps, scene.render.fps_base = max(1, round(spec["fps"])), max(1, round(spec["fps"])) / spec["fps"]
    if frames:
        a, b = (int(v) for v in frames.split(":"))
    elif spec["frames"]:
        a, b = spec["frames"]
    else:
        a, b = scene.frame_start, scene.frame_end
    scene.frame_start, scene.frame_end = a, b
    return a, b


def run(args: argparse.Namespace) -> int:
    import bpy

    from ..adapters.tracking import track_armature

    problem = ring_coupling_problem(args.ring_coupling)
    if problem:
        log(f"drapecap track: {problem}")
        return 2
    spec = resolve_inputs(args)
    a, b = prepare_scene(spec, args.frames)
    scene = bpy.context.scene
    start = time.perf_counter()
    log(f"drapecap track: frames {a}-{b}, {len([o for o in scene.objects if o.type == 'CAMERA'])} cameras")
    skirt = "" if args.no_cloth else spec.get("skirt", "")
    out = Path(args.out).resolve()
    with exit_on_user_error():
        job = track_armature(scene, spec["armature"], spec["body"], frame_start=a, frame_end=b, bone_map=args.bone_map,
                             use_segmentation=not args.no_segmentation, skirt=skirt,
                             cache_path=str(skirt_cache_path(out, skirt)) if skirt else "",
                             ring_coupling=args.ring_coupling)
    run_job_or_exit(job, "tracking")
    elapsed = time.perf_counter() - start
    path = save_blend(args.out)
    log(f"drapecap track: wrote {path} ({b - a + 1} frames in {elapsed:.1f} s, {elapsed / (b - a + 1):.2f} s/frame)")
    return 0


def skirt_cache_path(out_blend: Path, skirt: str) -> Path:
    """The .pc2 beside OUT.blend that the skirt's Mesh Cache modifier reads: ``<out>.<skirt>.pc2``."""
    import bpy

    return out_blend.with_name(f"{out_blend.stem}.{bpy.path.clean_name(skirt)}.pc2")


def _set_backgrounds(spec: dict) -> None:
    """Record each camera's clean plate (take: background/<camera>.png) on its camera object."""
    import bpy

    from ..adapters import custom_properties as props
    from ..adapters.scene_cameras import scene_cameras

    for obj in scene_cameras(bpy.context.scene):
        name = str(obj.get(props.CAMERA_NAME, obj.name))
        path = spec.get("backgrounds", {}).get(name)
        if path is None and spec.get("background_dir"):
            candidate = Path(spec["background_dir"]) / f"{name}.png"
            path = str(candidate) if candidate.is_file() else None
        if path:
            obj[props.BACKGROUND] = path
