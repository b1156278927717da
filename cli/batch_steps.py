"""The per-take pipeline of ``drapecap batch``, run in Blender: an ordered list of steps, each writing files.

Each step calls the adapters' public function for its job (the same the operators wrap). Adding a step is
one line in :data:`STEPS` plus its function.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from .blender_session import exit_on_user_error, log, new_scene, report, run_job_or_exit, save_blend
from .track import skirt_cache_path

STEPS_FILE = ".steps.json"


class StepError(Exception):
    """A step finished without writing what it promises (or failed in an unexpected way)."""


@dataclass
class TakeJob:
    """One take being processed.

    Attributes:
        take: the take folder (with take.toml).
        out: the folder the outputs go to (the batch's ``.<take>.partial``).
        settings: the batch settings (``BatchSettings.as_dict()``).
        spec: ``cli.track.resolve_inputs`` of the take, set by the track step.
        frames: the tracked inclusive frame range, set by the track step.
        seconds_per_frame: the tracking time per frame, set by the track step.
    """

    take: Path
    out: Path
    settings: dict[str, Any]
    spec: dict[str, Any] = field(default_factory=dict)
    frames: tuple[int, int] = (0, 0)
    seconds_per_frame: float = 0.0

    @property
    def armature(self) -> str:
        return str(self.spec["armature"])

    @property
    def skirt(self) -> str:
        """The skirt object draped in the fit ("" without one or with --no-cloth)."""
        return "" if self.settings["no_cloth"] else str(self.spec.get("skirt") or "")


@dataclass(frozen=True)
class Step:
    """``run(job)`` must leave every path of ``outputs`` (relative to ``job.out``) behind; it may return a
    note for the log."""

    name: str
    outputs: tuple[str, ...]
    run: Callable[[TakeJob], str | None]


# ---- the steps: each calls its adapters function (a UserError exits with its message) ------------
def _track(job: TakeJob) -> str | None:
    import bpy

    from ..adapters.tracking import track_armature
    from .track import prepare_scene, resolve_inputs

    s = job.settings
    job.spec = resolve_inputs(argparse.Namespace(take=str(job.take)))
    job.frames = prepare_scene(job.spec, s["frames"])
    a, b = job.frames
    log(f"drapecap batch: tracking frames {a}-{b}")
    options: dict[str, Any] = dict(frame_start=a, frame_end=b, bone_map=s["bone_map"],
                                   use_segmentation=not s["no_segmentation"],
                                   use_armature_pose=s["start_from_armature"])
    if s["icp_iterations"]:
        options["icp_iterations"] = s["icp_iterations"]
    if job.skirt:
        options.update(skirt=job.skirt, cache_path=str(skirt_cache_path(job.out / "tracked.blend", job.skirt)),
                       ring_coupling=s["ring_coupling"])
    start = time.perf_counter()
    with exit_on_user_error():
        tracking = track_armature(bpy.context.scene, job.armature, job.spec["body"], **options)
    run_job_or_exit(tracking, "tracking")
    job.seconds_per_frame = (time.perf_counter() - start) / (b - a + 1)
    return None


def _filter(job: TakeJob) -> str | None:
    import bpy

    from ..adapters.curve_filter import filter_curves

    hz = job.settings["filter_hz"]
    if not hz:
        return "off (--filter-hz 0)"
    with exit_on_user_error():
        filter_curves(bpy.context, job.armature, cutoff_hz=hz, report=report)
    return None


def _blend(job: TakeJob) -> str | None:
    save_blend(job.out / "tracked.blend")
    return None


def _bvh(job: TakeJob) -> str | None:
    import bpy

    from ..adapters.exports import export_bvh

    a, b = job.frames
    with exit_on_user_error():
        export_bvh(bpy.context, job.armature, str(job.out / "motion.bvh"), frame_start=a, frame_end=b, report=report)
    return None


def _angles(job: TakeJob) -> str | None:
    import bpy

    from ..adapters.exports import export_angles_csv

    with exit_on_user_error():
        export_angles_csv(bpy.context, job.armature, str(job.out / "angles.csv"), bone_map=job.settings["bone_map"],
                          report=report)
    return None


def _fbx(job: TakeJob) -> str | None:
    import bpy

    from ..adapters.exports import export_fbx

    with exit_on_user_error():
        export_fbx(bpy.context, job.armature, str(job.out / "motion.fbx"), report=report)
    return None


def _report(job: TakeJob) -> str | None:
    import bpy

    from ..adapters.report import export_report

    truth = job.spec.get("truth_angles")
    with exit_on_user_error():
        export_report(bpy.context, job.armature, str(job.out), truth_csv=str(truth) if truth else "",
                      bone_map=job.settings["bone_map"], take_name=job.take.name,
                      seconds_per_frame=job.seconds_per_frame, report=report)
    return None


def _overlays(job: TakeJob) -> str | None:
    import bpy

    from ..adapters.overlay import render_overlays

    a, b = job.frames
    objects = ",".join([job.spec["body"]] + ([job.skirt] if job.skirt else []))
    with exit_on_user_error():
        overlays = render_overlays(bpy.context, str(job.out / "overlays"), objects, frame_start=a, frame_end=b)
    run_job_or_exit(overlays, "the overlays")
    return None


STEPS: tuple[Step, ...] = (
    Step("track", (), _track),
    Step("filter", (), _filter),
    Step("blend", ("tracked.blend",), _blend),
    Step("bvh", ("motion.bvh",), _bvh),
    Step("angles", ("angles.csv",), _angles),
    Step("fbx", ("motion.fbx",), _fbx),
    Step("report", ("angles.png", "report.md"), _report),
    Step("overlays", ("overlays",), _overlays),
)
STEP_NAMES: tuple[str, ...] = tuple(s.name for s in STEPS)


# ---- the worker -------------------------------------------------------------------------------
def run_steps(job: TakeJob, steps: tuple[Step, ...] = STEPS) -> dict[str, str]:
    """Run ``steps`` in order on a fresh scene; step name -> "done" / "skipped: why" (also in ``.steps.json``).

    Raises StepError when a step leaves an output missing; bad input exits (SystemExit(1)) with the
    message on stderr.
    """
    new_scene()
    status: dict[str, str] = {}
    for step in steps:
        if step.name in job.settings["skip"]:
            status[step.name] = "skipped: --skip"
            log(f"drapecap batch: step {step.name}: {status[step.name]}")
            continue
        log(f"drapecap batch: step {step.name} ...")
        start = time.perf_counter()
        note = step.run(job)
        missing = [p for p in step.outputs if not (job.out / p).exists()]
        if missing:
            raise StepError(f"step {step.name}: {', '.join(missing)} not written to {job.out}")
        status[step.name] = "done"
        log(f"drapecap batch: step {step.name} done in {time.perf_counter() - start:.1f} s"
            + (f" ({note})" if note else ""))
    (job.out / STEPS_FILE).write_text(json.dumps({"steps": status, "frames": list(job.frames)}), encoding="utf-8")
    return status


def run_worker(take: Path, out: Path, settings: dict[str, Any]) -> int:
    """The child process's job: every step of one take into ``out``; 0 on success, 1 with the reason on stderr."""
    out.mkdir(parents=True, exist_ok=True)
    try:
        run_steps(TakeJob(take=take, out=out, settings=settings))
    except StepError as exc:
        print(f"drapecap batch: {exc}", file=sys.stderr, flush=True)
        return 1
    return 0
