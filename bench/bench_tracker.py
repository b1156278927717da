"""Track synthetic takes and print accuracy against their truth and the time per frame per stage.

    .venv/bin/python bench/bench_tracker.py --generate walk,dance,knee_up,knee_bend --frames 240 [--no-skirt]
    .venv/bin/python bench/bench_tracker.py --takes TAKE_DIR [TAKE_DIR ...]

Generated takes are cached under ~/.cache/drapecap-bench (or --cache). Per take it prints the mean and
95th-percentile absolute error of knee flexion, hip flexion / abduction / rotation and ankle angles (both
legs pooled, degrees), the lost frames (knee error > 10 deg), the mean silhouette IoU and the mean seconds
per frame of every tracker stage.
"""

from __future__ import annotations

import argparse
import sys
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

from drapecap.core.threads import single_threaded_blas

single_threaded_blas()  # before numpy loads

import numpy as np  # noqa: E402

STEADY_AFTER = 5


@contextmanager
def patched(*replacements: tuple[object, str, object]) -> Iterator[None]:
    """For the ``with`` block, attribute ``name`` of each ``(owner, name, value)`` is ``value``; the originals are
    restored after it, also when it raises (the recording benches watch the tracker's calls this way)."""
    saved = [(owner, name, getattr(owner, name)) for owner, name, _ in replacements]
    for owner, name, value in replacements:
        setattr(owner, name, value)
    try:
        yield
    finally:
        for owner, name, value in saved:
            setattr(owner, name, value)


def generate(motions: list[str], frames: int, size: tuple[int, int], skirt: bool, cache: Path, noise: str | None,
             distortion: bool) -> list[Path]:
    from drapecap.sample_scenes.generate import TakeSettings

    out = []
    for motion in motions:
        name = f"{motion.replace(':', '_').replace('/', '_')}_{frames}f_{size[0]}x{size[1]}" \
               f"{'_skirt' if skirt else '_noskirt'}{'_' + noise if noise else ''}{'_dist' if distortion else ''}"
        out.append(cached_take(cache / name, TakeSettings(motion=motion, frames=frames, size=size, skirt=skirt,
                                                          noise=noise, distortion=distortion)))
    return out


def cached_take(path: Path, settings) -> Path:
    """``path``, the take generated there with ``settings`` (a TakeSettings) unless it already holds one."""
    from drapecap.sample_scenes.generate import generate_take

    if not (path / "take.toml").is_file():
        print(f"generating {path} ...", flush=True)
        generate_take(path, settings, overwrite=True, progress=lambda m: None)
    return path


def bench_take(take: Path, frames: str, segmentation: bool, cloth: bool = True, keep_angles: bool = False,
               overrides: dict | None = None, poses_dir: Path | None = None) -> dict:
    """Track one take with the core tracker (stage timings kept) and score it against its truth.

    With ``keep_angles`` the row also holds "angles": the tracked clinical angles, name -> (F,) degrees.
    ``overrides``: TrackerSettings fields by dotted name ({"tilt.search_deg": 8.0, "cloth.ring_coupling_every": 5});
    ``poses_dir``: the tracked (F, P) poses and their frames are written there as ``<take>_<cloth|nocloth>.npz``.
    """
    import bpy

    from drapecap.cli.evaluate import STAGES, evaluate_poses
    from drapecap.cli.track import prepare_scene, resolve_inputs
    from drapecap.core.tracker.track import track
    from drapecap.adapters.track_session import build_session

    spec = resolve_inputs(argparse.Namespace(take=str(take)))
    a, b = prepare_scene(spec, frames)
    session = build_session(bpy.context.scene, spec["armature"], spec["body"], a, b,
                            skirt_name=spec.get("skirt", "") if cloth else "")
    skirt_truth = _skirt_truth(take, spec, session) if session.model.skirt is not None else None
    results = []
    t0 = time.perf_counter()
    for r in track(session.model, session.cameras, session.read_images, session.frames,
                   tracker_settings({"segmentation.enabled": segmentation, **(overrides or {})}),
                   plates=session.plates):
        results.append(r)
        print(f"  {take.name} frame {r.frame}: IoU {np.nanmean(r.iou):.3f}, {r.timings.get('total', 0):.2f} s",
              flush=True)
    wall = time.perf_counter() - t0
    session.close()
    poses = np.array([r.pose for r in results])
    if poses_dir is not None:
        poses_dir.mkdir(parents=True, exist_ok=True)
        np.savez(poses_dir / f"{take.name}_{'cloth' if cloth else 'nocloth'}.npz", frames=[r.frame for r in results],
                 poses=poses)
    out = evaluate_poses(session.subject, [r.frame for r in results], poses, spec["truth_angles"])
    if keep_angles:
        from drapecap.core.tracker.metrics import chain_angles_deg
        out["angles"] = chain_angles_deg(session.subject, poses)
    out["iou"] = float(np.nanmean([r.iou for r in results]))
    out["frames"] = len(results)
    out["wall_s_per_frame"] = wall / max(1, len(results))
    for stage in STAGES:
        out[f"t_{stage}"] = float(np.mean([r.timings.get(stage, 0.0) for r in results]))
    # the first frame carries the automatic search; "steady" is the per-frame time once tracking runs
    out["first_frame_s"] = float(results[0].timings.get("total", 0.0)) if results else float("nan")
    steady = [r.timings.get("total", 0.0) for r in results[STEADY_AFTER:]]
    out["steady_s_per_frame"] = float(np.mean(steady)) if steady else float("nan")
    if skirt_truth is not None:
        out.update(skirt_errors(results, *skirt_truth))
    return out


def _skirt_truth(take: Path, spec: dict, session):
    """(coords of the skirt mesh's vertices on the grid, truth frames, (F, V, 3) truth vertices, faces) or None."""
    import bpy

    from drapecap.core.cloth.frame import transform_points
    from drapecap.core.cloth.transfer import grid_coordinates
    from drapecap.core.take import read_manifest, read_skirt_vertices
    from drapecap.adapters.rig_data import read_rest_shape

    m = read_manifest(take)
    if not m.truth.skirt_vertices:
        return None
    truth = read_skirt_vertices(take / m.truth.skirt_vertices)
    rest, _ = read_rest_shape(bpy.data.objects[spec["skirt"]], bpy.data.objects[spec["armature"]])
    if len(rest) != truth["vertices"].shape[1]:
        return None
    sk = session.model.skirt
    coords = grid_coordinates(transform_points(sk.pelvis_rest, sk.grid.local), rest)
    faces = truth["faces"]
    tris = np.concatenate([faces[:, [0, 1, 2]], faces[:, [0, 2, 3]]]) if faces.shape[1] == 4 else faces
    return coords, truth["frames"], truth["vertices"], tris


def skirt_distances(positions: np.ndarray, coords, true: np.ndarray, tris: np.ndarray,
                    surface: bool = True) -> tuple[float, float | None]:
    """Mean distance (metres) of a draped (R, C, 3) grid, carried to the skirt mesh's vertices (``coords``), from
    the physically simulated (V, 3) vertices ``true``: per vertex (same vertex) and, with ``surface``, surface to
    surface over the (M, 3) triangles ``tris`` (symmetric nearest point; None without)."""
    from drapecap.core.cloth.transfer import interpolate_grid
    from drapecap.core.mesh import exact_distance

    draped = interpolate_grid(positions, coords.ring, coords.column)
    true = np.asarray(true, dtype=float)
    per_vertex = float(np.linalg.norm(draped - true, axis=1).mean())
    if not surface:
        return per_vertex, None
    return per_vertex, 0.5 * float(exact_distance(draped, true, tris).mean() + exact_distance(true, draped, tris).mean())


def skirt_errors(results, coords, frames, vertices, tris) -> dict:
    """Mean distance (mm) of the draped skirt, carried to the skirt mesh's vertices, from the physically
    simulated one: per vertex (same vertex) and surface to surface (symmetric nearest point); one draping's ms
    (each frame's final draping: mean and slowest)."""
    per_vertex, surface, drape_ms = [], [], []
    row = {int(f): i for i, f in enumerate(frames)}
    for r in results:
        if r.skirt is None or r.frame not in row:
            continue
        v, s = skirt_distances(r.skirt.result.positions, coords, vertices[row[r.frame]], tris)
        per_vertex.append(v)
        surface.append(s)
        drape_ms.append(1000 * r.skirt.result.times.get("total", np.nan))
    return {"skirt_vertex_mm": 1000 * float(np.mean(per_vertex)), "skirt_surface_mm": 1000 * float(np.mean(surface)),
            "drape_ms": float(np.mean(drape_ms)), "drape_ms_max": float(np.max(drape_ms))}


def parse_setting(text: str, defaults=None) -> tuple[str, object]:
    """"name=value" -> (name, value) for a field of the ``defaults`` dataclass (TrackerSettings() when None), by
    dotted name for nested settings ("tilt.search_deg=8"): a number cast to the field's type, a boolean, or None."""
    if defaults is None:
        from drapecap.core.tracker.settings import TrackerSettings

        defaults = TrackerSettings()
    name, _, value = text.partition("=")
    name = name.strip()
    default = defaults
    for part in name.split("."):
        if not hasattr(default, part):
            raise SystemExit(f"{text}: {type(default).__name__} has no field {part!r}")
        default = getattr(default, part)
    if value == "None":
        return name, None
    kind = float if default is None or isinstance(default, float) else type(default)
    return name, (value.lower() in ("1", "true", "yes") if kind is bool else kind(float(value)))


def with_overrides(settings, overrides: dict):
    """The dataclass ``settings`` with fields replaced by dotted name ({"tilt.search_deg": 8.0}), nested ones too."""
    from dataclasses import replace

    top: dict = {}
    nested: dict[str, dict] = {}
    for name, value in overrides.items():
        head, _, rest = name.partition(".")
        if rest:
            nested.setdefault(head, {})[rest] = value
        else:
            top[head] = value
    top.update({head: with_overrides(getattr(settings, head), sub) for head, sub in nested.items()})
    return replace(settings, **top)


def tracker_settings(overrides: dict):
    """TrackerSettings() with ``overrides`` by dotted name."""
    from drapecap.core.tracker.settings import TrackerSettings

    return with_overrides(TrackerSettings(), overrides)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--takes", nargs="*", default=[], help="existing take folders")
    p.add_argument("--generate", default="", help="comma-separated motions to generate (walk,dance,knee_up,knee_bend)")
    p.add_argument("--frames", type=int, default=240, help="frames per generated take")
    p.add_argument("--track", default="", help="A:B frames to track (default: the whole take)")
    p.add_argument("--size", default="640x480")
    p.add_argument("--skirt", action="store_true", help="generate takes with the physical skirt")
    p.add_argument("--noise", default=None, choices=[None, "pixels", "boxes", "corrupt", "paper"])
    p.add_argument("--no-distortion", action="store_true")
    p.add_argument("--no-segmentation", action="store_true", help="plate differences instead of level sets")
    p.add_argument("--cloth", default="on", choices=["on", "off", "both"],
                   help="track skirt takes with the cloth model, without it, or both (the ablation)")
    p.add_argument("--cache", default=str(Path.home() / ".cache" / "drapecap-bench"))
    p.add_argument("--set", nargs="*", default=[], metavar="NAME=VALUE",
                   help="tracker settings to override by dotted name (numbers or None), e.g. skirt.weight=0.5, "
                        "tilt.search_deg=8, cloth.ring_coupling_every=5 (core.tracker.settings.TrackerSettings)")
    p.add_argument("--poses", default="", help="folder to write the tracked poses to (one .npz per take)")
    args = p.parse_args(argv)
    overrides = dict(parse_setting(kv) for kv in args.set)
    size = tuple(int(v) for v in args.size.split("x"))
    takes = [Path(t) for t in args.takes]
    if args.generate:
        takes += generate(args.generate.split(","), args.frames, size, args.skirt, Path(args.cache), args.noise,
                          not args.no_distortion)
    if not takes:
        p.error("nothing to benchmark: give --takes or --generate")
    rows = {}
    for take in takes:
        for cloth in ((True, False) if args.cloth == "both" else (args.cloth == "on",)):
            name = take.name + ("" if args.cloth != "both" else ("_cloth" if cloth else "_nocloth"))
            rows[name] = bench_take(take, args.track, not args.no_segmentation, cloth, overrides=overrides,
                                    poses_dir=Path(args.poses) if args.poses else None)
    from drapecap.cli.evaluate import print_table

    print()
    print_table(rows)
    print(f"\n| take | first frame (s) | steady s/frame (frames after the first {STEADY_AFTER}) |\n|---|---|---|")
    for name, r in rows.items():
        print(f"| {name} | {r['first_frame_s']:.1f} | {r['steady_s_per_frame']:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
