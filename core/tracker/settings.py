"""Tracker settings with documented defaults."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..pose.solver import SolverOptions
from ..segmentation.params import LevelSetParams


@dataclass
class TrackerSettings:
    """How hard the tracker works per frame.

    Attributes:
        outer_iterations: segmentation <-> pose alternations per frame (paper Fig. 11 loop).
        icp_iterations: rim/contour correspondence rounds per alternation (§2.4), at most.
        icp_tolerance: the rounds stop when a round changes no pose parameter by more than this
            (rad, or m for the root translation; 1e-3 = 0.06 deg, 1 mm).
        solver: options of each pose solve (a few linearisations per ICP round suffice).
        segmentation: level-set parameters (§2.2).
        segment: run the level-set segmentation (False: use the background-plate difference only).
        max_points_per_view: rim points kept per camera and round (uniformly subsampled).
        symmetric: also match contour points to the nearest model rim point (stops shrinking).
        prior_angle_weight, prior_root_rotation_weight, prior_root_weight: temporal prior weights pulling
            unobservable directions towards the prediction, in px^2 per rad^2 (joint angles, pelvis
            rotation) and px^2 per m^2 (pelvis translation): the solver's residuals are reprojection
            distances in pixels.
        neutral_weight: on the first frame (no history) a pull of the joint angles towards the rest pose,
            px^2 per rad^2, so that what the silhouettes cannot show stays anatomically neutral.
        hip_rotation_neutral_weight: on every frame a pull of the hips' rotations about the thighs' long axes
            towards the rest pose, px^2 per rad^2 (core.tracker.priors.tracking_prior), with a skirt or with
            ankles that have an adduction DoF: a skirt hides the thighs, and a spurious knee bend let the
            standing leg's rotation run to its limit (dance 240 frames: 18 lost frames without, none with
            1000; 300: one); without a skirt, the straight leg's rotation and the foot's adduction traded
            against each other (skirt take tracked without the cloth model, walk 240 frames: hip rotation
            error 2.90 deg before the adduction DoF, 5.80 with it and this pull only under a skirt, 3.98 with
            it; a subject without a skirt, CMU 131_03, 240 frames: 1.73 and 1.52).
        ankle_adduction_neutral_weight, ankle_adduction_neutral_scale_deg: on every frame a pull of the ankles'
            adduction (toes in / out) towards the rest pose, px^2 per rad^2, divided by
            ``1 + (predicted angle / scale)^2`` so that a clearly turned foot is pulled less (scale 0: not
            robust). With the knee straight a foot's turn and the leg's rotation draw the same outline; without
            the pull the pair drifted against each other (knee-up, 240 frames: hip rotation error 0.99 deg
            without the adduction DoF, 3.12 with it and no pull, 1.62 with 3000 / 10 deg).
        start_min_frames, start_max_frames, start_margin: without a start pose the automatic first-frame
            guesses are tracked side by side until, after at least ``start_min_frames`` frames, one's mean
            silhouette error is lower by ``start_margin`` than the other's, or for ``start_max_frames``
            frames; then the best one's frames are yielded (a latency of that many frames at the start).
        mirrored_thigh_starts: with a skirt and no start pose, each start's first-frame fit with one thigh
            mirrored front / back about the vertical (the knee turned to keep the shank; core.tracker.leg_mirror)
            is fitted as one more start and takes part in the same vote, unless its fit went back to the original
            side of the vertical (the same start refitted: on the heavy take such a refit won the vote with the
            hips 3 deg worse). A skirt to below the knees hides which way a thigh points: a petite subject's
            "depressed" walk in a midi skirt (hem 5-10 cm below the knees, high layout, 95 frames) started with
            the right thigh forward where the truth's is behind and stayed wrong for about 65 frames (knee 8.39
            deg, hip 12.91, 47 frames lost); with it knee 1.39, hip 1.98, none lost. Every other bench take's
            start is unchanged (bit for bit); the first frame fits up to three times as many starts
            (docs/BENCHMARKS.md, session 19).
        velocity_prediction: predict each frame from the last two (constant velocity) rather than the last.
        samples: neighbouring start poses tried when the silhouette error stays above ``resample_error``.
        sample_spread_deg, sample_spread_m: spreads of those samples.
        headings: initial headings tried on the first frame, degrees.
        initial_stride_deg: hip flexion of the strides (one leg forward, the other back) tried at every heading.
        search_height_px: the first frame's search runs on images downscaled to about this height (never
            upscaled); the best ``search_refined`` guesses are refined at full size.
        first_icp_factor: the first frame's fits (without history: from a start pose or the search's guesses)
            and the search's full-size refinements run this many times ``icp_iterations`` ICP rounds.
        search_refined: the search's best coarse fits (3 ICP rounds on the downscaled images) refined at full size,
            the best of them kept. They are refined with the first frame's budget (``first_icp_factor``), not
            ``icp_iterations``: the coarse fits stop short of their basins by different amounts and a 10-round
            refinement still ranks them by how far they got. The dance started at frame 81 (left hip 36, knee
            53 deg) had its coarse fits at the true heading 2nd and 6th (0.223 / 0.242), level with one turned by
            113 deg with both knees bent (0.223); refined with 10 rounds that one came first (0.183 against 0.187 /
            0.177 for the 2nd / 6th) and all 17 frames were lost; with 30 rounds the 2nd came first among the best
            3 (0.157 against 0.165 and 0.179): knee 1.37 deg, hip flexion 0.73, none lost. The bench takes' first
            frames (61) changed, their knee / hip errors the same or lower (dance 1.31 / 2.37 -> 0.81 / 1.00,
            strutting 1.53 / 3.91 -> 0.77 / 0.49) but the knee-up's (0.80 / 1.91 -> 0.88 / 1.95); the first frame
            +5 % / +22 % (tall / dance, each run right after main's on a shared machine). With 6 refined the dance's
            6th came first (0.105; knee 1.45, hip 1.19, none lost), the other first frames as with 3, +23 % time.
        consistent_first_masks: the first frame's plate differences are kept only where the next
            ``first_vote_frames`` frames and the other views' visual hull (voxels of ``hull_voxel_m``) confirm
            them (removes transient occluders and clutter; core.segmentation.consistent_masks).
        initial_hip_grid_deg, initial_knee_grid_deg: hip / knee flexions combined on both legs as first-frame
            start poses at the two best headings.
        initial_raised_legs_deg: (hip, knee) flexions of one leg raised, tried on either side (and with either sign
            of the hip DoF, whose forward direction depends on the rig) as further first-frame starts (the other leg
            straight): a take may start with a knee lifted far past the grid. Knee 50 at hip 70 since session 14: the
            tall subject started at frame 141 (right hip 69, knee 54) had no start near it, its best refined fit came
            from the knee-100 start (0.284, hip 85 / knee 95) and the first frame's fit ended at hip 89 / knee 82 (3
            frames lost; 71 / 58 from the same start refined with 10 rounds, by chance); with it the best refined fit
            is 0.121 (hip 68, knee 59) and 141-157 none lost (knee 2.14 deg, hip flexion 3.66; main's 1.68 / 2.46).
            8 more coarse fits (about 3 s); the bench takes' first frames (61) the same as without it.
        skirt_weight: weight of correspondences on the draped skirt's outline relative to the body's (the
            kinematic draping only approximates the cloth; 0 = the skirt only hides the legs' rims). 0.5: over the
            four 240-frame skirt takes knee 1.50 deg on average against 1.66 with 1.0, the degraded walk 1.23
            against 1.79, the knee bend's hip flexion 3.99 against 3.61 (docs/BENCHMARKS.md, session 8).
        pelvis_rim_weight: with a skirt, weight of correspondences on body vertices bound to the pelvis
            (core.tracker.model.BodyModel.root_bound) that the skirt does not cover (``covered_body_weight``):
            the lower torso above the waistband, the only visible part of the pelvis whose tilt the skirt hides.
            6 since session 21 (3 before): with the covered body at 0 it is what sets the pelvis' tilt besides
            the skirt's waist. Hip flexion lower on every bench take but the strutting walk (1.35 -> 1.46 deg):
            dance 2.09 -> 1.68, angry ring 2.25 -> 1.53, heavy 2.06 -> 1.76, `make demo`'s 1.50 -> 1.04, the
            midi take from its true first frame 5.10 -> 2.05; knees lower but on the walk (0.95 -> 1.02), the
            strutting (1.08 -> 1.20), the paper-degraded walk (1.33 -> 1.36) and the knee bend (0.52 -> 0.54);
            no lost frame (docs/BENCHMARKS.md, sessions 19-21).
        search_pelvis_rim_weight: ``pelvis_rim_weight`` during the first frame's search (None: the same). 3: at 6
            the heavy subject's search returned only wrong starts (the best at mean silhouette error 0.135 with
            the left knee 21 deg off; 11 frames lost) where at 3 it finds the right one (0.084); the first
            frame's fits from the search's starts and the tracking run at ``pelvis_rim_weight`` (session 20).
        covered_body_weight: with a skirt, the weight of correspondences on body vertices the skirt covers in the
            rest pose (core.tracker.model.BodyModel.covered: inside the tube of the skirt draped on the rest
            pose, between waistband and hem) instead of their own (1, or ``pelvis_rim_weight``); None = their
            own. The images show cloth there: where such a vertex comes out on the model's outline (between the
            draped skirt's coarse faces, or where the draping lies tighter than the real cloth) it is matched to
            the real cloth's outline. At ``pelvis_rim_weight`` on the covered hips, a fit from the true pose of
            the knee bend's frames 95-130 tilted the pelvis forward by 3.1 deg (hips +4.1); at 0.5 by 0.3 (hips
            +1.0). Over 240 frames: knee bend hip flexion 3.99 -> 1.55 deg, knee-up 3.90 -> 1.35; with the
            reconstraining's give-up rule too 1.38 / 1.70 (docs/BENCHMARKS.md, session 10). 0 (the covered body
            only hides, like the legs' rims under the skirt): where the real cloth stands away from the legs (a
            stomp kicks it out) they no longer follow it; a forward-leaning stomp's hip flexion 5.61 -> 2.69 deg,
            the four motions' knee 1.00 -> 0.89 on average, hips at most 2.34 -> 2.09, every unseen take's hips
            equal or better; the degraded walk 1.26 -> 1.33 knee, 1.87 -> 2.19 hip (session 18).
        skirt_waist_weight: the same for the skirt particles that hang from the pelvis (not from a leg);
            None = ``skirt_weight``. The free cloth below the waist swings (physical cloth lags, the kinematic
            draping does not), and its outline can only be matched by tilting the hidden pelvis, with both
            hips turned back: 0.2 (measured from the true pose, knee-up frames 105-135: hip flexion within
            5 deg throughout, against a drift to 18 deg with 1.0).
        wind_search_rounds: rounds of the wind search after each pose fit when the model has a skirt (0: no
            wind); wind_turn_deg / wind_force_step_deg: its initial direction and force steps, degrees;
            wind_max_force_deg: the largest force angle tried. The kinematic draping lays a skirt less far
            over a raised thigh than physical cloth lies, and a strong wind lifted the draped skirt's front
            there instead, with the hidden pelvis tilted to match (knee-up: 45 deg of force from frame 163 on,
            hips 6-9 deg too flexed; 20 deg, with ``pelvis_rim_weight`` 3: see docs/BENCHMARKS.md, session 6).
        wind_min_gain: the silhouette error a wind (or tilt) trial must gain to be kept.
        tilt_search_deg, tilt_search_rounds: with a skirt, the pelvis tilt (both hips compensating, so the
            legs stay) searched after each fit with the silhouette error: first step in degrees (halved when
            nothing improves) and rounds (core.tracker.pelvis_tilt); 0 degrees: no search (measured on the
            knee-up from the true pose, frames 76-92: hip flexion 4.54 deg without it, 2.70 with it; over 240
            frames with this session's wind and pelvis weight it trades the tilt against the draped skirt's
            front over a raised thigh: knee-up 3.99 deg with it, 2.55 without, but the knee bend, whose pelvis
            tilts by up to 25 deg, 3.61 with it and 4.12 without; docs/BENCHMARKS.md, session 6). Off (0) since
            session 22: where the silhouette error barely depends on the tilt it follows the draped skirt's
            mismatch, and the constant-velocity prediction carries each accepted tilt into the next frame (a deep
            crouch, Xia "neutral" 16, the hips -10, -32, -62 deg on three frames and lost; without the search the
            take's hips are 1.41 deg, the four motions' hips as good or better, the old / angry high walks' 0.12 /
            0.20 deg worse: docs/BENCHMARKS.md, session 22).
            ``first_tilt_search_deg``: the same for the first frame's fits (from the search's starts), where the
            pelvis may start far from its tilt (a subject bent forward 30 deg: without it the forward-leaning
            stomp lost 12 of its first 25 frames); None = ``tilt_search_deg``.
            ``tilt_refit``: refit the pose from a better tilt (2.10 on those frames, but knee 1.06 vs 0.70 and
            slower, so off). ``tilt_search_alternations``: the search runs in the last this many of a frame's
            ``outer_iterations`` alternations (each search is about 0.25 s a frame); 1 since session 11: with the
            covered body vertices at half weight the fit no longer tilts the pelvis, and over the four 240-frame
            skirt takes one search gives knee 0.94 / hip at most 2.06 deg against 1.00 / 2.10 with two
            (docs/BENCHMARKS.md, session 11).
        transient_filter: keep each frame's segmentations within a few pixels of the previous frame's plate
            differences, so that what shows for one frame only (an occluder, a glitch, the paper's random
            boxes) is cut (with background plates); ``transient_radius``: how far the subject may move between
            frames, as a share of the image height. Off by default until measured on the degraded takes.
        broken_view_fraction: a view whose image no longer shows its clean plate's scene over more than this
            share (core.segmentation.broken_view) is not used on that frame (a broken grab, a flash); a frame
            without any usable view keeps its predicted pose with silhouette error 1.
        tilt_prior_weight: with a skirt, weight (px^2 per rad^2) of a pull of the pelvis tilt towards the
            rig's rest pose (upright; core.pose.solver.TiltPrior); 0 = none.
        lost_iou: a view is counted as lost below this IoU (reported, not fatal).
        seed: seed of the sampling (same seed, same result).
    """

    outer_iterations: int = 2
    icp_iterations: int = 10
    icp_tolerance: float = 1e-3
    solver: SolverOptions = field(default_factory=lambda: SolverOptions(max_iterations=2, normalise="pixels"))
    segmentation: LevelSetParams = field(default_factory=LevelSetParams)
    segment: bool = True
    max_points_per_view: int = 400
    symmetric: bool = True
    prior_angle_weight: float = 10.0
    prior_root_rotation_weight: float = 10.0
    prior_root_weight: float = 10.0
    neutral_weight: float = 50.0
    hip_rotation_neutral_weight: float = 1000.0
    ankle_adduction_neutral_weight: float = 3000.0
    ankle_adduction_neutral_scale_deg: float = 10.0
    start_min_frames: int = 3
    start_max_frames: int = 20
    start_margin: float = 0.02
    mirrored_thigh_starts: bool = True
    velocity_prediction: bool = True
    samples: int = 6
    resample_error: float = 0.25
    sample_spread_deg: float = 8.0
    sample_spread_m: float = 0.03
    headings: tuple[float, ...] = tuple(range(0, 360, 30))
    initial_stride_deg: float = 20.0
    search_height_px: int = 240
    first_icp_factor: int = 3
    search_refined: int = 3
    search_pelvis_rim_weight: float | None = 3.0
    consistent_first_masks: bool = True
    first_vote_frames: int = 2
    hull_voxel_m: float = 0.03
    initial_hip_grid_deg: tuple[float, ...] = (-25.0, 0.0, 25.0)
    initial_knee_grid_deg: tuple[float, ...] = (5.0, 45.0)
    initial_raised_legs_deg: tuple[tuple[float, float], ...] = ((70.0, 100.0), (70.0, 50.0))
    skirt_weight: float = 0.5
    pelvis_rim_weight: float = 6.0
    skirt_waist_weight: float | None = 0.2
    covered_body_weight: float | None = 0.0
    wind_search_rounds: int = 2
    wind_turn_deg: float = 45.0
    wind_force_step_deg: float = 10.0
    wind_max_force_deg: float = 20.0
    wind_min_gain: float = 1e-6
    tilt_search_deg: float = 0.0
    first_tilt_search_deg: float | None = 8.0
    tilt_search_rounds: int = 3
    tilt_refit: bool = False
    tilt_search_alternations: int = 1
    tilt_prior_weight: float = 0.0
    transient_filter: bool = False
    transient_radius: float = 0.04
    broken_view_fraction: float = 0.5
    lost_iou: float = 0.6
    seed: int = 0

    def __post_init__(self) -> None:
        for label in ("first_icp_factor", "search_refined"):
            if getattr(self, label) < 1:
                raise ValueError(f"TrackerSettings: {label} must be >= 1, got {getattr(self, label)}")

    @property
    def first_icp_iterations(self) -> int:
        """ICP rounds of the first frame's fits and of the search's full-size refinements."""
        return self.first_icp_factor * self.icp_iterations
