"""``python -m drapecap batch TAKES_DIR --out OUT_DIR``: track, bake, export and overlay every take in a folder.

Each take runs in its own child process (``python -m drapecap batch --worker ...``, or the Blender binary
with ``--command drapecap`` when the batch itself runs inside Blender): a crash, a leak or a hung take
costs that take only, and every take starts from a fresh Blender session. The child's output is
streamed line by line to the console (prefixed with the take, frame lines counted) and to the take's
``log.txt``. Outputs are built in ``OUT_DIR/.<take>.partial`` and renamed to ``OUT_DIR/<take>`` once
complete, with ``done.json`` (settings, version, steps) written last; a failed take's folder becomes
``OUT_DIR/<take>.failed`` (its log inside). See docs/batch.md.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import re
import shutil
import subprocess
import sys
import threading
import time
import tomllib
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence, TextIO

from ..core.take import TAKE_FILE, TakeError, read_manifest, write_text_atomic
from .batch_steps import STEP_NAMES, STEPS_FILE
from .track import add_ring_coupling_argument, ring_coupling_problem

DONE_FILE = "done.json"
LOG_FILE = "log.txt"
SUMMARY_FILE = "summary.txt"
_FRAME_LINE = re.compile(r"^drapecap: frame (-?\d+):")
_PACKAGE = __package__.rpartition(".")[0]


class BatchError(Exception):
    """The batch cannot start (no takes, bad arguments): reported, nothing written."""


@dataclass(frozen=True)
class BatchSettings:
    """What a take's results depend on; recorded in done.json, a rerun with other settings re-runs the take."""

    frames: str = ""
    no_cloth: bool = False
    no_segmentation: bool = False
    start_from_armature: bool = False
    icp_iterations: int = 0
    ring_coupling: int = 0
    bone_map: str = ""
    filter_hz: float = 0.0
    skip: tuple[str, ...] = ()

    def as_dict(self) -> dict[str, Any]:
        return dict(asdict(self), skip=list(self.skip))

    def argv(self) -> list[str]:
        """The command-line options that reproduce these settings (for the worker)."""
        out = ["--frames", self.frames] if self.frames else []
        out += [f for f, on in (("--no-cloth", self.no_cloth), ("--no-segmentation", self.no_segmentation),
                                ("--start-from-armature", self.start_from_armature)) if on]
        if self.icp_iterations:
            out += ["--icp-iterations", str(self.icp_iterations)]
        if self.ring_coupling:
            out += ["--ring-coupling", str(self.ring_coupling)]
        if self.bone_map:
            out += ["--bone-map", self.bone_map]
        if self.filter_hz:
            out += ["--filter-hz", repr(self.filter_hz)]
        if self.skip:
            out += ["--skip", ",".join(self.skip)]
        return out


@dataclass
class TakeResult:
    """One line of the summary: status "done", "skipped" or "FAILED"."""

    name: str
    status: str
    seconds: float = 0.0
    frames: int = 0
    reason: str = ""
    log: str = ""


@dataclass
class TakePaths:
    """The folders of one take under OUT_DIR."""

    final: Path
    partial: Path = field(init=False)
    old: Path = field(init=False)
    failed: Path = field(init=False)

    def __post_init__(self) -> None:
        parent, name = self.final.parent, self.final.name
        self.partial = parent / f".{name}.partial"
        self.old = parent / f".{name}.old"
        self.failed = parent / f"{name}.failed"


# ---- arguments --------------------------------------------------------------------------------
def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("takes", help="folder of take folders (each with take.toml), or one take folder")
    parser.add_argument("--out", required=True, help="output folder: one subfolder per take")
    parser.add_argument("--force", action="store_true", help="re-run takes that are already done")
    parser.add_argument("--frames", default="", help="A:B inclusive for every take (default: each take's range)")
    parser.add_argument("--no-cloth", action="store_true", help="track without the cloth model")
    parser.add_argument("--no-segmentation", action="store_true", help="use background-plate differences only")
    parser.add_argument("--start-from-armature", action="store_true",
                        help="start from the subject's armature pose instead of searching the first frame")
    parser.add_argument("--icp-iterations", type=int, default=0, help="ICP rounds per frame (0: the tracker's)")
    add_ring_coupling_argument(parser)
    parser.add_argument("--bone-map", default="", help="JSON {role: bone} for unrecognised bone names")
    parser.add_argument("--filter-hz", type=float, default=0.0,
                        help="zero-phase low-pass of the baked curves at this cut-off (0: off)")
    parser.add_argument("--skip", default="", help=f"comma-separated steps not to run ({', '.join(STEP_NAMES)})")
    parser.add_argument("--timeout", type=float, default=0.0, help="seconds per take before it is killed (0: none)")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)


def settings_from_args(args: argparse.Namespace) -> BatchSettings:
    bone_map = str(Path(args.bone_map).resolve()) if args.bone_map else ""
    if args.frames and not re.fullmatch(r"-?\d+:-?\d+", args.frames):
        raise BatchError(f"--frames {args.frames!r}: expected A:B")
    skip = tuple(sorted({s.strip() for s in args.skip.split(",") if s.strip()}))
    unknown = [s for s in skip if s not in STEP_NAMES]
    if unknown:
        raise BatchError(f"--skip {args.skip!r}: unknown step(s) {', '.join(unknown)} "
                         f"(steps: {', '.join(STEP_NAMES)})")
    if "track" in skip:
        raise BatchError("--skip track: every other step needs the tracked take")
    problem = ring_coupling_problem(args.ring_coupling)
    if problem:
        raise BatchError(problem)
    return BatchSettings(frames=args.frames, no_cloth=args.no_cloth, no_segmentation=args.no_segmentation,
                         start_from_armature=args.start_from_armature, icp_iterations=args.icp_iterations,
                         ring_coupling=args.ring_coupling,
                         bone_map=bone_map, filter_hz=float(args.filter_hz), skip=skip)


# ---- planning (no Blender) --------------------------------------------------------------------
def find_takes(folder: Path) -> list[Path]:
    """The take folders in ``folder`` (sorted by name), or ``[folder]`` when it is a take itself.

    Hidden folders are ignored; BatchError when there is none.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise BatchError(f"{folder}: no such folder")
    if (folder / TAKE_FILE).is_file():
        return [folder.resolve()]
    takes = sorted(p.resolve() for p in folder.iterdir()
                   if p.is_dir() and not p.name.startswith(".") and (p / TAKE_FILE).is_file())
    if not takes:
        raise BatchError(f"{folder}: no take folders (subfolders with {TAKE_FILE})")
    return takes


def package_version() -> str:
    """The extension's version from blender_manifest.toml ("unknown" when unreadable)."""
    try:
        return str(tomllib.loads((Path(__file__).resolve().parents[1] / "blender_manifest.toml")
                                 .read_text(encoding="utf-8"))["version"])
    except (OSError, KeyError, tomllib.TOMLDecodeError):
        return "unknown"


def done_marker(final: Path) -> dict[str, Any] | None:
    """``final/done.json`` when the folder is complete, else None."""
    try:
        return json.loads((final / DONE_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def needs_run(final: Path, settings: BatchSettings, force: bool) -> tuple[bool, str]:
    """Whether a take must run, and why (or why not)."""
    marker = done_marker(final)
    if force:
        return True, "--force"
    if marker is None:
        return True, "not done yet"
    if marker.get("settings") != settings.as_dict():
        return True, f"done with other settings {marker.get('settings')}"
    return False, f"already done ({final / DONE_FILE}, {marker.get('finished', '?')})"


def failure_reason(stderr_lines: Sequence[str], returncode: int, timed_out: float = 0.0) -> str:
    """Why a worker failed: its last ``drapecap...`` error line (or last stderr line), the signal or timeout."""
    lines = [ln.strip() for ln in stderr_lines if ln.strip()]
    ours = [ln for ln in lines if ln.startswith("drapecap")]
    text = (ours or lines or [""])[-1]
    text = re.sub(r"^drapecap( batch)?: ", "", text)
    text = re.sub(r"^Error: ", "", text)
    if timed_out:
        return f"timed out after {timed_out:g} s" + (f" ({text})" if text else "")
    if returncode < 0:
        return f"worker killed by signal {-returncode}" + (f" ({text})" if text else "")
    return text or f"worker exited with status {returncode}"


# ---- the worker process -----------------------------------------------------------------------
def worker_command(take: Path, out: Path, settings: BatchSettings) -> tuple[list[str], dict[str, str]]:
    """The child's command line and environment.

    Inside Blender (``bpy.app.binary_path`` set): Blender's binary with ``-b --command drapecap`` (the
    extension enabled by the user's preferences). Else this Python with ``-m drapecap``, the folder the
    package is imported from put first on PYTHONPATH.
    """
    bpy = sys.modules.get("bpy")
    binary = getattr(getattr(bpy, "app", None), "binary_path", "") if bpy else ""
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    if binary:
        head = [binary, "-b", "--command", "drapecap"]
    else:
        head = [sys.executable, "-m", _PACKAGE]
        # not resolved: the venv's link to the checkout, or the checkout's parent folder
        where = str(Path(sys.modules[_PACKAGE].__file__).parent.parent)
        env["PYTHONPATH"] = os.pathsep.join([where] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    return head + ["batch", str(take), "--out", str(out), "--worker", *settings.argv()], env


def _die_with_parent() -> None:
    """In the child (Linux): get SIGTERM when the batch process dies, so no orphan writes on."""
    import ctypes
    import signal

    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def run_child(argv: list[str], env: dict[str, str] | None, log: TextIO, prefix: str, frames: int,
              timeout: float = 0.0) -> tuple[int, list[str], float]:
    """Run the worker, copying its stdout and stderr lines to ``log`` and the console (frame lines counted).

    Returns (exit status, its stderr lines, the timeout if it was hit else 0).
    """
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, errors="replace",
                            bufsize=1, env=env,
                            preexec_fn=_die_with_parent if sys.platform.startswith("linux") else None)
    started = f"worker pid {proc.pid}: {subprocess.list2cmdline(argv)}"
    log.write(started + "\n")
    print(prefix + started, flush=True)
    lock = threading.Lock()
    errors: list[str] = []
    count = [0]

    def pump(stream: TextIO, is_err: bool) -> None:
        for raw in stream:
            line = raw.rstrip("\n")
            with lock:
                log.write(line + "\n")
                log.flush()
                tag = ""
                if _FRAME_LINE.match(line):
                    count[0] += 1
                    tag = f"[{count[0]}/{frames}] "
                print(f"{prefix}{tag}{line}", flush=True)
                if is_err:
                    errors.append(line)

    threads = [threading.Thread(target=pump, args=(s, e), daemon=True) for s, e in ((proc.stdout, False),
                                                                                     (proc.stderr, True))]
    for t in threads:
        t.start()
    timed_out = 0.0
    try:
        proc.wait(timeout=timeout or None)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        timed_out = timeout
    except BaseException:  # Ctrl-C or SIGTERM of the batch: the take stays partial, a rerun redoes it
        proc.kill()
        proc.wait()
        raise
    for t in threads:
        t.join()
    return proc.returncode, errors, timed_out


# ---- one take ---------------------------------------------------------------------------------
def clear_leftovers(paths: TakePaths) -> None:
    """Remove what a killed batch left: the partial folder; restore a complete folder moved aside."""
    shutil.rmtree(paths.partial, ignore_errors=True)
    if paths.old.exists():
        if not paths.final.exists() and done_marker(paths.old) is not None:
            os.replace(paths.old, paths.final)
        else:
            shutil.rmtree(paths.old, ignore_errors=True)


def _publish(paths: TakePaths) -> None:
    """Rename the finished partial folder to the take's folder, replacing an older one."""
    if paths.final.exists():
        os.replace(paths.final, paths.old)
    os.replace(paths.partial, paths.final)
    shutil.rmtree(paths.old, ignore_errors=True)
    shutil.rmtree(paths.failed, ignore_errors=True)


def _publish_failed(paths: TakePaths) -> None:
    shutil.rmtree(paths.failed, ignore_errors=True)
    os.replace(paths.partial, paths.failed)


def _frame_range(take: Path, settings: BatchSettings) -> tuple[int, int, int]:
    """(first, last, number of cameras) of a take; TakeError naming take.toml and the field when invalid."""
    manifest = read_manifest(take)
    if settings.frames:
        a, b = (int(v) for v in settings.frames.split(":"))
    else:
        a, b = manifest.frame_start, manifest.frame_end
    return a, b, len(manifest.cameras)


def _run_worker(take: Path, paths: TakePaths, settings: BatchSettings, label: str, timeout: float,
                say: Callable[[str], None], log: TextIO) -> tuple[str, dict[str, Any]]:
    """Validate the manifest and run the child: ("", its step report) or (the failure reason, {})."""
    try:
        a, b, ncams = _frame_range(take, settings)
    except TakeError as exc:
        return str(exc), {}
    say(f"batch: {label} {take.name}: started ({take}, frames {a}-{b}, {ncams} cameras, into {paths.partial})")
    argv, env = worker_command(take, paths.partial, settings)
    rc, errors, timed_out = run_child(argv, env, log, f"  {take.name} | ", b - a + 1, timeout)
    if rc != 0:
        return failure_reason(errors, rc, timed_out), {}
    try:
        report = json.loads((paths.partial / STEPS_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        return f"the worker finished without its step report ({exc})", {}
    (paths.partial / STEPS_FILE).unlink()
    return "", report


def run_take(take: Path, out_dir: Path, settings: BatchSettings, label: str, timeout: float = 0.0) -> TakeResult:
    """Track and export one take in a child process into ``out_dir/<take>`` (atomically, done.json last).

    A failed take's folder (with its log) becomes ``out_dir/<take>.failed``.
    """
    paths = TakePaths(out_dir / take.name)
    start = time.perf_counter()
    clear_leftovers(paths)
    paths.partial.mkdir(parents=True)
    with open(paths.partial / LOG_FILE, "w", encoding="utf-8") as log:
        def say(message: str) -> None:
            log.write(message + "\n")
            log.flush()
            print(message, flush=True)

        reason, report = _run_worker(take, paths, settings, label, timeout, say, log)
        seconds = time.perf_counter() - start
        if reason:
            say(f"batch: {label} {take.name}: FAILED after {seconds:.1f} s: {reason}")
        else:
            frames = report["frames"][1] - report["frames"][0] + 1
            say(f"batch: {label} {take.name}: done in {seconds:.1f} s ({frames} frames, "
                f"{seconds / frames:.1f} s/frame with start-up and exports)")
    if reason:
        _publish_failed(paths)
        return TakeResult(take.name, "FAILED", seconds, reason=reason, log=str(paths.failed / LOG_FILE))
    outputs = sorted(str(p.relative_to(paths.partial)) for p in paths.partial.rglob("*") if p.is_file())
    marker = {"take": str(take), "drapecap_version": package_version(), "settings": settings.as_dict(),
              "steps": report["steps"], "frames": report["frames"], "seconds": round(seconds, 2),
              "outputs": outputs + [DONE_FILE],
              "finished": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")}
    write_text_atomic(paths.partial / DONE_FILE, json.dumps(marker, indent=2) + "\n")  # last, then the rename
    _publish(paths)
    return TakeResult(take.name, "done", seconds, frames, log=str(paths.final / LOG_FILE))


# ---- the batch --------------------------------------------------------------------------------
def summary_table(results: Sequence[TakeResult]) -> str:
    """The per-take table printed at the end (and written to OUT_DIR/summary.txt)."""
    rows = [("take", "status", "frames", "seconds", "reason / log")]
    for r in results:
        rows.append((r.name, r.status, str(r.frames or "-"), f"{r.seconds:.1f}" if r.seconds else "-",
                     r.reason or r.log))
    widths = [max(len(row[i]) for row in rows) for i in range(4)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(row[:4], widths)) + "  " + row[4] for row in rows]
    failed = sum(r.status == "FAILED" for r in results)
    lines.append(f"{len(results)} takes: {sum(r.status == 'done' for r in results)} done, "
                 f"{sum(r.status == 'skipped' for r in results)} skipped, {failed} failed")
    return "\n".join(lines)


def run_batch(takes_dir: Path, out_dir: Path, settings: BatchSettings, force: bool = False,
              timeout: float = 0.0) -> list[TakeResult]:
    """Every take of ``takes_dir`` into ``out_dir``; one take's failure does not stop the others."""
    takes = find_takes(takes_dir)
    clash = [t for t in takes if (out_dir / t.name).resolve() == t]
    if clash:
        raise BatchError(f"--out {out_dir}: the output folder of take {clash[0].name} would be the take folder "
                         f"itself; choose an output folder outside {clash[0].parent}")
    out_dir.mkdir(parents=True, exist_ok=True)
    print(f"batch: {len(takes)} takes in {takes_dir} -> {out_dir}", flush=True)
    results = []
    for i, take in enumerate(takes, 1):
        label = f"[{i}/{len(takes)}]"
        clear_leftovers(TakePaths(out_dir / take.name))
        run, why = needs_run(out_dir / take.name, settings, force)
        if not run:
            print(f"batch: {label} {take.name}: skipped: {why}", flush=True)
            first, last = (done_marker(out_dir / take.name) or {}).get("frames", [0, -1])
            results.append(TakeResult(take.name, "skipped", frames=last - first + 1,
                                      log=str(out_dir / take.name / LOG_FILE)))
            continue
        if why != "not done yet":
            print(f"batch: {label} {take.name}: re-running: {why}", flush=True)
        results.append(run_take(take, out_dir, settings, label, timeout))
    table = summary_table(results)
    write_text_atomic(out_dir / SUMMARY_FILE, table + "\n")
    print("\n" + table, flush=True)
    return results


def run(args: argparse.Namespace) -> int:
    if args.worker:
        from .batch_steps import run_worker

        return run_worker(Path(args.takes).resolve(), Path(args.out).resolve(), settings_from_args(args).as_dict())
    try:
        results = run_batch(Path(args.takes), Path(args.out).resolve(), settings_from_args(args), args.force,
                            args.timeout)
    except BatchError as exc:
        print(f"drapecap batch: {exc}", file=sys.stderr, flush=True)
        return 2
    except KeyboardInterrupt:
        print("drapecap batch: interrupted (finished takes are kept; rerun to continue)", file=sys.stderr)
        return 130
    return 1 if any(r.status == "FAILED" for r in results) else 0
