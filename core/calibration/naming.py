"""Camera names and their natural order (cam_2 before cam_10)."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from .errors import fail


def natural_key(s: str) -> list[int | str]:
    """Sort key splitting digit runs into integers: ``cam_2 < cam_10``."""
    return [int(p) if p.isdigit() else p.lower() for p in re.split(r"(\d+)", s)]


def name_field(path: Path, table: dict[str, Any], key: str) -> str:
    """The table's ``name`` string if present, else its key."""
    name = table.get("name", key)
    if not isinstance(name, str) or not name:
        raise fail(path, f"expected a non-empty string, got {name!r}", camera=key, field="name")
    return name


def check_unique(path: Path, names: list[str]) -> None:
    """CalibrationError naming a repeated camera name."""
    seen: set[str] = set()
    for n in names:
        if n in seen:
            raise fail(path, "the name is used by more than one camera", camera=n)
        seen.add(n)
