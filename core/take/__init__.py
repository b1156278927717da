"""The take folder format (docs/take_format.md): manifest, truth files and atomic writing. Pure Python."""

from .angles_csv import INDEX_COLUMNS, conventions_header, read_angles_csv, write_angles_csv
from .atomic import PARTIAL_PREFIX, atomic_directory, write_text_atomic
from .errors import TakeError
from .manifest import (
    FRAME_FIELD,
    TAKE_FILE,
    CameraFootage,
    TakeManifest,
    TakeTruth,
    dumps_manifest,
    manifest_to_dict,
    read_manifest,
)
from .skirt_vertices import read_skirt_vertices, write_skirt_vertices
from .toml_write import dumps_toml

__all__ = ["FRAME_FIELD", "INDEX_COLUMNS", "PARTIAL_PREFIX", "TAKE_FILE", "CameraFootage", "TakeError",
           "TakeManifest", "TakeTruth", "atomic_directory", "conventions_header", "dumps_manifest", "dumps_toml",
           "manifest_to_dict", "read_angles_csv", "read_manifest", "read_skirt_vertices", "write_angles_csv",
           "write_skirt_vertices", "write_text_atomic"]
