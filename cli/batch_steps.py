"""The per-take pipeline of ``drapecap batch``, run in Blender: an ordered list of steps, each writing files.

A step names the operator it needs; when that operator is not registered (a later version brings it) the
step is skipped with a logged note. Adding a step is one line in :data:`STEPS` plus its function.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from .blender_session import log, new_scene, run_operator, save_blend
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
    note for the log. With ``operator`` set, the step is skipped when that operator is not registered."""

    name: str
    outputs: tuple[str, ...]
    run: Callable[[TakeJob], str | None]
    operator: str = ""


# ---- operator calls ---------------------------------------------------------------------------
def operator_class_name(idname: str) -> str:
    """``drapecap.export_fbx`` -> ``DRAPECAP_OT_export_fbx`` (the registered class in ``bpy.types``)."""
    module, _, name = idname.partition(".")
    return f"{module.upper()}_OT_{name}"


def operator_available(idname: str) -> bool:
    import bpy

    return hasattr(bpy.types, operator_class_name(idname))


def call_operator(idname: str, **candidates: Any) -> list[str]:
    """Run ``idname`` with those of ``candidates`` it has properties for; returns the names it has none for.

    Steps of operators that other modules provide pass what they know (armature, file paths) and work
    whichever of those the operator takes. SystemExit(1) with the operator's error (cli.blender_session).
    """
    import bpy

    module, _, name = idname.partition(".")
    op = getattr(getattr(bpy.ops, module), name)
    accepted = {p.identifier for p in op.get_rna_type().properties}
    run_operator(op, **{k: v for k, v in candidates.items() if k in accepted})
    return sorted(set(candidates) - accepted)


def _unused_note(unused: list[str]) -> str | None:
    return f"the operator has no {', '.join(unused)} option (not passed)" if unused else None


# ---- the steps --------------------------------------------------------------------------------
def _track(job: TakeJob) -> str | None:
    from .track import prepare_scene, resolve_inputs

    s = job.settings
    job.spec = resolve_inputs(argparse.Namespace(take=str(job.take)))
    job.frames = prepare_scene(job.spec, s["frames"])
    a, b = job.frames
    log(f"drapecap batch: tracking frames {a}-{b}")
    options: dict[str, Any] = dict(armature=job.armature, body=job.spec["body"], frame_start=a, frame_end=b,
                                   bone_map=s["bone_map"], use_segmentation=not s["no_segmentation"],
                                   use_armature_pose=s["start_from_armature"])
    if s["icp_iterations"]:
        options["icp_iterations"] = s["icp_iterations"]
    if job.skirt:
        options.update(skirt=job.skirt, cache_path=str(skirt_cache_path(job.out / "tracked.blend", job.skirt)),
                       ring_coupling=s["ring_coupling"])
    start = time.perf_counter()
    unused = call_operator("drapecap.track", **options)
    job.seconds_per_frame = (time.perf_counter() - start) / (b - a + 1)
    return _unused_note(unused)


def _filter(job: TakeJob) -> str | None:
    hz = job.settings["filter_hz"]
    if not hz:
        return "off (--filter-hz 0)"
    return _unused_note(call_operator("drapecap.filter_curves", armature=job.armature, cutoff_hz=hz))


def _blend(job: TakeJob) -> str | None:
    save_blend(job.out / "tracked.blend")
    return None


def _bvh(job: TakeJob) -> str | None:
    a, b = job.frames
    return _unused_note(call_operator("drapecap.export_bvh", armature=job.armature,
                                      filepath=str(job.out / "motion.bvh"), frame_start=a, frame_end=b))


def _angles(job: TakeJob) -> str | None:
    return _unused_note(call_operator("drapecap.export_angles_csv", armature=job.armature,
                                      filepath=str(job.out / "angles.csv"), bone_map=job.settings["bone_map"]))


def _fbx(job: TakeJob) -> str | None:
    return _unused_note(call_operator("drapecap.export_fbx", armature=job.armature,
                                      filepath=str(job.out / "motion.fbx")))


def _report(job: TakeJob) -> str | None:
    truth = job.spec.get("truth_angles")
    return _unused_note(call_operator("drapecap.export_report", armature=job.armature, directory=str(job.out),
                                      truth_csv=str(truth) if truth else "", bone_map=job.settings["bone_map"],
                                      take_name=job.take.name, seconds_per_frame=job.seconds_per_frame))


def _overlays(job: TakeJob) -> str | None:
    a, b = job.frames
    objects = ",".join([job.spec["body"]] + ([job.skirt] if job.skirt else []))
    return _unused_note(call_operator("drapecap.render_overlays", objects=objects,
                                      directory=str(job.out / "overlays"), frame_start=a, frame_end=b))


STEPS: tuple[Step, ...] = (
    Step("track", (), _track, "drapecap.track"),
    Step("filter", (), _filter, "drapecap.filter_curves"),
    Step("blend", ("tracked.blend",), _blend),
    Step("bvh", ("motion.bvh",), _bvh, "drapecap.export_bvh"),
    Step("angles", ("angles.csv",), _angles, "drapecap.export_angles_csv"),
    Step("fbx", ("motion.fbx",), _fbx, "drapecap.export_fbx"),
    Step("report", ("angles.png", "report.md"), _report, "drapecap.export_report"),
    Step("overlays", ("overlays",), _overlays, "drapecap.render_overlays"),
)
STEP_NAMES: tuple[str, ...] = tuple(s.name for s in STEPS)


# ---- the worker -------------------------------------------------------------------------------
def run_steps(job: TakeJob, steps: tuple[Step, ...] = STEPS) -> dict[str, str]:
    """Run ``steps`` in order on a fresh scene; step name -> "done" / "skipped: why" (also in ``.steps.json``).

    Raises StepError when a step leaves an output missing; operator errors exit (SystemExit(1)) with
    the message on stderr.
    """
    new_scene()
    status: dict[str, str] = {}
    for step in steps:
        if step.name in job.settings["skip"]:
            status[step.name] = "skipped: --skip"
            log(f"drapecap batch: step {step.name}: {status[step.name]}")
            continue
        if step.operator and not operator_available(step.operator):
            status[step.name] = f"skipped: operator {step.operator} is not available in this version"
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
