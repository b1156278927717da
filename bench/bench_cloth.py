"""Benchmark of kinematic cloth draping (core/cloth): structure build, draping, wind, reconstraining.

A 20 x 48 skirt (960 particles) on a two-cylinder legs body (2004 vertices, 4000 triangles) in
three poses, without and with a frontal wind; every time is the mean over ``--runs`` runs (default
20) on this machine, with the process CPU time beside it.  Each case is draped cold (from the skirt's
rest shape, as on a take's first frame) and warm (from the draping of the pose 2 degrees of hip motion
earlier, as the tracker re-drapes frame to frame).  Also reports how many reconstraining
sweeps each case needs to meet the stretch threshold, and measures the collision body's accuracy
against the exact signed distance of the solid cylinders.

Run: ``.venv/bin/python bench/bench_cloth.py [--runs 20]``
"""

from __future__ import annotations

import argparse
import os
import time
from dataclasses import replace

from drapecap.core.threads import single_threaded_blas

single_threaded_blas()  # before numpy loads

import numpy as np  # noqa: E402

from drapecap.core.cloth import CollisionBody, DrapeParams, SurfaceSampler, Wind, drape_skirt, skirt_from_measures
from drapecap.core.cloth.primitives import capped_cylinder_sd, legs_body

POSES = {
    "standing": {},
    "legs apart 20 deg": {"hip_abduction_deg": (20.0, 20.0)},
    "left leg raised 60 deg": {"hip_flexion_deg": (60.0, 0.0)},
}
# the pose a frame earlier, for the warm-started re-draping the tracker does (2 deg of hip motion)
PREVIOUS = {
    "standing": {"hip_flexion_deg": (2.0, -2.0)},
    "legs apart 20 deg": {"hip_abduction_deg": (18.0, 18.0)},
    "left leg raised 60 deg": {"hip_flexion_deg": (58.0, 0.0)},
}
PELVIS = np.eye(4)
PELVIS[2, 3] = 0.9


def _mean_ms(f, runs: int) -> tuple[float, object]:
    out = f()  # warm-up
    t = time.perf_counter()
    for _ in range(runs):
        out = f()
    return (time.perf_counter() - t) / runs * 1e3, out


def machine_probe(ops: int = 20000) -> float:
    """Microseconds per small numpy operation (adding a scalar to a (20, 48, 3) array, the size of a skirt grid):
    the draping is thousands of such calls, so its time follows this figure when the machine's speed changes."""
    a = np.zeros((20, 48, 3))
    t = time.perf_counter()
    for _ in range(ops):
        a + 1.0
    return (time.perf_counter() - t) / ops * 1e6


def bench_draping(runs: int) -> None:
    skirt = skirt_from_measures(1.3, 1.9, 0.6, rings=20, columns=48)
    V0, F, _, _ = legs_body()
    sampler_ms, sampler = _mean_ms(lambda: SurfaceSampler(V0, F, 0.02), runs)
    params = DrapeParams()
    print(f"skirt {skirt.shape[0]} x {skirt.shape[1]} = {skirt.local.shape[0] * skirt.local.shape[1]} particles; "
          f"body {V0.shape[0]} vertices, {F.shape[0]} triangles, {sampler.Ws.shape[0]} surface samples")
    print(f"once per body mesh: SurfaceSampler {sampler_ms:.2f} ms\n")
    head = (f"{'pose':24s} {'wind':>14s} {'build':>6s} {'drape':>6s} {'wind':>6s} {'recon':>6s} {'b+d+r':>6s}"
            f" {'min':>6s} {'cpu':>6s} {'cpu min':>7s} {'iters':>5s} {'lifted':>6s} {'stretch':>14s} {'sweeps':>6s}"
            f" {'to meet':>7s} {'min sd':>7s}")
    print(head + "\n" + "-" * len(head))
    for name, pose in POSES.items():
        V, F, _, axes = legs_body(**pose)
        build_ms, body = _mean_ms(lambda: CollisionBody.from_sampler(sampler, V), runs)
        Vp, _, _, _ = legs_body(**PREVIOUS[name])
        previous = CollisionBody.from_sampler(sampler, Vp)
        for wind, warm in ((None, False), (Wind(np.array([0.0, 1.0, 0.0]), 15.0), False), (None, True)):
            # warm: the skirt draped on the previous pose is where this draping starts
            start = drape_skirt(skirt, PELVIS, previous, params).draped_local if warm else None
            times = {"drape": 0.0, "wind": 0.0, "reconstrain": 0.0, "total": 0.0}
            r = drape_skirt(skirt, PELVIS, body, params, wind, start)
            cpu, each = [], []
            for _ in range(runs):
                c = time.process_time()
                r = drape_skirt(skirt, PELVIS, body, params, wind, start)
                cpu.append((time.process_time() - c) * 1e3)
                each.append((r.times["total"] - r.times["wind"]) * 1e3)
                for k in times:
                    times[k] += r.times[k] * 1e3 / runs
            exact = np.minimum(*(capped_cylinder_sd(r.positions[1:].reshape(-1, 3), a[0], a[1], 0.08) for a in axes))
            # sweeps reconstraining needs to meet the threshold here (at most 300)
            long = drape_skirt(skirt, PELVIS, body, replace(params, reconstrain_iterations=300), wind, start)
            meet = f"{long.reconstrain_sweeps}" if long.max_stretch <= params.max_stretch + 1e-9 else "never"
            label = ("none" if wind is None else "front 15") + (" warm" if warm else "")
            print(f"{name:24s} {label:>14s} {build_ms:6.2f} {times['drape']:6.2f} {times['wind']:6.2f} "
                  f"{times['reconstrain']:6.2f} {build_ms + times['total'] - times['wind']:6.2f} "
                  f"{build_ms + min(each):6.2f} "
                  f"{np.mean(cpu):6.2f} {np.min(cpu):7.2f} {r.iterations:5d} {r.lifted_columns:6d} "
                  f"{r.stretch_before:6.2f} -> {r.max_stretch:4.2f} {r.reconstrain_sweeps:6d} {meet:>7s} "
                  f"{exact.min() * 1e3:5.1f}mm")
    print("\ntimes in ms, mean wall clock per stage; b+d+r = build + the whole drape_skirt call except the wind"
          " stage (drape, reconstrain and the result's diagnostics: the 20 ms target); min = build + the fastest of"
          " the runs' drape_skirt calls (without the wind stage); cpu, cpu min = process CPU time of the whole drape_skirt call (wind included), mean and"
          " fastest run (less affected by other jobs); build = CollisionBody.from_sampler for the pose;"
          f" stretch = largest free edge / rest before -> after reconstraining (threshold {params.max_stretch},"
          f" {params.reconstrain_iterations} sweeps at most); to meet = sweeps needed with a budget of 300;"
          " min sd = exact distance of the closest unpinned particle to the solid legs")


def _triangulate(faces: list[tuple[int, ...]]) -> np.ndarray:
    return np.array([(f[0], f[k], f[k + 1]) for f in faces for k in range(1, len(f) - 1)], dtype=np.int64)


def bench_subject(runs: int) -> None:
    """The synthetic subject's body and skirt meshes (sample_scenes.meshes, rest pose)."""
    try:
        from drapecap.sample_scenes.anthropometry import Anthropometry, SkirtSpec
        from drapecap.sample_scenes.meshes import body_mesh, skirt_mesh
    except ImportError as exc:  # another package of the project; optional here
        print(f"\nsynthetic subject: skipped ({exc})")
        return
    from drapecap.core.cloth import skirt_from_mesh
    from drapecap.core.mesh import exact_distance

    body, spec = Anthropometry(), SkirtSpec()
    bm, sm = body_mesh(body), skirt_mesh(spec, body)
    Vb, Fb = bm.vertices, _triangulate(bm.faces)
    pelvis = np.eye(4)
    pelvis[2, 3] = body.waist_height
    grid_ms, grid = _mean_ms(lambda: skirt_from_mesh(sm.vertices, _triangulate(sm.faces), 20, 48, pelvis), runs)
    sampler_ms, sampler = _mean_ms(lambda: SurfaceSampler(Vb, Fb, 0.02), max(1, runs // 4))
    build_ms, cbody = _mean_ms(lambda: CollisionBody.from_sampler(sampler, Vb), runs)
    total = 0.0
    for _ in range(runs):
        r = drape_skirt(grid, pelvis, cbody)
        total += r.times["total"] * 1e3 / runs
    d = exact_distance(r.positions[1:].reshape(-1, 3), Vb, Fb)
    print(f"\nsynthetic subject (sample_scenes.meshes, rest pose): body {Vb.shape[0]} vertices, {Fb.shape[0]} "
          f"triangles ({sampler.flipped_faces} re-wound outward), skirt mesh {sm.vertices.shape[0]} vertices")
    print(f"  skirt_from_mesh 20 x 48 {grid_ms:.2f} ms; SurfaceSampler {sampler_ms:.2f} ms (once); "
          f"pose build {build_ms:.2f} ms; drape_skirt {total:.2f} ms; build + drape {build_ms + total:.2f} ms")
    print(f"  iterations {r.iterations}, lifted columns {r.lifted_columns}, stretch {r.stretch_before:.2f} -> "
          f"{r.max_stretch:.2f}, closest particle {d.min() * 1e3:.1f} mm from the body mesh")


def bench_collision(runs: int) -> None:
    V, F, _, axes = legs_body()
    rng = np.random.default_rng(0)
    P = rng.uniform([-0.3, -0.3, 0.2], [0.3, 0.3, 0.95], (20000, 3))
    exact = np.minimum(*(capped_cylinder_sd(P, a[0], a[1], 0.08) for a in axes))
    near = np.abs(exact) < 0.05
    smooth = near & (P[:, 2] < 0.8)  # away from the sharp rims of the hip caps
    Q = P[near][:1000]
    print("\ncollision body accuracy vs the exact solid (points within 5 cm of the legs; 'smooth' = the "
          "cylinder sides, 'all' includes the sharp cap rims); query of 1000 such points")
    head = (f"{'spacing':>8s} {'samples':>8s} {'build':>7s} {'query':>7s} {'q<=8cm':>7s} {'smooth max':>10s}"
            f" {'all p99':>8s} {'all max':>8s} {'sign errs':>9s}")
    print(head + "\n" + "-" * len(head))
    for spacing in (0.01, 0.015, 0.02, 0.03):
        sampler = SurfaceSampler(V, F, spacing)
        build_ms, body = _mean_ms(lambda: CollisionBody.from_sampler(sampler, V), runs)
        q_ms, _ = _mean_ms(lambda: body.signed_distance(Q), runs)
        qb_ms, _ = _mean_ms(lambda: body.signed_distance(Q, upper_bound=0.08), runs)
        err = np.abs(body.signed_distance(P) - exact)
        sign = np.count_nonzero((np.sign(body.signed_distance(P)) != np.sign(exact)) & near)
        print(f"{spacing * 100:6.1f}cm {body.samples.shape[0]:8d} {build_ms:7.2f} {q_ms:7.2f} {qb_ms:7.2f} "
              f"{err[smooth].max() * 1e3:8.2f}mm {np.percentile(err[near], 99) * 1e3:6.2f}mm "
              f"{err[near].max() * 1e3:6.2f}mm {sign:5d}/{np.count_nonzero(near)}")
    print("times in ms (mean); build per pose from a SurfaceSampler; 'q<=8cm' = query bounded at 8 cm as"
          " during draping; the default spacing is 2 cm")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=20)
    args = ap.parse_args()
    print(f"load average at start: {' '.join(f'{x:.2f}' for x in os.getloadavg())} (2 cores, shared)\n")
    print(f"machine probe: {machine_probe():.2f} us per small numpy operation (see machine_probe)\n")
    bench_draping(args.runs)
    print(f"\nmachine probe after the draping table: {machine_probe():.2f} us per small numpy operation")
    bench_subject(args.runs)
    bench_collision(args.runs)


if __name__ == "__main__":
    main()
