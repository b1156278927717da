"""Record every skirt draping the tracker does on a take, then re-drape the recorded calls one by one.

The tracker drapes the skirt about 40 times a frame (after each pose step, for the wind and tilt trials);
``bench_tracker``'s "one draping" column is only the last draping of each frame. ``record`` tracks a skirt take
(from its first frame, so that the poses are the tracker's own) and keeps the inputs of every draping of a window of
frames: pelvis transform, posed body vertices, wind and warm start. ``replay`` times each recorded draping alone
(fastest of ``--repeat`` runs, nothing else in the process), optionally with changed draping settings, and reports
the mean distance of the draped skirt from the physically simulated one of the same frame.

Run:
  .venv/bin/python bench/bench_drape_calls.py record TAKE --window 95:135 --out calls.pkl [--track A:B]
  .venv/bin/python bench/bench_drape_calls.py replay calls.pkl [--every 4] [--drape NAME=VALUE ...] [--surface 2]
"""

from __future__ import annotations

import argparse
import pickle
import sys
import time
from dataclasses import replace
from pathlib import Path

from drapecap.core.threads import single_threaded_blas

single_threaded_blas()  # before numpy loads

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))  # bench_tracker, beside this file


def record(take: Path, window: tuple[int, int], out: Path, frames: str = "") -> int:
    """Track ``take`` (``frames`` "A:B", default all) and pickle the drapings of the frames in ``window``."""
    import bench_tracker

    import drapecap.core.tracker.track as tracking
    from drapecap.core.tracker.skirt_model import SkirtModel

    current = {"frame": None}
    calls: list[dict] = []
    kept: dict = {}
    track, drape, skirt_truth = tracking.track, SkirtModel.drape, bench_tracker._skirt_truth

    def track_noting_frames(model, cameras, read_images, frame_list, settings, plates=None):
        frame_list = list(frame_list)
        current["frame"] = frame_list[0] if frame_list else None
        for i, result in enumerate(track(model, cameras, read_images, frame_list, settings, plates=plates)):
            current["frame"] = frame_list[i + 1] if i + 1 < len(frame_list) else None
            yield result

    def drape_recording(self, fk, body_vertices, params, wind=None, start=None):
        draped = drape(self, fk, body_vertices, params, wind, start)
        f = current["frame"]
        if f is not None and window[0] <= f <= window[1]:
            kept.update(grid=self.grid, sampler=self.sampler, params=params)
            calls.append({"frame": f, "pelvis": self.pelvis_world(fk), "vertices": np.array(body_vertices),
                          "wind": None if wind is None else (np.array(wind.direction), float(wind.force_deg)),
                          "start": None if start is None else np.array(start),
                          "ms": 1000 * draped.result.times["total"]})
        return draped

    def truth_keeping(*args):
        kept["truth"] = skirt_truth(*args)
        return kept["truth"]

    with bench_tracker.patched((tracking, "track", track_noting_frames), (SkirtModel, "drape", drape_recording),
                               (bench_tracker, "_skirt_truth", truth_keeping)):
        row = bench_tracker.bench_take(take, frames, True, True)
    if not calls:
        raise SystemExit(f"{take}: no draping recorded in frames {window[0]}-{window[1]} (no skirt, or outside the take)")
    with open(out, "wb") as fh:
        pickle.dump({"take": str(take), "calls": calls, **kept}, fh)
    print(f"{take.name}: knee {row['knee_flexion_mean']:.2f}, hip {row['hip_flexion_mean']:.2f}, lost "
          f"{int(row['lost_frames'])}; {len(calls)} drapings in frames {window[0]}-{window[1]} "
          f"({np.mean([c['ms'] for c in calls]):.2f} ms mean while tracking) -> {out}")
    return 0


def replay(path: Path, every: int, repeat: int, drape_settings: list[str], surface: int) -> int:
    """Re-drape every ``every``-th recorded call ``repeat`` times and print the timing and distance table."""
    from bench_tracker import parse_setting, skirt_distances

    from drapecap.core.cloth import CollisionBody, Wind, drape_skirt

    with open(path, "rb") as fh:
        rec = pickle.load(fh)
    params = replace(rec["params"], **dict(parse_setting(kv, rec["params"]) for kv in drape_settings))
    truth = rec.get("truth")
    rows = {int(f): i for i, f in enumerate(truth[1])} if truth else {}
    ms, stages, sweeps, iterations, stretch, vertex, surf = [], {}, [], [], [], [], []
    for k, c in enumerate(rec["calls"][::every]):
        body = CollisionBody.from_sampler(rec["sampler"], c["vertices"])
        wind = None if c["wind"] is None else Wind(*c["wind"])
        best = np.inf
        for _ in range(repeat):
            t = time.perf_counter()
            r = drape_skirt(rec["grid"], c["pelvis"], body, params, wind, c["start"])
            best = min(best, time.perf_counter() - t)
        ms.append(1000 * best)
        for name, v in r.times.items():
            stages.setdefault(name, []).append(1000 * v)
        sweeps.append(r.reconstrain_sweeps)
        iterations.append(r.iterations)
        stretch.append(r.max_stretch)
        if c["frame"] in rows:
            coords, _, vertices, tris = truth
            v, s = skirt_distances(r.positions, coords, vertices[rows[c["frame"]]], tris,
                                   surface=bool(surface) and k % surface == 0)
            vertex.append(v)
            if s is not None:
                surf.append(s)
    ms = np.array(ms)
    print(f"{Path(rec['take']).name}: {len(ms)} of {len(rec['calls'])} recorded drapings, settings "
          f"{' '.join(drape_settings) or 'as recorded'}")
    print("| ms mean | p90 | max | drape | wind | reconstrain | iterations | sweeps | stretch left | vertex mm | surface mm |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    print(f"| {ms.mean():.2f} | {np.percentile(ms, 90):.2f} | {ms.max():.2f} | {np.mean(stages['drape']):.2f} | "
          f"{np.mean(stages['wind']):.2f} | {np.mean(stages['reconstrain']):.2f} | {np.mean(iterations):.1f} | "
          f"{np.mean(sweeps):.1f} | {np.mean(stretch):.2f} | "
          f"{1000 * np.mean(vertex) if vertex else float('nan'):.1f} | {1000 * np.mean(surf) if surf else float('nan'):.1f} |")
    print("ms: fastest of the repeats of each draping alone (drape_skirt, the collision body's build excluded); "
          "stage means in ms; vertex / surface: mean distance of the skirt mesh carried on the draped grid from the "
          "physically simulated skirt of the same frame (surface: symmetric nearest point, on every --surface-th)")
    return 0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("record", help="track a take and record its drapings")
    r.add_argument("take", type=Path)
    r.add_argument("--window", required=True, help="A:B frames whose drapings are recorded")
    r.add_argument("--track", default="", help="A:B frames to track (default: the whole take)")
    r.add_argument("--out", type=Path, required=True)
    q = sub.add_parser("replay", help="re-drape recorded drapings and time them")
    q.add_argument("calls", type=Path)
    q.add_argument("--every", type=int, default=1, help="replay every N-th recorded draping")
    q.add_argument("--repeat", type=int, default=3)
    q.add_argument("--drape", nargs="*", default=[], metavar="NAME=VALUE", help="DrapeParams fields to change")
    q.add_argument("--surface", type=int, default=0, help="surface distance on every N-th replayed draping (0: off)")
    args = p.parse_args(argv)
    if args.command == "record":
        a, _, b = args.window.partition(":")
        return record(args.take, (int(a), int(b)), args.out, args.track)
    if args.every < 1 or args.repeat < 1:
        raise SystemExit("--every and --repeat must be >= 1")
    return replay(args.calls, args.every, args.repeat, args.drape, args.surface)


if __name__ == "__main__":
    sys.exit(main())
