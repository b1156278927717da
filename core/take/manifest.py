"""``take.toml``: the manifest of a take folder (see docs/take_format.md)."""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .errors import take_error
from .toml_write import dumps_toml

TAKE_FILE = "take.toml"
FORMAT_NAME = "drapecap-take"
FORMAT_VERSION = 1
FRAME_FIELD = "{frame:06d}"


@dataclass
class CameraFootage:
    """One camera's footage: ``footage`` is a path pattern relative to the take with ``{frame:06d}``."""

    footage: str
    background: str = ""


@dataclass
class TakeTruth:
    """Ground-truth files of a synthetic take (paths relative to the take folder; "" = absent)."""

    blend: str = ""
    angles: str = ""
    skirt_vertices: str = ""


@dataclass
class TakeManifest:
    """Everything ``take.toml`` says.

    Attributes:
        name: take name.
        fps: frames per second.
        frame_start, frame_end: inclusive frame range; footage file numbers are these frame numbers.
        calibration: Pose2Sim TOML path relative to the take folder.
        subject: the subject .blend (rest pose, no animation) relative to the take folder.
        armature, body, skirt: object names in the subject file (skirt "" when there is none).
        cameras: camera name (as in the calibration) -> its footage.
        truth: ground-truth files, for synthetic takes.
        synthetic: free-form generator settings (motion, seed, degradations...).
    """

    name: str
    fps: float
    frame_start: int
    frame_end: int
    calibration: str
    subject: str
    armature: str
    body: str
    skirt: str = ""
    cameras: dict[str, CameraFootage] = field(default_factory=dict)
    truth: TakeTruth = field(default_factory=TakeTruth)
    synthetic: dict[str, Any] = field(default_factory=dict)

    @property
    def frames(self) -> range:
        return range(self.frame_start, self.frame_end + 1)

    def footage_path(self, root: Path | str, camera: str, frame: int) -> Path:
        """Absolute path of ``camera``'s image of ``frame``."""
        if camera not in self.cameras:
            raise KeyError(f"take '{self.name}' has no camera '{camera}' (has {sorted(self.cameras)})")
        return Path(root) / self.cameras[camera].footage.format(frame=frame)


def manifest_to_dict(m: TakeManifest) -> dict[str, Any]:
    """The TOML document of ``m``."""
    doc: dict[str, Any] = {
        "format": FORMAT_NAME, "version": FORMAT_VERSION,
        "take": {"name": m.name, "fps": float(m.fps), "frame_start": int(m.frame_start),
                 "frame_end": int(m.frame_end), "calibration": m.calibration, "subject": m.subject},
        "objects": {"armature": m.armature, "body": m.body, "skirt": m.skirt},
        "cameras": {name: {"footage": c.footage, "background": c.background} for name, c in m.cameras.items()},
    }
    truth = {k: v for k, v in vars(m.truth).items() if v}
    if truth:
        doc["truth"] = truth
    if m.synthetic:
        doc["synthetic"] = dict(m.synthetic)
    return doc


def dumps_manifest(m: TakeManifest) -> str:
    return dumps_toml(manifest_to_dict(m), header="DrapeCap take (format described in docs/take_format.md)")


def read_manifest(take: Path | str) -> TakeManifest:
    """Parse ``<take>/take.toml`` (or a take.toml path); TakeError naming the file and field if invalid."""
    path = Path(take)
    if path.is_dir():
        path = path / TAKE_FILE
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise take_error(path, "not found: a take folder is complete only once its take.toml exists") from None
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise take_error(path, f"cannot read: {exc}") from None
    if doc.get("format") != FORMAT_NAME:
        raise take_error(path, f"expected {FORMAT_NAME!r}, got {doc.get('format')!r}", "format")
    if doc.get("version") != FORMAT_VERSION:
        raise take_error(path, f"unsupported version {doc.get('version')!r} (this reader: {FORMAT_VERSION})",
                         "version")

    def get(table: str, key: str, kind: type | tuple[type, ...], default: Any = ...) -> Any:
        t = doc.get(table, {})
        if not isinstance(t, dict):
            raise take_error(path, "must be a table", table)
        if key not in t:
            if default is ...:
                raise take_error(path, "missing", f"{table}.{key}")
            return default
        v = t[key]
        if isinstance(v, bool) or not isinstance(v, kind):
            raise take_error(path, f"expected {getattr(kind, '__name__', kind)}, got {v!r}", f"{table}.{key}")
        return v

    cams_doc = doc.get("cameras")
    if not isinstance(cams_doc, dict) or not cams_doc:
        raise take_error(path, "missing or empty: a take needs at least one camera", "cameras")
    cameras = {}
    for name, c in cams_doc.items():
        if not isinstance(c, dict) or not isinstance(c.get("footage"), str):
            raise take_error(path, "needs a string 'footage' path pattern", f"cameras.{name}")
        if FRAME_FIELD not in c["footage"]:
            raise take_error(path, f"footage pattern {c['footage']!r} lacks {FRAME_FIELD}", f"cameras.{name}.footage")
        cameras[name] = CameraFootage(footage=c["footage"], background=str(c.get("background", "")))
    truth_doc = doc.get("truth", {})
    truth = TakeTruth(**{k: str(truth_doc.get(k, "")) for k in vars(TakeTruth())})
    m = TakeManifest(
        name=get("take", "name", str), fps=float(get("take", "fps", (int, float))),
        frame_start=get("take", "frame_start", int), frame_end=get("take", "frame_end", int),
        calibration=get("take", "calibration", str), subject=get("take", "subject", str),
        armature=get("objects", "armature", str), body=get("objects", "body", str),
        skirt=get("objects", "skirt", str, ""), cameras=cameras, truth=truth,
        synthetic=dict(doc.get("synthetic", {})),
    )
    if m.fps <= 0:
        raise take_error(path, f"must be positive, got {m.fps}", "take.fps")
    if m.frame_end < m.frame_start:
        raise take_error(path, f"frame_end {m.frame_end} < frame_start {m.frame_start}", "take.frame_end")
    return m
