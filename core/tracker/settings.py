"""The tracker's settings, grouped by stage: one object reaches the tracker (``track(..., settings)``).

Every default below was tuned on the benchmark takes; docs/BENCHMARKS.md, section "Tracker defaults", has one row
per tuned default (keyed by the dotted name used here and by ``bench/bench_tracker.py --set``, e.g.
``tilt.search_deg``) with the figure that chose it. Weights of pose priors are in px^2 per rad^2 (or per m^2 for
the pelvis translation): the solver's residuals are reprojection distances in pixels.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from ..cloth.params import DrapeParams
from ..pose.solver import SolverOptions
from ..segmentation.params import LevelSetParams


@dataclass(frozen=True)
class StartSearchSettings:
    """The first frame without a start pose (core.tracker.initialise) and the vote between its starts.

    Attributes:
        min_frames, max_frames: the competing starts are tracked side by side for at least ``min_frames`` frames
            (3) and at most ``max_frames`` (20; the latency of the start) until one's mean silhouette error is lower
            by ``margin``.
        margin: silhouette error (1 - IoU) by which a start must beat the first (best-fitting) one (0.02).
        mirrored_thigh_starts: with a skirt, each start's fit with one thigh mirrored front / back is one more start
            (True): a skirt to below the knees hides which way a thigh points.
        headings: headings about the vertical tried on the first frame, degrees (every 30).
        stride_deg: hip flexion of the strides (one leg forward, the other back) tried at every heading, deg (20).
        search_height_px: the search runs on images downscaled to about this height, px (240; never upscaled).
        icp_factor: the first frame's fits and the search's full-size refinements run this many times
            ``icp.iterations`` ICP rounds (3): a fit stopped early ranks by how far it got, not by its basin.
        refined: the best coarse fits refined at full size, the best of them kept (3).
        pelvis_rim_weight: ``skirt.pelvis_rim_weight`` during the search (3; None: the same): at 6 a heavy subject's
            search returned only wrong starts.
        consistent_masks: the first frame's plate differences kept only where the next ``vote_frames`` frames (2)
            and the other views' visual hull (voxels of ``hull_voxel_m``, 0.03 m) confirm them (True;
            core.segmentation.consistent_masks).
        hip_grid_deg, knee_grid_deg: hip / knee flexions combined on both legs as starts at the two best headings, deg.
        raised_legs_deg: (hip, knee) flexions of one leg raised, tried on either side and with either sign of the hip
            DoF, deg ((70, 100), (70, 50)): a take may start with a knee lifted far past the grid.
    """

    min_frames: int = 3
    max_frames: int = 20
    margin: float = 0.02
    mirrored_thigh_starts: bool = True
    headings: tuple[float, ...] = tuple(range(0, 360, 30))
    stride_deg: float = 20.0
    search_height_px: int = 240
    icp_factor: int = 3
    refined: int = 3
    pelvis_rim_weight: float | None = 3.0
    consistent_masks: bool = True
    vote_frames: int = 2
    hull_voxel_m: float = 0.03
    hip_grid_deg: tuple[float, ...] = (-25.0, 0.0, 25.0)
    knee_grid_deg: tuple[float, ...] = (5.0, 45.0)
    raised_legs_deg: tuple[tuple[float, float], ...] = ((70.0, 100.0), (70.0, 50.0))

    def __post_init__(self) -> None:
        for label in ("icp_factor", "refined"):
            if getattr(self, label) < 1:
                raise ValueError(f"StartSearchSettings: {label} must be >= 1, got {getattr(self, label)}")


@dataclass(frozen=True)
class SegmentationSettings:
    """Each view's segmentation (paper §2.2, core/segmentation).

    Attributes:
        enabled: the level-set segmentation with the model's shape prior (True); False: the plate difference only.
        level_set: the level set's parameters.
        transient_filter: keep each frame's segmentations within ``transient_radius`` (a share of the image height,
            0.04) of the previous frame's plate differences, cutting what shows for one frame only (False: not yet
            measured on the degraded takes).
        broken_view_fraction: a view whose image no longer shows its plate's scene over more than this share is left
            out of the frame (0.5; core.segmentation.broken_view): 0.80-0.90 on corrupted frames, at most 0.36 else.
    """

    enabled: bool = True
    level_set: LevelSetParams = field(default_factory=LevelSetParams)
    transient_filter: bool = False
    transient_radius: float = 0.04
    broken_view_fraction: float = 0.5


@dataclass(frozen=True)
class IcpSettings:
    """Rim-to-contour ICP and pose solve (paper §2.3-2.4, core.tracker.fit).

    Attributes:
        iterations: correspondence rounds per alternation, at most (10).
        tolerance: the rounds stop when a round changes no pose parameter by more than this, rad or m (1e-3 =
            0.06 deg, 1 mm).
        solver: options of each pose solve (2 linearisations per round, residuals in pixels).
        max_points_per_view: rim points and contour points kept per view and round, uniformly subsampled (400).
        symmetric: also match contour points to the nearest rim point (True: stops the model shrinking inside).
        samples: neighbouring start poses tried when the silhouette error stays above ``resample_error`` (6; 0.25).
        sample_spread_deg, sample_spread_m: spreads of those samples, deg (8) and m (0.03).
    """

    iterations: int = 10
    tolerance: float = 1e-3
    solver: SolverOptions = field(default_factory=lambda: SolverOptions(max_iterations=2, normalise="pixels"))
    max_points_per_view: int = 400
    symmetric: bool = True
    samples: int = 6
    resample_error: float = 0.25
    sample_spread_deg: float = 8.0
    sample_spread_m: float = 0.03


@dataclass(frozen=True)
class SkirtSettings:
    """Weights of correspondences under a skirt (paper §4, core.tracker.fit.skirt_row_weights), relative to the
    body's (1).

    Attributes:
        weight: on the draped skirt's outline (0.5; the kinematic draping only approximates the cloth).
        pelvis_rim_weight: on body vertices bound to the pelvis that the skirt does not cover (the lower torso above
            the waistband, the only visible part of the pelvis) (6).
        waist_weight: on skirt particles hanging from the pelvis, whose free cloth swings where the draping does not
            (0.2; None: ``weight``).
        covered_body_weight: on body vertices the skirt covers in the rest pose (0: they only hide, as the legs' rims
            under the skirt; None: their own weight).
    """

    weight: float = 0.5
    pelvis_rim_weight: float = 6.0
    waist_weight: float | None = 0.2
    covered_body_weight: float | None = 0.0


@dataclass(frozen=True)
class WindSearchSettings:
    """The wind search after each pose fit with a skirt (paper §3-4, core.tracker.wind_search).

    Attributes:
        rounds: rounds of the coordinate search (2; 0: no wind).
        turn_deg, force_step_deg: its initial direction and force steps, deg (45, 10; halved when nothing improves).
        max_force_deg: the largest force angle tried, deg (20: a strong wind lifted the draped skirt's front over a
            raised thigh instead of the thigh).
        min_gain: the silhouette error a trial must gain to be kept (1e-6).
    """

    rounds: int = 2
    turn_deg: float = 45.0
    force_step_deg: float = 10.0
    max_force_deg: float = 20.0
    min_gain: float = 1e-6


@dataclass(frozen=True)
class TiltSearchSettings:
    """The pelvis-tilt search with a skirt (both hips compensating, core.tracker.pelvis_tilt).

    Attributes:
        search_deg: first step while tracking, deg (0: off; followed the draped skirt's mismatch in a deep crouch).
        first_search_deg: the same in the first frame's fits, where the pelvis may start far from its tilt (8;
            None: ``search_deg``).
        rounds: rounds, the step halved when neither direction improves (3).
        refit: refit the pose from a better tilt (False: slower, knees worse).
        alternations: the search runs in the last this many of a frame's ``outer_iterations`` (1).
        min_gain: the silhouette error a trial must gain to be kept (1e-6).
    """

    search_deg: float = 0.0
    first_search_deg: float | None = 8.0
    rounds: int = 3
    refit: bool = False
    alternations: int = 1
    min_gain: float = 1e-6


@dataclass(frozen=True)
class PriorSettings:
    """Pulls of the pose solve (core.tracker.priors), px^2 per rad^2 (per m^2 for the pelvis translation).

    Attributes:
        angle_weight, root_rotation_weight, root_weight: the temporal prior towards the prediction on the joint
            angles, the pelvis rotation and translation (10 each).
        neutral_weight: on the first frame (no history), the joint angles' pull towards the rest pose (50).
        hip_rotation_neutral_weight: on every frame, with a skirt or with ankles that can turn the toes, the hips'
            rotation about the thighs' long axes towards rest (1000): a hidden thigh's rotation ran to its limit.
        ankle_adduction_neutral_weight, ankle_adduction_neutral_scale_deg: on every frame the ankles' adduction
            towards rest (3000), divided by ``1 + (predicted angle / scale)^2`` (scale 10 deg; 0: not robust): with
            the knee straight a foot's turn and the leg's rotation draw the same outline.
        tilt_weight: with a skirt, the pelvis tilt's pull towards the rig's upright rest pose (0: none).
    """

    angle_weight: float = 10.0
    root_rotation_weight: float = 10.0
    root_weight: float = 10.0
    neutral_weight: float = 50.0
    hip_rotation_neutral_weight: float = 1000.0
    ankle_adduction_neutral_weight: float = 3000.0
    ankle_adduction_neutral_scale_deg: float = 10.0
    tilt_weight: float = 0.0


@dataclass(frozen=True)
class TrackerSettings:
    """How the tracker works per frame (paper §4, Fig. 11), one group per stage.

    Attributes:
        outer_iterations: segmentation <-> pose alternations per frame (2).
        velocity_prediction: predict each frame from the last two (constant velocity) rather than the last (True).
        seed: seed of the start-pose sampling (same seed, same result).
        start: the first frame's search and the vote between its starts.
        segmentation: each view's segmentation.
        icp: the rim-to-contour ICP, the pose solve and the resampling.
        skirt: correspondence weights under a skirt.
        wind: the wind search.
        tilt: the pelvis-tilt search.
        priors: the pose priors.
        cloth: the skirt's kinematic draping (paper §3; core.cloth.DrapeParams), used on every pose.
    """

    outer_iterations: int = 2
    velocity_prediction: bool = True
    seed: int = 0
    start: StartSearchSettings = field(default_factory=StartSearchSettings)
    segmentation: SegmentationSettings = field(default_factory=SegmentationSettings)
    icp: IcpSettings = field(default_factory=IcpSettings)
    skirt: SkirtSettings = field(default_factory=SkirtSettings)
    wind: WindSearchSettings = field(default_factory=WindSearchSettings)
    tilt: TiltSearchSettings = field(default_factory=TiltSearchSettings)
    priors: PriorSettings = field(default_factory=PriorSettings)
    cloth: DrapeParams = field(default_factory=DrapeParams)

    @property
    def first_icp_iterations(self) -> int:
        """ICP rounds of the first frame's fits and of the search's full-size refinements."""
        return self.start.icp_factor * self.icp.iterations


def with_icp_iterations(settings: TrackerSettings, iterations: int) -> TrackerSettings:
    """``settings`` with ``icp.iterations`` set to ``iterations`` (the first frame's and the search's budgets)."""
    return replace(settings, icp=replace(settings.icp, iterations=iterations))
