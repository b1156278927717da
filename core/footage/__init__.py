"""Footage reading (videos, image sequences) and matching footage to calibrated cameras.

Frames are (H, W, 3) uint8 RGB, read-only; take frame f (1-based) is footage index f - 1 + offset.
"""

from .footage_errors import FootageError, FootageWarning
from .footage_matching import FootageMatch, match_footage
from .footage_naming import footage_key, normalise_name, sole_number
from .open_source import open_source
from .scan_footage import scan_footage_dir
from .image_sequence import IMAGE_EXTENSIONS, ImageSequenceSource
from .footage_source import FootageSource
from .video_source import VIDEO_EXTENSIONS, VideoSource

__all__ = [
    "FootageError", "FootageWarning", "FootageSource", "VideoSource", "ImageSequenceSource",
    "open_source", "FootageMatch", "match_footage", "scan_footage_dir",
    "footage_key", "normalise_name", "sole_number", "IMAGE_EXTENSIONS", "VIDEO_EXTENSIONS",
]
