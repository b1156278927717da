"""Reading OpenCV FileStorage files (YAML ``!!opencv-matrix`` or JSON) with our errors."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from .errors import fail
from .values import as_array


class FileStorage:
    """A read-only cv2.FileStorage whose failures raise CalibrationError naming the file."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        if not self.path.is_file():
            raise fail(self.path, f"file not found ({self.path.resolve()})")
        try:
            fs = cv2.FileStorage(str(self.path), cv2.FILE_STORAGE_READ)
        except (cv2.error, SystemError) as exc:
            cause = exc.__cause__ or exc
            raise fail(self.path, f"invalid OpenCV FileStorage: {_short(cause)}") from None
        if not fs.isOpened():
            raise fail(self.path, "cannot be opened as an OpenCV FileStorage (YAML/JSON)")
        self._fs = fs
        root = fs.root()
        self.keys: list[str] = list(root.keys()) if root.isMap() else []

    def has(self, key: str) -> bool:
        """Whether the top-level map has ``key``."""
        return key in self.keys

    def first_key(self, *candidates: str) -> str | None:
        """The first of ``candidates`` present at the top level."""
        return next((k for k in candidates if k in self.keys), None)

    def array(self, key: str, camera: str | None, shape: tuple[int, ...] | None = None) -> np.ndarray:
        """Matrix or numeric sequence ``key`` as float64 of ``shape`` (None: flattened, any length)."""
        node = self._node(key, camera)
        if node.isSeq():
            values = [self._number(node.at(i), key, camera) for i in range(node.size())]
            arr = np.asarray(values, dtype=np.float64)
        else:
            mat = node.mat()
            if mat is None:
                raise fail(self.path, "expected a matrix (!!opencv-matrix) or a list of numbers", camera, key)
            arr = np.asarray(mat, dtype=np.float64)
        if shape is None:
            return as_array(arr.reshape(-1), (-1,), self.path, camera, key)
        if arr.size == int(np.prod(shape)) and arr.ndim == 2 and 1 in arr.shape and len(shape) == 1:
            arr = arr.reshape(-1)  # a row or column vector for a vector field
        return as_array(arr, shape, self.path, camera, key)

    def number(self, key: str, camera: str | None) -> float:
        """A numeric scalar ``key``."""
        return self._number(self._node(key, camera), key, camera)

    def strings(self, key: str) -> list[str]:
        """A sequence of strings (or numbers written as names) ``key``."""
        node = self._node(key, None)
        if not node.isSeq():
            raise fail(self.path, "expected a list of camera names", field=key)
        out = []
        for i in range(node.size()):
            item = node.at(i)
            if item.isString():
                out.append(item.string())
            elif item.isInt():
                out.append(str(int(item.real())))
            else:
                raise fail(self.path, f"entry {i} is not a name", field=key)
        return out

    def _node(self, key: str, camera: str | None) -> cv2.FileNode:
        node = self._fs.getNode(key)
        if node.empty() or node.isNone():
            raise fail(self.path, "missing", camera, key)
        return node

    def _number(self, node: cv2.FileNode, key: str, camera: str | None) -> float:
        if node.isInt() or node.isReal():
            return float(node.real())
        text = node.string() if node.isString() else f"a {_kind(node)}"
        raise fail(self.path, f"non-numeric entry {text!r}", camera, key)


def _kind(node: cv2.FileNode) -> str:
    return "map" if node.isMap() else "list" if node.isSeq() else "value"


def _short(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.split("error: ", 1)[-1] if "error: " in text else text
