"""Model silhouette of a posed mesh in one camera: mask, contour and rim points (paper §2.4).

``SilhouetteRenderer`` holds the edge adjacency of one mesh topology, so tracking many frames or sampled
poses only projects, fills and tests the rim per call.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..camera import Camera
from .edge_topology import EdgeTopology, build_edge_topology
from .rasterize import faces_in_front, fill_triangles, mask_contours, project_vertices, validate_vertices
from .rim import RimPoints, contour_generator_edges, front_facing, select_rim


@dataclass
class ModelSilhouette:
    """One view of the posed model.

    Attributes:
        mask: (H, W) bool projected mesh.
        contours: list of (K, 2) float boundary pixel centres of ``mask`` (outer outlines and holes).
        rim: rim vertices and their projections.
        uv: (N, 2) distorted pixel projections of all vertices (meaningless where depth <= near).
        depth: (N,) vertex depths in metres along the optical axis.
    """

    mask: np.ndarray
    contours: list[np.ndarray]
    rim: RimPoints
    uv: np.ndarray
    depth: np.ndarray


class SilhouetteRenderer:
    """Renders silhouettes of meshes sharing one triangle topology.

    Args:
        faces: (M, 3) int triangles, counter-clockwise seen from outside (outward normals).
        n_vertices: number of mesh vertices N.
        rim_tolerance: px; rim vertices must project this close to a mask-contour pixel centre (1.0; a
            projection on the true outline is at most √2/2 px from the nearest boundary pixel centre).
        near: metres; triangles with a vertex at depth <= near are dropped (0.01).
        cull_backfaces: fill front-facing triangles only (about twice as fast; valid for closed meshes
            only, an open skirt shows its inside).
        double_sided: optional (M,) bool faces filled whichever way they face even when culling (an open
            skirt in the same mesh as a closed body).
        name: mesh name used in error messages.
    """

    def __init__(self, faces: np.ndarray, n_vertices: int, rim_tolerance: float = 1.0, near: float = 0.01,
                 cull_backfaces: bool = False, name: str = "mesh", double_sided: np.ndarray | None = None) -> None:
        self.name = name
        self.topology: EdgeTopology = build_edge_topology(faces, n_vertices, name)
        self.rim_tolerance = float(rim_tolerance)
        self.near = float(near)
        self.cull_backfaces = bool(cull_backfaces)
        self.double_sided = None
        if double_sided is not None:
            ds = np.asarray(double_sided, bool).reshape(-1)
            if ds.shape != (len(self.topology.faces),):
                raise ValueError(f"{name}: double_sided has {ds.size} entries for {len(self.topology.faces)} faces")
            self.double_sided = ds

    def render(self, vertices: np.ndarray, camera: Camera) -> ModelSilhouette:
        """Silhouette of the mesh posed at (N, 3) world ``vertices`` (metres) in ``camera``."""
        v, uv, depth, kept, front, mask = self._fill(vertices, camera)
        contours = mask_contours(mask)
        candidates = contour_generator_edges(self.topology, front, kept)
        rim = select_rim(v, uv, candidates, self.topology, contours, self.rim_tolerance)
        return ModelSilhouette(mask, contours, rim, uv, depth)

    def render_mask(self, vertices: np.ndarray, camera: Camera, faces: slice | None = None) -> np.ndarray:
        """(H, W) bool projected mesh only (no contours or rim): what :meth:`render` gives as ``mask``.

        ``faces``: fill only this range of the topology's faces (one part of the mesh; the mask is the union
        of its triangles, so the parts' masks OR-ed together are the whole mesh's)."""
        return self._fill(vertices, camera, faces)[-1]

    def _fill(self, vertices: np.ndarray, camera: Camera, part: slice | None = None):
        v = validate_vertices(vertices, self.name)
        topo = self.topology
        if v.shape[0] != topo.n_vertices:
            raise ValueError(f"{self.name}: {v.shape[0]} vertices, the topology has {topo.n_vertices}")
        faces, double = topo.faces, self.double_sided
        if part is not None:
            faces = faces[part]
            double = None if double is None else double[part]
        uv, depth = project_vertices(v, camera)
        kept = faces_in_front(faces, depth, self.near)
        front = front_facing(v, faces, camera.center)
        drawn = kept
        if self.cull_backfaces:
            drawn = kept & (front if double is None else front | double)
        return v, uv, depth, kept, front, fill_triangles(uv, faces[drawn], camera.size)
