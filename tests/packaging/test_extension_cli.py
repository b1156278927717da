"""packaging/extension_cli.py: Blender's bundled blender_ext.py, found without importing bpy."""

from __future__ import annotations

from pathlib import Path

import pytest

from drapecap.packaging.extension_cli import blender_ext_module, blender_ext_path, validate

REPO = Path(__file__).resolve().parents[2]


class TestBlenderExtPath:
    def test_inside_the_bpy_module(self):
        path = blender_ext_path()
        assert path.name == "blender_ext.py" and path.parts[-4:-1] == ("addons_core", "bl_pkg", "cli")


class TestBlenderExtModule:
    def test_path_pattern_matcher_is_gitignore_like(self):
        m = blender_ext_module().PathPatternMatch(["/tests/", "__pycache__/"])
        assert m.test_path("tests/") and m.test_path("core/__pycache__/") and not m.test_path("core/tests/")


class TestValidate:
    def test_repo_source_validates(self):
        assert "Success" in validate(REPO)

    def test_failure_carries_the_cli_output(self, tmp_path):
        with pytest.raises(RuntimeError, match=r"blender_ext\.py validate .* failed"):
            validate(tmp_path)
