"""Parameters of kinematic draping (paper §3)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .frame import WORLD_UP


@dataclass
class DrapeParams:
    """Draping settings; lengths in metres, angles in degrees.

    Attributes:
        threshold: a particle closer than this to the body becomes a fixed point.
        step_deg: rotation per iteration (the paper's 2 degrees).
        iterations: draping iterations (the paper's 50).
        max_stretch: a free edge longer than ``max_stretch * rest`` is reconstrained (Fig. 8).
        reconstrain_iterations: cap on the constraint-projection sweeps.
        reconstrain_target: ratio to rest a stretched edge is pulled back to; None = halfway
            between 1 and ``max_stretch`` (converges better); 1.0 = the paper's "minimal distance".
        reconstrain_relaxation: over-relaxation of the constraint projections (1 = plain
            Gauss-Seidel; 1.5: about half the sweeps on the benchmark poses).
        margin: after draping, particles (except the pinned waistband) are pushed to signed
            distance >= margin.
        lift_step_deg, lift_max_deg: a skirt column whose initial shape cuts into the posed body
            is first swung outward about its waistband particle in these steps, at most this far.
        query_bound: distance queries during the iterations stop at this distance (must exceed
            the largest per-step particle motion plus ``threshold``).
        up: (3,) unit world up (gravity is -up).
        contact_slide: inverse mass (0..1) given to the fixed particles touching the body (not the
            waistband) once reconstraining of the free particles alone stalls: the contacts then
            slide over the skin (kept outside it) instead of holding the free cloth between them
            stretched; 0 = the paper's free-particles-only reconstraining.
        ring_coupling_every, ring_coupling_sweeps: not in the paper: every this many kinematic
            iterations, this many reconstraining sweeps of the free particles (0 = never, the paper's
            draping). Kinematic draping moves each column on its own and only lowers particles, so on a
            raised thigh the columns beside the one lying along it hang straight down, their rings many
            times their rest length; sweeps between the iterations pull them up against the thigh into
            the tent a physical skirt makes, and the iterations then lay them on it.
        reconstrain_give_up_after: from this many sweeps on (0 = never), the reconstraining stops once its
            worst edge, at its recent rate, would still exceed ``max_stretch`` by half again at the end of the
            budget (core.cloth.constraints.reconstrain). Where contacts hold the cloth too far apart (a ring
            around both thighs in a deep knee bend) the sweeps stop at about 12 instead of running the whole
            budget (the draping 17 ms instead of 28); drapings that meet the threshold are not affected.
        reconstrain_momentum, reconstrain_momentum_above: not in the paper: while the worst free edge is longer
            than ``reconstrain_momentum_above`` times its rest length, each reconstraining sweep also moves the
            movable particles by this fraction of their previous sweep's motion (heavy-ball acceleration,
            core.cloth.constraints.reconstrain; 0 = plain sweeps): fewer sweeps to the threshold, and with them
            ``reconstrain_iterations`` 20 instead of 30.

    The tracker drapes with ``TrackerSettings.cloth``; docs/BENCHMARKS.md, section "Tracker defaults", gives the
    figure behind each tuned default (rows ``cloth.<field>``).
    """

    threshold: float = 0.01
    step_deg: float = 2.0
    iterations: int = 50
    max_stretch: float = 1.1
    reconstrain_iterations: int = 20  # see reconstrain_momentum
    reconstrain_target: float | None = None
    margin: float = 0.002
    lift_step_deg: float = 5.0
    lift_max_deg: float = 120.0
    query_bound: float = 0.08
    up: np.ndarray = field(default_factory=lambda: WORLD_UP.copy())
    reconstrain_relaxation: float = 1.5  # new fields last: positional construction unchanged
    contact_slide: float = 0.5
    ring_coupling_every: int = 0
    ring_coupling_sweeps: int = 3
    reconstrain_give_up_after: int = 10
    reconstrain_momentum: float = 0.5
    reconstrain_momentum_above: float = 2.0

    def __post_init__(self) -> None:
        for label in ("threshold", "step_deg", "max_stretch", "lift_step_deg", "query_bound"):
            v = getattr(self, label)
            if not np.isfinite(v) or v <= 0:
                raise ValueError(f"DrapeParams: {label} must be positive, got {v}")
        if self.max_stretch < 1.0:
            raise ValueError(f"DrapeParams: max_stretch must be >= 1, got {self.max_stretch}")
        if min(self.iterations, self.reconstrain_iterations, self.ring_coupling_every, self.ring_coupling_sweeps,
               self.reconstrain_give_up_after) < 0:
            raise ValueError("DrapeParams: iteration counts must be >= 0")
        if not 0 < self.reconstrain_relaxation < 2:
            raise ValueError("DrapeParams: reconstrain_relaxation must be in (0, 2), got "
                             f"{self.reconstrain_relaxation}")
        if not 0 <= self.reconstrain_momentum < 1:
            raise ValueError(f"DrapeParams: reconstrain_momentum must be in [0, 1), got {self.reconstrain_momentum}")
        if not self.reconstrain_momentum_above >= 1:
            raise ValueError("DrapeParams: reconstrain_momentum_above must be >= 1 (a stretch ratio), got "
                             f"{self.reconstrain_momentum_above}")
        if not 0 <= self.contact_slide <= 1:
            raise ValueError(f"DrapeParams: contact_slide must be in [0, 1], got {self.contact_slide}")
        if not 0 <= self.margin < self.threshold:
            raise ValueError(f"DrapeParams: margin must be in [0, threshold), got {self.margin}")
        up = np.asarray(self.up, dtype=np.float64).reshape(3)
        n = np.linalg.norm(up)
        if not np.isfinite(n) or n < 1e-9:
            raise ValueError(f"DrapeParams: up must be a non-zero vector, got {self.up}")
        self.up = up / n

    @property
    def step(self) -> float:
        """Rotation per iteration, radians."""
        return np.deg2rad(self.step_deg)
