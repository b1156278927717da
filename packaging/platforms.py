"""Which platforms and Pythons the extension zips serve, and the wheel tags pip downloads for each."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Platform:
    """A Blender platform name (``linux-x64``) and the pip ``--platform`` tags that serve it, best first."""

    name: str
    pip_tags: tuple[str, ...]


PLATFORMS: dict[str, Platform] = {
    p.name: p
    for p in (
        # glibc 2.28 is Blender 4.2's own floor; pip does not widen manylinux tags, so list both.
        Platform("linux-x64", ("manylinux_2_28_x86_64", "manylinux2014_x86_64")),
        Platform("windows-x64", ("win_amd64",)),
        # pip accepts every macOS up to the one named; 13.0 is what opencv 4.11's wheels need.
        Platform("macos-arm64", ("macosx_13_0_arm64",)),
        Platform("macos-x64", ("macosx_13_0_x86_64",)),
    )
}

# (Python version, CPython ABI tag): 3.11 is Blender 4.2 to 5.0, 3.13 is Blender 5.1 and later.
PYTHONS: tuple[tuple[str, str], ...] = (("3.11", "cp311"), ("3.13", "cp313"))


def platform_or_error(name: str) -> Platform:
    """The :class:`Platform` called ``name``; ValueError listing the known ones otherwise."""
    try:
        return PLATFORMS[name]
    except KeyError:
        raise ValueError(f"unknown platform {name!r}; known: {', '.join(PLATFORMS)}") from None
