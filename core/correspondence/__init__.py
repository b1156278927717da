"""Silhouette correspondences (paper §2.3–2.4) and silhouette error measures."""

from .contour_points import level_set_contour, level_set_contour_normals, mask_contour
from .rim_matching import Correspondences, MatchParams, match_rim_to_contour, nearest_on_contour
from .robust_weights import huber_weights, robust_scale, robust_weights, tukey_weights
from .silhouette_metrics import mask_iou, mean_contour_distance, silhouette_error
from .target_lines import target_lines

__all__ = ["Correspondences", "MatchParams", "huber_weights", "level_set_contour", "level_set_contour_normals", "mask_contour", "mask_iou",
           "match_rim_to_contour", "mean_contour_distance", "nearest_on_contour", "robust_scale",
           "robust_weights", "silhouette_error", "target_lines", "tukey_weights"]
