"""What the tracker yields per frame."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .skirt_model import DrapedSkirt


@dataclass
class FrameResult:
    """One tracked frame.

    Attributes:
        frame: take frame number (first frame = 1).
        pose: (P,) pose vector (root twist, joint angles in radians; see KinematicChain).
        iou: (C,) silhouette IoU per camera between the projected model and the segmentation.
        error: the frame's silhouette error (1 - mean IoU), the confidence is ``1 - error``.
        iterations: pose-solver linearisations spent on the frame.
        timings: seconds per stage ("read", "segment", "silhouette", "correspond", "solve", "total").
        samples_tried: start poses tried by the sampling step (0 when not needed).
        skirt: the skirt draped on the frame's pose, with the wind estimate (None without the cloth model).
    """

    frame: int
    pose: np.ndarray
    iou: np.ndarray
    error: float
    iterations: int
    timings: dict[str, float] = field(default_factory=dict)
    samples_tried: int = 0
    skirt: DrapedSkirt | None = None

    @property
    def confidence(self) -> float:
        return float(max(0.0, 1.0 - self.error))
