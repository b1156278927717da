"""Reading a TOML calibration file with errors that name the file, line and table."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path
from typing import Any

from .errors import fail


def read_toml(path: Path) -> dict[str, Any]:
    """The parsed TOML document; CalibrationError with line and enclosing table on bad syntax."""
    text = read_text(path)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = re.search(r"line (\d+)", msg)
        line = int(m.group(1)) if m else len(text.splitlines())  # "at end of document"
        table = _enclosing_table(text, line)
        inside = f" in table [{table}]" if table else ""
        raise fail(path, f"invalid TOML{inside}: {msg}") from None


def read_text(path: Path) -> str:
    """File contents as text; CalibrationError if missing, unreadable or not UTF-8."""
    try:
        return Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise fail(path, f"file not found ({Path(path).resolve()})") from None
    except UnicodeDecodeError as exc:
        raise fail(path, f"not a UTF-8 text file ({exc.reason} at byte {exc.start})") from None
    except OSError as exc:
        raise fail(path, f"cannot read ({exc.strerror})") from None


def _enclosing_table(text: str, line: int) -> str | None:
    """Name of the last ``[table]`` header at or above 1-based ``line``."""
    table = None
    for raw in text.splitlines()[:line]:
        m = re.match(r"\s*\[\[?\s*([^\]]+?)\s*\]\]?\s*(#.*)?$", raw)
        if m:
            table = m.group(1)
    return table
