"""Camera / footage name normalisation used to match footage to calibrated cameras."""

from __future__ import annotations

import re
from pathlib import Path

from .video_source import VIDEO_EXTENSIONS

_SEPARATORS = re.compile(r"[\s_\-.]+")
_DIGITS = re.compile(r"\d+")
WRAPPER_PREFIXES = ("int", "ext")
WRAPPER_SUFFIXES = ("img", "imgs", "images")


def footage_key(path: str | Path) -> str:
    """The name footage is matched by: a video's stem, a folder's (or other file's) name."""
    path = Path(path)
    return path.stem if path.suffix.lower() in VIDEO_EXTENSIONS else path.name


def normalise_name(name: str) -> str:
    """Lower case, no separators, Pose2Sim ``int_`` / ``ext_`` / ``_img`` wrappers dropped, numbers
    without leading zeros: ``int_cam01_img``, ``Cam_1``, ``cam-001`` -> ``cam1``."""
    tokens = [t for t in _SEPARATORS.split(name.strip().lower()) if t]
    core = list(tokens)
    while len(core) > 1 and core[0] in WRAPPER_PREFIXES:
        core.pop(0)
    while len(core) > 1 and core[-1] in WRAPPER_SUFFIXES:
        core.pop()
    return _DIGITS.sub(lambda m: str(int(m.group())), "".join(core))


def sole_number(name: str) -> int | None:
    """The only number in ``name`` (``Camera1`` -> 1, ``cam088`` -> 88), None for none or several."""
    runs = _DIGITS.findall(name)
    return int(runs[0]) if len(runs) == 1 else None
