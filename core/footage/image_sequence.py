"""A numbered image sequence in one folder (000001.png ..., 1.png 2.png ... 10.png), sorted numerically."""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from .footage_errors import FootageError, FootageWarning
from .rgb8 import to_rgb8
from .footage_source import FootageSource

IMAGE_EXTENSIONS = (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".exr", ".bmp", ".webp")
_NUMBERED = re.compile(r"^(?P<prefix>.*?)(?P<number>\d+)(?P<suffix>\D*)$")


@dataclass(frozen=True)
class SequenceFiles:
    """The files of one numbered sequence ``prefix + number + suffix + ext`` in ``folder``.

    ``files`` maps frame number -> path; ``pad`` is the zero-padding width (0: unpadded).
    """

    folder: Path
    prefix: str
    suffix: str
    ext: str
    files: dict[int, Path]
    pad: int

    @property
    def pattern(self) -> str:
        """Human-readable pattern such as ``frame_######.png`` or ``#.png`` (unpadded)."""
        return f"{self.prefix}{'#' * max(self.pad, 1)}{self.suffix}{self.ext}"

    def path_of(self, number: int) -> Path:
        """Path of frame ``number`` whether or not it exists."""
        return self.files.get(number) or self.folder / f"{self.prefix}{str(number).zfill(self.pad)}{self.suffix}{self.ext}"


def is_image_file(path: Path) -> bool:
    """Whether ``path`` has an image extension this reader accepts (case-insensitive)."""
    return path.suffix.lower() in IMAGE_EXTENSIONS


def _groups(folder: Path) -> dict[tuple[str, str, str], dict[str, Path]]:
    """Numbered image files of ``folder`` grouped by (prefix, suffix, lower ext) -> {digits: path}."""
    groups: dict[tuple[str, str, str], dict[str, Path]] = {}
    for path in folder.iterdir():
        if path.name.startswith(".") or not path.is_file() or not is_image_file(path):
            continue
        match = _NUMBERED.match(path.stem)
        if match is None:
            continue
        key = (match["prefix"], match["suffix"], path.suffix.lower())
        groups.setdefault(key, {})[match["number"]] = path
    return groups


def _sequence(folder: Path, key: tuple[str, str, str], by_digits: dict[str, Path]) -> SequenceFiles:
    files: dict[int, Path] = {}
    for digits, path in by_digits.items():
        number = int(digits)
        if number in files:
            raise FootageError(f"{folder}: {files[number].name} and {path.name} are both frame {number}")
        files[number] = path
    padded = [d for d in by_digits if len(d) > 1 and d.startswith("0")]
    pad = min(len(d) for d in by_digits) if padded else 0
    return SequenceFiles(folder, key[0], key[1], key[2], dict(sorted(files.items())), pad)


def find_sequence(path: Path) -> SequenceFiles:
    """The numbered sequence in folder ``path``, or the one containing image file ``path``.

    FootageError when the folder has no numbered images or several different sequences.
    """
    path = Path(path)
    if not path.exists():
        raise FootageError(f"{path}: image sequence does not exist")
    folder = path if path.is_dir() else path.parent
    groups = _groups(folder)
    if path.is_file():
        match = _NUMBERED.match(path.stem)
        key = None if match is None else (match["prefix"], match["suffix"], path.suffix.lower())
        if key is None or key not in groups:
            raise FootageError(f"{path}: not a numbered image of a sequence (expected e.g. 000001.png)")
        return _sequence(folder, key, groups[key])
    if not groups:
        raise FootageError(f"{folder}: no numbered images ({', '.join(IMAGE_EXTENSIONS)}) in the folder")
    if len(groups) > 1:
        found = [_sequence(folder, k, v) for k, v in sorted(groups.items())]
        listing = ", ".join(f"{s.pattern} ({len(s.files)} files)" for s in found)
        raise FootageError(f"{folder}: several image sequences in one folder ({listing}); "
                           f"choose one by passing one of its files")
    (key, by_digits), = groups.items()
    return _sequence(folder, key, by_digits)


def _decode_image(path: Path, index: int) -> np.ndarray:
    """(H, W, 3) uint8 RGB of one image file (read as bytes, so non-ASCII paths work)."""
    try:
        data = np.fromfile(path, dtype=np.uint8)
    except OSError as exc:
        raise FootageError(f"{path}: cannot read frame {index}: {exc}") from None
    image = cv2.imdecode(data, cv2.IMREAD_COLOR | cv2.IMREAD_ANYDEPTH) if data.size else None
    if image is None:
        hint = (" (OpenCV reads EXR only with the environment variable OPENCV_IO_ENABLE_OPENEXR=1)"
                if path.suffix.lower() == ".exr" else "")
        raise FootageError(f"{path}: cannot decode frame {index} as an image{hint}")
    return to_rgb8(image, path, index)


class ImageSequenceSource(FootageSource):
    """A numbered image sequence: footage index i is the file numbered ``first_number + i``.

    ``frame_count`` spans the lowest to the highest number; gaps warn (FootageWarning) when
    opening and reading a missing frame raises FootageError naming the expected file. ``fps`` is
    None unless given. The first image is decoded when opening, to learn the size.
    """

    def __init__(self, path: str | Path, offset: int = 0, fps: float | None = None,
                 cache_size: int = 8) -> None:
        self.sequence = find_sequence(Path(path))
        numbers = list(self.sequence.files)
        self.first_number = numbers[0]
        count = numbers[-1] - numbers[0] + 1
        self.missing_numbers = sorted(set(range(numbers[0], numbers[-1] + 1)) - set(numbers))
        first = _decode_image(self.sequence.files[self.first_number], 0)
        folder = self.sequence.folder
        super().__init__(folder, count, fps, (first.shape[1], first.shape[0]), offset, cache_size)
        first.setflags(write=False)
        self.cache.put(0, first)
        if self.missing_numbers:
            shown = ", ".join(self.sequence.path_of(n).name for n in self.missing_numbers[:5])
            more = "" if len(self.missing_numbers) <= 5 else f" and {len(self.missing_numbers) - 5} more"
            warnings.warn(f"{folder}: {len(self.missing_numbers)} missing frame(s) in "
                          f"{self.sequence.pattern}: {shown}{more}", FootageWarning, stacklevel=2)

    @property
    def files(self) -> list[Path]:
        """The existing image files in frame order (the first is what e.g. Blender loads as the clip)."""
        return list(self.sequence.files.values())

    def _decode(self, index: int) -> np.ndarray:
        number = self.first_number + index
        path = self.sequence.files.get(number)
        if path is None:
            raise FootageError(f"{self.sequence.path_of(number)}: frame {index} is missing from the "
                               f"image sequence {self.sequence.pattern}")
        return _decode_image(path, index)

    def _frame_name(self, index: int) -> str:
        return str(self.sequence.path_of(self.first_number + index))
