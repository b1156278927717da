"""The repository speaks to users and maintainers: no numbered work-session entries and no absolute paths of a
development machine anywhere in its tracked text (code, docstrings, docs, README). Cite a date, a commit or a
docs/BENCHMARKS.md section instead."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

# A numbered work-session entry, or one that defers work to a later one, in any case (samples below).
SESSION_ENTRY = re.compile(r"\bsessions?\s+\d|\bnext\s+session\b", re.IGNORECASE)
# An absolute path into some machine's own folders (samples below); system folders are fine.
MACHINE_PATH = re.compile(r"(?<![A-Za-z0-9_.:/~*<>\\-])/(?!usr/|etc/|dev/|bin/|proc/|sys/|opt/|lib/|var/)"
                          r"[a-z]{3,}/[A-Za-z0-9_.-]+/")


def tracked_text_files() -> dict[str, str]:
    """Path (relative to the repository) -> text of every tracked file that is UTF-8 text."""
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    texts = {}
    for name in filter(None, out.decode().split("\0")):
        path = REPO / name
        if not path.is_file() or path.is_symlink():
            continue
        data = path.read_bytes()
        if b"\0" in data:
            continue
        try:
            texts[name] = data.decode("utf-8")
        except UnicodeDecodeError:
            continue
    return texts


def offending_lines(pattern: re.Pattern, texts: dict[str, str]) -> list[str]:
    """``file:line: text`` of every line that ``pattern`` finds something in."""
    return [f"{name}:{i}: {line.strip()[:120]}" for name, text in sorted(texts.items())
            for i, line in enumerate(text.splitlines(), 1) if pattern.search(line)]


@pytest.fixture(scope="module")
def texts() -> dict[str, str]:
    return tracked_text_files()


def test_the_checks_find_what_they_look_for():
    # the samples are split so that this file does not match itself
    assert SESSION_ENTRY.search("as measured in Session" + " 22") and SESSION_ENTRY.search("sessions" + " 18-20 found")
    assert SESSION_ENTRY.search("left for the next" + " session")
    assert not SESSION_ENTRY.search("a Blender session keeps its undo history")
    assert MACHINE_PATH.search("scripts in /work/" + "exp/s22/resume2.py")
    assert MACHINE_PATH.search("see /home/" + "ana/takes/")
    assert not MACHINE_PATH.search("read /usr/share/fonts/ or https://example.org/a/b/ or ../shared/data/real/")
    assert not MACHINE_PATH.search("footage at '//clips/cam01/' beside the .blend, or a ~/.cache/drapecap-bench/ take")


def test_no_numbered_session_entries(texts):
    assert texts, "no tracked text files found"
    found = offending_lines(SESSION_ENTRY, texts)
    assert not found, "numbered session entries (cite a date, a commit or a BENCHMARKS section):\n" + "\n".join(found)


def test_no_development_machine_paths(texts):
    found = offending_lines(MACHINE_PATH, texts)
    assert not found, "absolute paths of a development machine:\n" + "\n".join(found)
