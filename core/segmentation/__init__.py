"""Level-set image segmentation with a shape prior (paper §2.2, §4). Pure numpy / scipy / OpenCV."""

from .finite_differences import curvature
from .levelset import SegmentationDiagnostics, SegmentationResult, segment
from .params import LevelSetParams
from .signed_distance import reinitialize, signed_distance

__all__ = ["LevelSetParams", "SegmentationDiagnostics", "SegmentationResult", "curvature", "reinitialize",
           "segment", "signed_distance"]
