"""packaging/stage.py: which files a build keeps, and the staged folder with wheels and generated manifest."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from drapecap.packaging.stage import exclude_patterns, source_files, stage_source

REPO = Path(__file__).resolve().parents[2]
MANIFEST = 'id = "x"\n\n[build]\npaths_exclude_pattern = ["__pycache__/", "/tests/", "/packaging/", "*.blend1"]\n'


def fake_repo(root: Path) -> Path:
    files = {
        "blender_manifest.toml": MANIFEST, "__init__.py": "", "core/a.py": "", "core/__pycache__/a.pyc": "",
        "tests/test_a.py": "", "packaging/build.py": "", "x.blend1": "", "core/tests/keep.py": "",
        "venv313/pyvenv.cfg": "", "venv313/lib/big.py": "",
    }
    for rel, text in files.items():
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text)
    (root / "link.py").symlink_to(root / "__init__.py")
    return root


class TestExcludePatterns:
    def test_repo_manifest_excludes_dev_folders(self):
        patterns = exclude_patterns(REPO)
        for p in ("/tests/", "/bench/", "/sample_scenes/", "/docs/", "/packaging/", "/.venv/"):
            assert p in patterns

    def test_missing_list_names_the_file(self, tmp_path):
        (tmp_path / "blender_manifest.toml").write_text('id = "x"\n')
        with pytest.raises(ValueError, match=r"blender_manifest\.toml: \[build\] paths_exclude_pattern"):
            exclude_patterns(tmp_path)


class TestSourceFiles:
    def test_keeps_only_unexcluded_regular_files_outside_venvs(self, tmp_path):
        # Root-anchored patterns only drop top-level folders; venvs are dropped whatever their name.
        assert source_files(fake_repo(tmp_path)) == ["__init__.py", "core/a.py", "core/tests/keep.py"]


class TestStageSource:
    def test_stage_has_sources_wheels_and_generated_manifest(self, tmp_path):
        repo = fake_repo(tmp_path / "repo")
        wheel = tmp_path / "cache" / "scipy-1.17.1-cp311-cp311-win_amd64.whl"
        wheel.parent.mkdir()
        wheel.write_bytes(b"w")
        stage = tmp_path / "stage"
        stage.mkdir()
        rel = stage_source(repo, stage, [wheel], ["windows-x64"])
        assert rel == ["./wheels/scipy-1.17.1-cp311-cp311-win_amd64.whl"]
        assert (stage / "wheels" / wheel.name).read_bytes() == b"w"
        assert (stage / "core" / "a.py").is_file() and not (stage / "tests").exists()
        data = tomllib.loads((stage / "blender_manifest.toml").read_text())
        assert data["wheels"] == rel and data["platforms"] == ["windows-x64"]
        assert (repo / "blender_manifest.toml").read_text() == MANIFEST

    def test_non_empty_stage_is_refused(self, tmp_path):
        (tmp_path / "junk").touch()
        with pytest.raises(ValueError, match="must be empty"):
            stage_source(REPO, tmp_path, [], ["linux-x64"])
