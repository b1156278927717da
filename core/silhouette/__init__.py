"""Projected model silhouettes: masks, contours and rim points of posed meshes (paper §2.4)."""

from .edge_topology import EdgeTopology, build_edge_topology
from .rasterize import fill_triangles, mask_contours, project_vertices
from .rim import RimPoints, front_facing
from .silhouette_renderer import ModelSilhouette, SilhouetteRenderer

__all__ = ["EdgeTopology", "ModelSilhouette", "RimPoints", "SilhouetteRenderer", "build_edge_topology",
           "fill_triangles", "front_facing", "mask_contours", "project_vertices"]
