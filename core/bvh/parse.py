"""BVH (Biovision hierarchy) reader and forward kinematics.

Rotation channels compose in the order listed (``Zrotation Yrotation Xrotation`` gives
``R = Rz Ry Rx``, applied to child vectors), degrees; a joint's local transform is
``T(offset + position channels) R``; world = parent world @ local. Units are the file's own.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..angles import axis_rotation


class BvhError(ValueError):
    """A BVH file that cannot be read; the message names the file and the line or joint."""


_AXES = {"X": 0, "Y": 1, "Z": 2}


@dataclass
class Bvh:
    """A parsed BVH file.

    Attributes:
        path: the file.
        names: (J,) joint names (End Sites are skipped).
        parents: (J,) parent index, -1 for the root.
        offsets: (J, 3) rest offsets from the parent joint, file units.
        channels: per joint, its channel names in file order.
        frame_time: seconds per frame.
        motion: (F, C) channel values (degrees, file units), columns in hierarchy order.
        end_sites: joint index -> (3,) End Site offset, for joints that end a chain.
    """

    path: Path
    names: list[str]
    parents: np.ndarray
    offsets: np.ndarray
    channels: list[list[str]]
    frame_time: float
    motion: np.ndarray
    end_sites: dict[int, np.ndarray]

    @property
    def fps(self) -> float:
        """Frames per second; snapped to the nearest integer within 0.1 % (files round 1/120 s to 0.008333)."""
        fps = 1.0 / self.frame_time
        return float(round(fps)) if abs(fps - round(fps)) < 1e-3 * fps else fps

    @property
    def n_frames(self) -> int:
        return int(self.motion.shape[0])

    def index(self, name: str) -> int:
        try:
            return self.names.index(name)
        except ValueError:
            raise BvhError(f"{self.path}: no joint named {name!r}") from None

    def children(self, j: int) -> list[int]:
        return [int(i) for i in np.flatnonzero(self.parents == j)]

    def forward_kinematics(self) -> tuple[np.ndarray, np.ndarray]:
        """World rotations (F, J, 3, 3) and joint positions (F, J, 3), file units and axes."""
        F, J = self.n_frames, len(self.names)
        rot = np.empty((F, J, 3, 3))
        pos = np.empty((F, J, 3))
        col = 0
        for j in range(J):
            local_t = np.broadcast_to(self.offsets[j], (F, 3)).copy()
            local_r = np.broadcast_to(np.eye(3), (F, 3, 3)).copy()
            for ch in self.channels[j]:
                values = self.motion[:, col]
                col += 1
                axis = _AXES[ch[0].upper()]
                if ch.lower().endswith("position"):
                    local_t[:, axis] += values
                else:
                    local_r = local_r @ axis_rotation(axis, np.radians(values))
            p = self.parents[j]
            if p < 0:
                rot[:, j], pos[:, j] = local_r, local_t
            else:
                rot[:, j] = rot[:, p] @ local_r
                pos[:, j] = pos[:, p] + np.einsum("fij,fj->fi", rot[:, p], local_t)
        return rot, pos

    def rest_positions(self) -> np.ndarray:
        """(J, 3) joint positions with every channel at zero (file units)."""
        pos = np.zeros((len(self.names), 3))
        for j, p in enumerate(self.parents):
            pos[j] = self.offsets[j] + (pos[p] if p >= 0 else 0.0)
        return pos


def read_bvh(path: Path | str) -> Bvh:
    """Parse a BVH file; BvhError naming the file and line on malformed input."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise BvhError(f"{path}: cannot read BVH file ({exc.strerror or exc})") from None
    lines = text.splitlines()
    names: list[str] = []
    parents: list[int] = []
    offsets: list[np.ndarray] = []
    channels: list[list[str]] = []
    end_sites: dict[int, np.ndarray] = {}
    stack: list[int] = []  # joint indices; -2 marks an End Site block
    pending: int | None = None
    i = 0

    def fail(line_no: int, why: str) -> BvhError:
        return BvhError(f"{path}: line {line_no + 1}: {why}")

    while i < len(lines) and not lines[i].strip():
        i += 1
    if i >= len(lines) or lines[i].strip().upper() != "HIERARCHY":
        raise BvhError(f"{path}: not a BVH file (no HIERARCHY header)")
    i += 1
    while i < len(lines):
        tok = lines[i].split()
        if not tok:
            i += 1
            continue
        key = tok[0].upper()
        if key in ("ROOT", "JOINT"):
            if len(tok) < 2:
                raise fail(i, f"{tok[0]} without a name")
            if key == "ROOT" and stack:
                raise fail(i, "ROOT inside another joint")
            names.append(" ".join(tok[1:]))
            parents.append(stack[-1] if stack else -1)
            offsets.append(np.zeros(3))
            channels.append([])
            pending = len(names) - 1
        elif key == "END":
            pending = -2
        elif key == "{":
            if pending is None:
                raise fail(i, "'{' without a joint")
            stack.append(pending)
            pending = None
        elif key == "}":
            if not stack:
                raise fail(i, "unbalanced '}'")
            stack.pop()
        elif key == "OFFSET":
            try:
                off = np.array([float(v) for v in tok[1:4]])
            except ValueError:
                raise fail(i, f"bad OFFSET {' '.join(tok[1:])!r}") from None
            if off.size != 3 or not stack:
                raise fail(i, "OFFSET needs 3 numbers inside a joint")
            if stack[-1] == -2:
                # End Site: attach to the enclosing joint.
                owner = next(j for j in reversed(stack) if j >= 0)
                end_sites[owner] = off
            else:
                offsets[stack[-1]] = off
        elif key == "CHANNELS":
            if not stack or stack[-1] < 0:
                raise fail(i, "CHANNELS outside a joint")
            try:
                n = int(tok[1])
            except (IndexError, ValueError):
                raise fail(i, "CHANNELS needs a count") from None
            chans = tok[2:]
            bad = [c for c in chans if c[:1].upper() not in _AXES or
                   c[1:].lower() not in ("position", "rotation")]
            if len(chans) != n or bad:
                raise fail(i, f"expected {n} channels like Xrotation, got {' '.join(chans)!r}")
            channels[stack[-1]] = chans
        elif key == "MOTION":
            break
        else:
            raise fail(i, f"unexpected {tok[0]!r} in HIERARCHY")
        i += 1
    if not names:
        raise BvhError(f"{path}: no ROOT joint")
    if stack:
        raise BvhError(f"{path}: hierarchy ends inside joint {names[stack[-1]]!r} (missing '}}')")
    if i >= len(lines):
        raise BvhError(f"{path}: no MOTION section")
    n_frames, frame_time = None, None
    i += 1
    while i < len(lines) and (n_frames is None or frame_time is None):
        s = lines[i].strip()
        low = s.lower()
        try:
            if low.startswith("frames:"):
                n_frames = int(s.split(":", 1)[1])
            elif low.startswith("frame time:"):
                frame_time = float(s.split(":", 1)[1])
            elif s:
                raise fail(i, f"expected 'Frames:' and 'Frame Time:', got {s[:40]!r}")
        except ValueError:
            raise fail(i, f"bad number in {s!r}") from None
        i += 1
    if n_frames is None or frame_time is None or frame_time <= 0:
        raise BvhError(f"{path}: MOTION needs 'Frames:' and a positive 'Frame Time:'")
    n_ch = sum(len(c) for c in channels)
    rows = [ln for ln in lines[i:] if ln.strip()]
    if len(rows) < n_frames:
        raise BvhError(f"{path}: header says {n_frames} frames but the file has {len(rows)} rows")
    widths = sorted({len(r.split()) for r in rows[:n_frames]})
    if widths != [n_ch]:
        raise BvhError(f"{path}: motion rows have {widths} values, the hierarchy has {n_ch} channels")
    try:
        motion = np.array([r.split() for r in rows[:n_frames]], dtype=np.float64)
    except ValueError as exc:
        raise BvhError(f"{path}: non-numeric motion data ({exc})") from None
    return Bvh(path=path, names=names, parents=np.array(parents), offsets=np.array(offsets),
               channels=channels, frame_time=float(frame_time), motion=motion.reshape(n_frames, n_ch),
               end_sites=end_sites)
