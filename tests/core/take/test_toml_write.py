"""The minimal TOML writer reads back with tomllib."""

from __future__ import annotations

import tomllib

import numpy as np
import pytest

from drapecap.core.take import dumps_toml


class TestDumpsToml:
    def test_round_trip_nested(self):
        doc = {"a": 1, "b": 0.1, "c": "x \"q\" \\", "d": [1.5, 2.0], "t": {"u": True, "n": {"m": np.float64(3.25)}},
               "dotted name": {"k": np.int64(4)}}
        back = tomllib.loads(dumps_toml(doc, header="hello\nworld"))
        assert back == {"a": 1, "b": 0.1, "c": 'x "q" \\', "d": [1.5, 2.0], "t": {"u": True, "n": {"m": 3.25}},
                        "dotted name": {"k": 4}}

    def test_header_is_comment(self):
        assert dumps_toml({"a": 1}, header="hi").splitlines()[0] == "# hi"

    def test_exact_float(self):
        assert tomllib.loads(dumps_toml({"x": 0.1 + 0.2}))["x"] == 0.1 + 0.2

    def test_refuses_nan(self):
        with pytest.raises(ValueError, match="non-finite"):
            dumps_toml({"x": float("nan")})
