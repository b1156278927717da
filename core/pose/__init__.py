"""Pose estimation from point-line correspondences (paper §2.1, §2.4)."""

from .sampling import SamplingResult, best_of_samples, perturbed_poses
from .solver import (PoseSolution, SolverOptions, TemporalPrior, line_residuals, line_rows,
                     solve_pose)

__all__ = [
    "SamplingResult", "best_of_samples", "perturbed_poses",
    "PoseSolution", "SolverOptions", "TemporalPrior", "line_residuals", "line_rows", "solve_pose",
]
