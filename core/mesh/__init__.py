"""Triangle-mesh geometry shared by the cloth model and the tracker: validation, outward winding, distances."""

from .distance import check_mesh, closest_on_triangles, exact_distance, orient_outward

__all__ = ["check_mesh", "closest_on_triangles", "exact_distance", "orient_outward"]
