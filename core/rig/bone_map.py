"""Explicit bone maps as JSON: ``{"pelvis": "Hips", "thigh.L": "LeftUpLeg", ...}``.

Keys are the roles of :data:`drapecap.core.rig.roles.ROLES` (``pelvis``, ``thigh.L``, ``shin.L``,
``foot.L``, ``thigh.R``, ``shin.R``, ``foot.R``); values are bone names. A map may name only some
roles; the others are detected by name.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Mapping

from .errors import RigError
from .roles import ROLES


def load_bone_map(path: str | Path) -> dict[str, str]:
    """Role -> bone name from a JSON file; raises RigError naming the file and the bad field."""
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError as e:
        raise RigError(f"{path}: cannot read bone map: {e.strerror or e}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise RigError(f"{path}: not valid JSON: {e}") from None
    if not isinstance(data, dict):
        raise RigError(f"{path}: a bone map must be a JSON object {{role: bone name}}, got {type(data).__name__}")
    for role, bone in data.items():
        if role not in ROLES:
            raise RigError(f"{path}: {role}: unknown role; roles are {', '.join(ROLES)}")
        if not isinstance(bone, str) or not bone:
            raise RigError(f"{path}: {role}: bone name must be a non-empty string, got {bone!r}")
    return dict(data)


def save_bone_map(path: str | Path, bone_map: Mapping[str, str]) -> None:
    """Write role -> bone name as JSON (roles in :data:`ROLES` order)."""
    unknown = [r for r in bone_map if r not in ROLES]
    if unknown:
        raise RigError(f"{path}: unknown roles {unknown}; roles are {', '.join(ROLES)}")
    ordered = {r: bone_map[r] for r in ROLES if r in bone_map}
    Path(path).write_text(json.dumps(ordered, indent=2) + "\n", encoding="utf-8")
