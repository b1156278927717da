"""Atomic folder and file writes never leave a complete-looking half result."""

from __future__ import annotations

from pathlib import Path

import pytest

from drapecap.core.take import atomic_directory, write_text_atomic


class TestAtomicDirectory:
    def test_success_renames(self, tmp_path: Path):
        final = tmp_path / "take"
        with atomic_directory(final) as tmp:
            assert tmp != final and tmp.parent == tmp_path and not final.exists()
            (tmp / "a.txt").write_text("x")
        assert (final / "a.txt").read_text() == "x"
        assert [p.name for p in tmp_path.iterdir()] == ["take"]

    def test_failure_leaves_nothing(self, tmp_path: Path):
        final = tmp_path / "take"
        with pytest.raises(RuntimeError):
            with atomic_directory(final) as tmp:
                (tmp / "a.txt").write_text("x")
                raise RuntimeError("boom")
        assert list(tmp_path.iterdir()) == []

    def test_existing_refused_or_replaced(self, tmp_path: Path):
        final = tmp_path / "take"
        final.mkdir()
        (final / "old.txt").write_text("old")
        with pytest.raises(FileExistsError, match="already exists"):
            with atomic_directory(final):
                pass
        with atomic_directory(final, overwrite=True) as tmp:
            (tmp / "new.txt").write_text("new")
        assert sorted(p.name for p in final.iterdir()) == ["new.txt"]
        assert [p.name for p in tmp_path.iterdir()] == ["take"]


class TestWriteTextAtomic:
    def test_writes_and_replaces(self, tmp_path: Path):
        p = tmp_path / "f.txt"
        write_text_atomic(p, "one")
        write_text_atomic(p, "two")
        assert p.read_text() == "two"
        assert [q.name for q in tmp_path.iterdir()] == ["f.txt"]
