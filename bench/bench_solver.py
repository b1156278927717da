"""Record every pose solve the tracker does on a take, then re-solve the recorded calls with each solver method.

``record`` tracks a take (from its first frame, so that the poses are the tracker's own) and keeps the inputs of
every ``solve_pose`` call of ``core/tracker/fit.py`` (of a ``--window`` of frames, when given): the skin (body, or
body and draped skirt), the correspondences, the start pose, the solver options and the temporal prior (about 0.5 MB
a solve; a tracked frame has about 100 solves, the first frame's search and start hypotheses over 1000).
``replay`` re-solves each recorded call alone with every ``SolverOptions.method`` (Cholesky of the normal
equations, Householder QR, SVD least squares), fastest of ``--repeat`` runs, and prints the system's size, the
iterations, the milliseconds per solve per method and the largest difference of the solved poses between the
methods.

Run:
  .venv/bin/python bench/bench_solver.py record TAKE --track 61:63 [--window 62:63] --out solves.pkl
  .venv/bin/python bench/bench_solver.py replay solves.pkl [--repeat 3] [--largest 10]
"""

from __future__ import annotations

import argparse
import copy
import pickle
import sys
import time
from dataclasses import replace
from pathlib import Path

from drapecap.core.threads import single_threaded_blas

single_threaded_blas()  # before numpy loads

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))  # bench_tracker, beside this file

METHODS = ("cholesky", "qr", "lstsq")


def record(take: Path, out: Path, frames: str = "", window: tuple[int, int] | None = None) -> int:
    """Track ``take`` (``frames`` "A:B", default all) and pickle the inputs of every pose solve (of the frames in
    ``window`` only, when given; the first frame's search counts as the first frame)."""
    import bench_tracker

    import drapecap.core.tracker.fit as fit
    import drapecap.core.tracker.track as tracking

    # the competing start hypotheses track several frames before the first result is yielded, so the frame of a
    # solve is taken from the track_frame call it is part of; before the first one it is the first frame's search
    current = {"frame": None, "search": True}
    calls: list[dict] = []
    track, track_frame, solve_pose = tracking.track, tracking.track_frame, fit.solve_pose

    def track_noting_start(model, cameras, read_images, frame_list, *args, **kwargs):
        frame_list = list(frame_list)
        current.update(frame=frame_list[0] if frame_list else None, search=True)
        return track(model, cameras, read_images, frame_list, *args, **kwargs)

    def track_frame_noting(model, cameras, images, plates, frame, *args, **kwargs):
        current.update(frame=frame, search=False)
        return track_frame(model, cameras, images, plates, frame, *args, **kwargs)

    def solve_recording(model, corr, x0, options=None, prior=None):
        x0 = np.array(x0, dtype=np.float64)
        t = time.perf_counter()
        sol = solve_pose(model, corr, x0, options, prior)
        ms = 1000 * (time.perf_counter() - t)
        f = current["frame"]
        if window is None or (f is not None and window[0] <= f <= window[1]):
            calls.append({"frame": f, "search": current["search"], "model": model, "corr": copy.deepcopy(corr),
                          "x0": x0, "options": copy.deepcopy(options), "prior": copy.deepcopy(prior),
                          "iterations": sol.iterations, "ms": ms})
        return sol

    with bench_tracker.patched((tracking, "track", track_noting_start), (tracking, "track_frame", track_frame_noting),
                               (fit, "solve_pose", solve_recording)):
        row = bench_tracker.bench_take(take, frames, True, True)
    if not calls:
        raise SystemExit(f"{take}: no pose solve recorded" + (f" in frames {window[0]}-{window[1]}" if window else ""))
    with open(out, "wb") as fh:
        pickle.dump({"take": str(take), "calls": calls}, fh)
    rows = [system_size(c)[0] for c in calls]
    print(f"{take.name}: knee {row['knee_flexion_mean']:.2f}, hip {row['hip_flexion_mean']:.2f}, lost "
          f"{int(row['lost_frames'])}; {len(calls)} pose solves ({sum(c['search'] for c in calls)} of the search) in "
          f"frames {min(c['frame'] for c in calls)}-{max(c['frame'] for c in calls)} ({min(rows)}-{max(rows)} rows, "
          f"{np.mean([c['ms'] for c in calls]):.2f} ms mean while tracking) -> {out}")
    return 0


def system_size(call: dict) -> tuple[int, int]:
    """(rows, unknowns) of the stacked least-squares system of a recorded call, as ``solve_pose`` builds it:
    3 rows per correspondence, one per non-zero prior weight and one for a weighted tilt prior."""
    rows = 3 * len(call["corr"])
    prior = call["prior"]
    if prior is not None:
        rows += int(np.count_nonzero(np.asarray(prior.weights) > 0))
        rows += int(prior.tilt is not None and prior.tilt.weight > 0)
    return rows, int(np.asarray(call["x0"]).size)


def replay(path: Path, repeat: int, largest: int) -> int:
    """Re-solve the recorded calls (the ``largest`` by rows, 0: all) with every method and print the table:
    one row per frame (the first frame's search apart) and one for all replayed calls."""
    from drapecap.core.pose.solver import SolverOptions, solve_pose

    with open(path, "rb") as fh:
        rec = pickle.load(fh)
    calls = rec["calls"]
    order = sorted(range(len(calls)), key=lambda i: -system_size(calls[i])[0])
    chosen = sorted(order[:largest]) if largest else list(range(len(calls)))
    groups: dict[str, list[dict]] = {}
    for i in chosen:
        c = calls[i]
        base = c["options"] or SolverOptions()
        out = {"size": system_size(c), "ms": {}, "iterations": {}}
        poses = {}
        for m in METHODS:
            options = replace(base, method=m)
            best = np.inf
            for _ in range(repeat):
                t = time.perf_counter()
                sol = solve_pose(c["model"], c["corr"], c["x0"], options, c["prior"])
                best = min(best, time.perf_counter() - t)
            out["ms"][m], out["iterations"][m], poses[m] = 1000 * best, sol.iterations, sol.pose
        out["diff"] = max(float(np.max(np.abs(poses[m] - poses[METHODS[0]]))) for m in METHODS[1:])
        groups.setdefault(f"{c['frame']}{' search' if c['search'] else ''}", []).append(out)
    print(f"{Path(rec['take']).name}: {len(chosen)} of {len(calls)} recorded pose solves, fastest of {repeat}")
    print("| frame | solves | rows x unknowns | iterations | " + " | ".join(f"{m} ms" for m in METHODS)
          + " | largest difference |")
    print("|---|---|---|---|" + "---|" * len(METHODS) + "---|")
    for name, rows in [*groups.items(), ("all", [r for g in groups.values() for r in g])]:
        print(f"| {name} | {len(rows)} | {_span([r['size'][0] for r in rows])} x "
              f"{_span([r['size'][1] for r in rows])} | "
              + "/".join(dict.fromkeys(f"{np.mean([r['iterations'][m] for r in rows]):.1f}" for m in METHODS)) + " | "
              + " | ".join(f"{np.mean([r['ms'][m] for r in rows]):.1f}" for m in METHODS)
              + f" | {max(r['diff'] for r in rows):.1e} |")
    print("ms: mean over the row's solves of the fastest of the repeats of each solve_pose call alone (the recorded "
          "options, method changed); iterations: mean linearisations (per method, in the order of the columns, where "
          "they differ); largest difference: the largest entry of |pose - Cholesky's pose| over the other methods "
          "(rad or m)")
    return 0


def _span(values: list[int]) -> str:
    """"a" or "a-b" for the smallest and largest of ``values``."""
    lo, hi = min(values), max(values)
    return str(lo) if lo == hi else f"{lo}-{hi}"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("record", help="track a take and record its pose solves")
    r.add_argument("take", type=Path)
    r.add_argument("--track", default="", help="A:B frames to track (default: the whole take)")
    r.add_argument("--window", default="", help="A:B frames whose pose solves are recorded (default: all)")
    r.add_argument("--out", type=Path, required=True)
    q = sub.add_parser("replay", help="re-solve recorded pose solves with each method and time them")
    q.add_argument("solves", type=Path)
    q.add_argument("--repeat", type=int, default=3)
    q.add_argument("--largest", type=int, default=0, help="replay only the N calls with the most rows (0: all)")
    args = p.parse_args(argv)
    if args.command == "record":
        a, _, b = args.window.partition(":")
        return record(args.take, args.out, args.track, (int(a), int(b)) if args.window else None)
    if args.repeat < 1 or args.largest < 0:
        raise SystemExit("--repeat must be >= 1 and --largest >= 0")
    return replay(args.solves, args.repeat, args.largest)


if __name__ == "__main__":
    sys.exit(main())
