"""Fixtures shared by the operator tests."""

from __future__ import annotations

import argparse

import pytest


@pytest.fixture(scope="module")
def tracked_take(tmp_path_factory, registered):
    """A tiny synthetic walk (3 frames, 160x120, no skirt): (its take spec, ``cli.track.prepare_scene`` to open it
    for tracking). Generated once per test module."""
    from drapecap.cli.track import prepare_scene, resolve_inputs
    from drapecap.sample_scenes import generate_tiny_take

    take = generate_tiny_take(tmp_path_factory.mktemp("tracked") / "walk", motion="walk", frames=3, size=(160, 120),
                              skirt=False, distortion=False, preroll=6)
    return resolve_inputs(argparse.Namespace(take=str(take))), prepare_scene
