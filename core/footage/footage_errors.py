"""Error and warning types of the footage reader."""

from __future__ import annotations


class FootageError(ValueError):
    """Footage that cannot be opened, decoded or matched; the message names the file, frame or camera."""


class FootageWarning(UserWarning):
    """A footage inconsistency that does not stop reading (fps mismatch, size vs calibration, gaps)."""
