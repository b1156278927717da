"""core/overlay/overlay_mesh.py: validation names the mesh; colours and palette."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.overlay.overlay_mesh import PALETTE, OverlayMesh, palette_colour

TRI = np.array([[0, 1, 2]])
VERTS = np.eye(3)


class TestOverlayMesh:
    def test_valid_mesh_is_converted(self):
        m = OverlayMesh("skirt", VERTS.astype(np.float32), TRI.astype(np.int32), colour=(10.2, 20.7, 255), alpha=1)
        assert m.vertices.dtype == np.float64 and m.triangles.dtype == np.int64
        assert m.colour == (10, 21, 255) and m.alpha == 1.0

    @pytest.mark.parametrize("kwargs, field", [
        (dict(vertices=np.zeros((3, 2))), "vertices"),
        (dict(vertices=np.full((3, 3), np.nan)), "non-finite"),
        (dict(triangles=np.array([[0, 1, 3]])), "out of range"),
        (dict(triangles=np.array([[0.0, 1.0, 2.0]])), "integer"),
        (dict(colour=(0, 0, 300)), "colour"),
        (dict(colour=(0, 0)), "colour"),
        (dict(alpha=1.5), "alpha"),
    ])
    def test_bad_input_names_mesh_and_field(self, kwargs, field):
        args = dict(name="body", vertices=VERTS, triangles=TRI) | kwargs
        with pytest.raises(ValueError, match=rf"mesh 'body'.*{field}"):
            OverlayMesh(**args)


class TestPaletteColour:
    def test_cycles_through_the_palette(self):
        assert palette_colour(0) == PALETTE[0] and palette_colour(1) == PALETTE[1]
        assert palette_colour(len(PALETTE)) == PALETTE[0]
        assert len(set(PALETTE)) == len(PALETTE)
