"""Segmentation of each view (paper §2.2, §4): foreground masks from the clean background plates, the level-set
segmentation with the model's shape prior, broken views, and the first frame's masks made consistent in time
and across views. Pure numpy / scipy / OpenCV."""

from .broken_view import broken_view, structure_changed
from .consistent_masks import hull_masks, temporal_vote
from .finite_differences import curvature
from .foreground import foreground_mask, foreground_masks, plate_difference, segment_mask
from .levelset import SegmentationDiagnostics, SegmentationResult, segment
from .params import LevelSetParams
from .signed_distance import reinitialize, signed_distance

__all__ = ["LevelSetParams", "SegmentationDiagnostics", "SegmentationResult", "broken_view", "curvature",
           "foreground_mask", "foreground_masks", "hull_masks", "plate_difference", "reinitialize", "segment",
           "segment_mask", "signed_distance", "structure_changed", "temporal_vote"]
