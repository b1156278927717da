"""Takes generated once per test session (bpy): a tiny distorted dance with skirt, a clean 640x480 walk."""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def tiny_take(tmp_path_factory) -> Path:
    """4 frames, 160x120, skirt, lens distortion (sample_scenes.generate_tiny_take defaults)."""
    from drapecap.sample_scenes import generate_tiny_take

    return generate_tiny_take(tmp_path_factory.mktemp("synth") / "tiny")


@pytest.fixture(scope="session")
def clean_take(tmp_path_factory) -> Path:
    """The clean full-size footage: 2 frames of the walk at 640x480 with skirt, no distortion."""
    from drapecap.sample_scenes import generate_tiny_take

    return generate_tiny_take(tmp_path_factory.mktemp("synth") / "clean", motion="walk", frames=2,
                              size=(640, 480), distortion=False, preroll=12)
