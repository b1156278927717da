"""Propose which footage belongs to which calibrated camera, by name; never guess silently."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from .footage_errors import FootageError
from .footage_naming import footage_key, normalise_name, sole_number

Key = Callable[[str], object]
# (label, key function); a key of None never matches.
STAGES: tuple[tuple[str, Key], ...] = (
    ("exact", lambda name: name),
    ("normalised", normalise_name),
    ("number", sole_number),
)


@dataclass
class FootageMatch:
    """Outcome of :func:`match_footage`.

    Attributes:
        mapping: camera name -> footage path, in calibration order.
        unmatched_cameras: cameras with no footage, in calibration order.
        unmatched_footage: footage no camera took, in input order.
        reasons: camera -> why it is unmatched (no candidate, or the ambiguous candidates).
        methods: matched camera -> "explicit", "exact", "normalised" or "number".
    """

    mapping: dict[str, Path]
    unmatched_cameras: list[str]
    unmatched_footage: list[Path]
    reasons: dict[str, str] = field(default_factory=dict)
    methods: dict[str, str] = field(default_factory=dict)

    def require_all(self) -> dict[str, Path]:
        """The mapping; FootageError naming every unmatched camera (with reasons) if there is one."""
        if self.unmatched_cameras:
            lines = "; ".join(f"{c}: {self.reasons.get(c, 'no footage')}" for c in self.unmatched_cameras)
            spare = ", ".join(p.name for p in self.unmatched_footage) or "none"
            raise FootageError(f"{len(self.unmatched_cameras)} camera(s) match no footage: {lines} "
                               f"(unused footage: {spare})")
        return dict(self.mapping)


def _identity(path: Path) -> Path:
    """The absolute, symlink-resolved path used to tell whether two spellings are the same footage."""
    return path.expanduser().resolve()


def _names(paths: Iterable[Path]) -> str:
    return ", ".join(p.name for p in paths)


def _run_stage(label: str, key: Key, cameras: list[str], footage: list[Path], match: FootageMatch,
               blocked: set[str]) -> None:
    """Match remaining cameras to remaining footage whose keys agree one-to-one; ambiguous
    cameras get a reason and take no part in later stages."""
    footage_keys = {p: key(footage_key(p)) for p in footage}
    candidates: dict[str, list[Path]] = {}
    for camera in cameras:
        if camera in match.mapping or camera in blocked:
            continue
        k = key(camera)
        if k is None:
            continue
        taken = {_identity(p) for p in match.mapping.values()}
        found = [p for p in footage if footage_keys[p] == k and _identity(p) not in taken]
        if found:
            candidates[camera] = found
    claims: dict[Path, list[str]] = {}
    for camera, found in candidates.items():
        for p in found:
            claims.setdefault(p, []).append(camera)
    for camera, found in candidates.items():
        if len(found) > 1:
            match.reasons[camera] = (f"ambiguous: footage {_names(found)} all match by {label} "
                                     f"({key(camera)!r})")
            blocked.add(camera)
        elif len(claims[found[0]]) > 1:
            others = [c for c in claims[found[0]] if c != camera]
            match.reasons[camera] = (f"ambiguous: footage {found[0].name} matches by {label} "
                                     f"({key(camera)!r}) also camera(s) {', '.join(others)}")
            blocked.add(camera)
        else:
            match.mapping[camera] = found[0]
            match.methods[camera] = label


def match_footage(camera_names: Iterable[str], footage_paths: Iterable[str | Path] | Mapping[str, Path],
                  explicit: Mapping[str, str | Path] | None = None) -> FootageMatch:
    """Propose camera -> footage: explicit entries, then exact name, then normalised name
    (case, separators, ``int_``/``_img``, leading zeros), then the sole number in the name.

    A stage matches only one-to-one; a camera with several candidates (or sharing its only one
    with another camera) stays unmatched with a reason. ``footage_paths`` may be the dict from
    :func:`scan_footage_dir`. FootageError for duplicate camera names or an explicit entry naming
    an unknown camera or giving one footage to two cameras.
    """
    cameras = [str(c) for c in camera_names]
    duplicates = sorted({c for c in cameras if cameras.count(c) > 1})
    if duplicates:
        raise FootageError(f"duplicate camera name(s) in the calibration: {', '.join(duplicates)}")
    values = footage_paths.values() if isinstance(footage_paths, Mapping) else footage_paths
    footage: list[Path] = []
    for p in map(Path, values):
        if _identity(p) not in {_identity(q) for q in footage}:
            footage.append(p)
    match = FootageMatch({}, [], [])
    for camera, path in (explicit or {}).items():
        if camera not in cameras:
            raise FootageError(f"explicit footage mapping names camera {camera!r}, which is not in the "
                               f"calibration ({', '.join(cameras)})")
        path = Path(path)
        taken = [c for c, p in match.mapping.items() if _identity(p) == _identity(path)]
        if taken:
            raise FootageError(f"explicit footage mapping gives {path} to both {taken[0]} and {camera}")
        match.mapping[camera] = path
        match.methods[camera] = "explicit"
    explicit_paths = {_identity(p) for p in match.mapping.values()}
    remaining = [p for p in footage if _identity(p) not in explicit_paths]
    blocked: set[str] = set()
    for label, key in STAGES:
        _run_stage(label, key, cameras, remaining, match, blocked)
    match.mapping = {c: match.mapping[c] for c in cameras if c in match.mapping}
    match.unmatched_cameras = [c for c in cameras if c not in match.mapping]
    for camera in match.unmatched_cameras:
        number = sole_number(camera)
        numbered = "" if number is None else f" or numbered {number}"
        match.reasons.setdefault(camera, f"no footage named like {camera!r} (normalised "
                                         f"{normalise_name(camera)!r}){numbered}")
    used = {_identity(p) for p in match.mapping.values()}
    match.unmatched_footage = [p for p in footage if _identity(p) not in used]
    return match
