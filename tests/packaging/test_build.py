"""packaging/build.py: zip naming, listing checks and the size report (the real build runs in
tests/blender/test_installed_extension.py)."""

from __future__ import annotations

from pathlib import Path

from drapecap.packaging.build import BuiltPackage, size_report, zip_name, zip_problems

GOOD = ["blender_manifest.toml", "__init__.py", "core/camera.py", "wheels/a.whl", "wheels/b.whl"]


class TestZipName:
    def test_matches_split_platforms_naming(self):
        assert zip_name("drapecap", "0.1.0", "macos-arm64") == "drapecap-0.1.0-macos_arm64.zip"


class TestZipProblems:
    def test_clean_listing(self):
        assert zip_problems(GOOD, ["b.whl", "a.whl"]) == []

    def test_dev_files_caches_and_missing_files(self):
        names = ["core/camera.py", "tests/test_x.py", "docs/install.md", "core/__pycache__/x.pyc",
                 "packaging/build.py", ".venv/x", "wheels/a.whl"]
        assert zip_problems(names, ["a.whl"]) == [
            "forbidden entry tests/test_x.py", "forbidden entry docs/install.md",
            "forbidden entry core/__pycache__/x.pyc", "forbidden entry packaging/build.py",
            "forbidden entry .venv/x", "missing __init__.py", "missing blender_manifest.toml",
        ]

    def test_wrong_wheels(self):
        assert zip_problems(GOOD, ["a.whl"]) == ["wheels ['a.whl', 'b.whl'] differ from the expected ['a.whl']"]


class TestSizeReport:
    def test_megabytes_and_own_kilobytes(self):
        b = BuiltPackage("linux-x64", Path("d/x.zip"), 3 * 1024 * 1024 + 2048, ("a.whl",), 3 * 1024 * 1024)
        lines = size_report([b]).splitlines()
        assert lines[1].split() == ["linux-x64", "3.0", "3.0", "2", "d/x.zip"]
