"""Silhouette correspondences (paper §2.3-2.4): segmented views prepared for matching, rim-to-contour matching
with robust weights, the matched targets as Plücker lines for the pose solver (LineCorrespondences.from_pixels),
and the silhouette error."""

from .rim_matching import match_rim_to_contour
from .robust_weights import huber_weights
from .silhouette_metrics import mask_iou, silhouette_error
from .target_lines import CorrespondenceError, LineCorrespondences
from .view_target import ViewTarget, target_from_mask

__all__ = ["CorrespondenceError", "LineCorrespondences", "ViewTarget", "huber_weights", "mask_iou", "match_rim_to_contour", "silhouette_error",
           "target_from_mask"]
