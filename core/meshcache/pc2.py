"""The .pc2 point cache (3ds Max / Blender's Mesh Cache modifier), written frame by frame.

Layout (little endian): ``b"POINTCACHE2\\0"``, int32 version (1), int32 points, float32 start frame,
float32 sample rate (frames per sample), int32 samples; then samples x points x 3 float32 positions in
the object's local space. :class:`PC2Writer` rewrites the sample count after every frame, so a file cut
short by a cancel or a crash is still a valid cache of the frames written.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

_MAGIC = b"POINTCACHE2\0"
_HEADER = struct.Struct("<12siiffi")


class PC2Error(ValueError):
    """A .pc2 file that cannot be read or written; the message names the file."""


class PC2Writer:
    """Append frames of (N, 3) positions to a new .pc2 file.

    Args:
        path: the file (created or replaced).
        n_points: vertices per frame.
        start_frame: scene frame of the first sample.
    """

    def __init__(self, path: str | Path, n_points: int, start_frame: float = 1.0) -> None:
        self.path = Path(path)
        if n_points <= 0:
            raise PC2Error(f"{self.path}: a point cache needs at least one point, got {n_points}")
        self.n_points = int(n_points)
        self.start_frame = float(start_frame)
        self.samples = 0
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._file = open(self.path, "wb")
        except OSError as exc:
            raise PC2Error(f"{self.path}: cannot write the point cache ({exc.strerror})") from None
        self._write_header()

    def _write_header(self) -> None:
        self._file.seek(0)
        self._file.write(_HEADER.pack(_MAGIC, 1, self.n_points, self.start_frame, 1.0, self.samples))

    def append(self, positions: np.ndarray) -> None:
        """Add the next frame's (N, 3) positions (object-local metres)."""
        P = np.asarray(positions, dtype="<f4")
        if P.shape != (self.n_points, 3) or not np.all(np.isfinite(P)):
            raise PC2Error(f"{self.path}: frame {self.samples}: need finite ({self.n_points}, 3) positions, "
                           f"got {P.shape}")
        self._file.seek(_HEADER.size + self.samples * self.n_points * 12)
        self._file.write(P.tobytes())
        self.samples += 1
        self._write_header()
        self._file.flush()

    def close(self) -> None:
        if not self._file.closed:
            self._file.close()

    def __enter__(self) -> "PC2Writer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def read_pc2(path: str | Path) -> tuple[np.ndarray, float, float]:
    """(S, N, 3) float32 positions, the start frame and the sample rate of a .pc2 file."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise PC2Error(f"{path}: cannot read ({exc.strerror})") from None
    if len(data) < _HEADER.size:
        raise PC2Error(f"{path}: too short for a .pc2 header ({len(data)} bytes)")
    magic, version, n, start, rate, samples = _HEADER.unpack_from(data)
    if magic != _MAGIC:
        raise PC2Error(f"{path}: not a .pc2 point cache (magic {magic!r})")
    if version != 1 or n <= 0 or samples < 0:
        raise PC2Error(f"{path}: unsupported header (version {version}, {n} points, {samples} samples)")
    need = _HEADER.size + samples * n * 12
    if len(data) < need:
        raise PC2Error(f"{path}: {samples} samples of {n} points need {need} bytes, the file has {len(data)}")
    P = np.frombuffer(data, dtype="<f4", count=samples * n * 3, offset=_HEADER.size).reshape(samples, n, 3)
    return P.copy(), float(start), float(rate)
