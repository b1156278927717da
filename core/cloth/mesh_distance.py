from ..mesh.distance import *  # noqa  TEMPORARY shim for running benches; do not commit
from ..mesh.distance import check_mesh, closest_on_triangles, exact_distance, orient_outward  # noqa
