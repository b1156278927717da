"""Conventions of core's long jobs (generators yielding one result per unit of work)."""

from __future__ import annotations

from dataclasses import dataclass


class CancelRequested(Exception):
    """Thrown into a core generator (``gen.throw(CancelRequested())``) to stop it early: it first yields
    what it has computed but not yet handed out, then returns. Nothing computed is lost on cancel."""


@dataclass(frozen=True)
class Pending:
    """Yielded (when asked for) by a job that has worked on ``step`` but cannot hand out its result yet,
    so that a caller can show progress and offer to cancel."""

    step: int
    note: str = ""
