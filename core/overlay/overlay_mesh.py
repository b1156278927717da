"""One posed mesh to draw over the footage: world vertices, triangles, a tint colour and its opacity."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..silhouette.edge_topology import validate_faces
from ..silhouette.rasterize import validate_vertices


@dataclass
class OverlayMesh:
    """A posed mesh of one frame.

    Attributes:
        name: the mesh's name (used in error messages).
        vertices: (V, 3) world positions, metres.
        triangles: (T, 3) int vertex indices.
        colour: (r, g, b) 0-255 tint.
        alpha: 0-1 opacity of the tint over the footage.
    """

    name: str
    vertices: np.ndarray
    triangles: np.ndarray
    colour: tuple[int, int, int] = (255, 140, 40)
    alpha: float = 0.5

    def __post_init__(self) -> None:
        what = f"mesh '{self.name}'"
        self.vertices = validate_vertices(self.vertices, what)
        self.triangles = validate_faces(self.triangles, len(self.vertices), what)
        colour = np.asarray(self.colour, dtype=np.float64).reshape(-1)
        if colour.size != 3 or not np.all((colour >= 0) & (colour <= 255)):
            raise ValueError(f"{what}: colour must be three values in 0..255, got {self.colour!r}")
        self.colour = tuple(int(round(c)) for c in colour)
        if not 0.0 <= float(self.alpha) <= 1.0:
            raise ValueError(f"{what}: alpha must be in [0, 1], got {self.alpha!r}")
        self.alpha = float(self.alpha)


# Default tints, in the order the meshes are listed (body, skirt, then others).
PALETTE: tuple[tuple[int, int, int], ...] = ((70, 160, 255), (255, 130, 30), (90, 220, 90), (230, 80, 200),
                                             (240, 230, 60), (60, 220, 220))


def palette_colour(index: int) -> tuple[int, int, int]:
    """The default RGB tint of the ``index``-th listed mesh (cycling)."""
    return PALETTE[index % len(PALETTE)]
