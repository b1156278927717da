"""packaging/manifest.py: generated ``platforms``/``wheels`` land at the manifest's top level."""

from __future__ import annotations

import tomllib

import pytest

from drapecap.packaging.manifest import manifest_with_wheels, toml_string_list

SOURCE = 'id = "x"\nversion = "0.1.0"\n\n[permissions]\nfiles = "f"\n\n[build]\npaths_exclude_pattern = ["/tests/"]\n'


class TestTomlStringList:
    def test_round_trip(self):
        assert tomllib.loads("a = " + toml_string_list(["./wheels/a.whl", "b"]))["a"] == ["./wheels/a.whl", "b"]

    def test_rejects_quotes(self):
        with pytest.raises(ValueError, match="quotes"):
            toml_string_list(['a"b'])


class TestManifestWithWheels:
    def test_keys_before_first_table_rest_unchanged(self):
        out = manifest_with_wheels(SOURCE, ["./wheels/a.whl"], ["linux-x64"])
        data = tomllib.loads(out)
        assert data["platforms"] == ["linux-x64"] and data["wheels"] == ["./wheels/a.whl"]
        assert data["permissions"] == {"files": "f"} and data["build"] == {"paths_exclude_pattern": ["/tests/"]}
        assert out.startswith('id = "x"\nversion = "0.1.0"\n')
        assert out.index("wheels =") < out.index("[permissions]")

    def test_source_without_tables(self):
        data = tomllib.loads(manifest_with_wheels('id = "x"', [], ["windows-x64"]))
        assert data == {"id": "x", "platforms": ["windows-x64"], "wheels": []}

    def test_generated_key_in_source_is_an_error(self):
        with pytest.raises(ValueError, match=r"m\.toml: 'wheels' is generated"):
            manifest_with_wheels('wheels = []\n' + SOURCE, [], ["linux-x64"], name="m.toml")

    def test_invalid_toml_names_the_file(self):
        with pytest.raises(ValueError, match=r"m\.toml: not valid TOML"):
            manifest_with_wheels("id = ", [], [], name="m.toml")
