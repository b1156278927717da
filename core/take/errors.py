"""The take format's error type: messages name the file and the field."""

from __future__ import annotations

from pathlib import Path


class TakeError(ValueError):
    """A take folder or one of its files is missing or malformed."""


def take_error(path: Path | str, why: str, field: str | None = None) -> TakeError:
    """``TakeError("<path>: <field>: <why>")``."""
    where = f"{path}: {field}: " if field else f"{path}: "
    return TakeError(where + why)
