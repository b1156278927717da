"""Silhouette correspondences (paper §2.3-2.4): segmented views prepared for matching, rim-to-contour matching
with robust weights, and the silhouette error. The pose solver turns the matched pixels into Plücker lines
(core.pose.LineCorrespondences.from_pixels)."""

from .rim_matching import match_rim_to_contour
from .robust_weights import huber_weights
from .silhouette_metrics import mask_iou, silhouette_error
from .view_target import ViewTarget, target_from_mask

__all__ = ["ViewTarget", "huber_weights", "mask_iou", "match_rim_to_contour", "silhouette_error",
           "target_from_mask"]
