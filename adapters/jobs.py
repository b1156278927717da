"""Long jobs in the scene (tracking, retargeting, overlays): validated when made, then stepped one result at a time.

Core exposes long work as generators yielding one result per unit of work (a frame). A :class:`Job` pairs
such a generator with the writing of each result to the scene (``consume``: results are written as they
arrive, so a cancel keeps everything done so far) and the clean-up (``close``). Making a job validates its
input and raises :class:`UserError` before anything in the scene changes.

:class:`JobRunner` steps a job: the operators' modal loop (``operator_runner``) one step per timer tick,
:func:`run_job` (the command line, background operators) to the end. A generator may yield
``core.jobs.Pending`` markers (progress without a result yet); on cancel, ``core.jobs.CancelRequested`` is
thrown into it and whatever it still yields is consumed, so results computed but not yet handed out are kept.
"""

from __future__ import annotations

import time
from contextlib import contextmanager
from typing import Any, Callable, Iterator

from ..core.jobs import CancelRequested, Pending

# (level, message): level "INFO", "WARNING" or "ERROR", as an operator's report
Report = Callable[[str, str], None]


class UserError(Exception):
    """Bad input found before any work: reported as an error, the scene unchanged."""


def silent(level: str, message: str) -> None:
    """A Report that drops everything (the default of the public functions)."""


@contextmanager
def user_errors(*types: type[Exception]) -> Iterator[None]:
    """Raise exceptions of ``types`` (core's errors naming bad input, OSError) as UserError, same message."""
    try:
        yield
    except types as exc:
        raise UserError(str(exc)) from None


class Job:
    """A long job: ``items`` yields results (and Pending markers), ``consume`` writes one to the scene.

    Attributes:
        items: the work's generator (a generator, so that a cancel can be thrown into it).
        total: the number of results expected (the progress bar's length).
        warnings: things reported as warnings when the job starts (nothing was refused).
    """

    items: Iterator[Any]
    total: int
    warnings: list[str]

    def consume(self, item: Any) -> None:
        """Write one result to the scene."""

    def close(self, cancelled: bool) -> str | None:
        """Release what the job holds (files, sources, changed settings); returns a summary to report, or None."""
        return None


class JobRunner:
    """Steps ``job``, counting results and Pending steps; errors and summaries go to ``report``.

    ``on_result(item)`` runs after each consumed result (e.g. the UI showing the frame just keyed).
    """

    def __init__(self, job: Job, report: Report, on_result: Callable[[Any], None] | None = None) -> None:
        self.job, self.report, self.on_result = job, report, on_result
        self.done = 0
        self.pending = 0  # steps worked on whose results are not handed out yet (core.jobs.Pending)
        self._pending_steps: set = set()
        self.failed = False
        self.started = time.perf_counter()
        for warning in job.warnings:
            report("WARNING", warning)

    def step(self) -> bool:
        """Advance by one item; False when the generator is exhausted. A ``UserError`` raised by the
        work itself is reported and ends the run, keeping what was done."""
        try:
            item = next(self.job.items)
        except StopIteration:
            return False
        except UserError as exc:
            self.report("ERROR", str(exc))
            self.failed = True
            return False
        if isinstance(item, Pending):
            if item.step not in self._pending_steps:  # several ticks may come for one step
                self._pending_steps.add(item.step)
                self.pending += 1
            return True
        self._consume(item)
        return True

    def _consume(self, item: Any) -> None:
        self.job.consume(item)
        if self.on_result is not None:
            self.on_result(item)
        self.done += 1
        self.pending = max(0, self.pending - 1)

    def _flush(self) -> None:
        """On cancel: ask the generator for what it computed but has not handed out yet, and keep it."""
        throw = getattr(self.job.items, "throw", None)
        if throw is None:
            return
        try:
            item = throw(CancelRequested())
            while True:
                if not isinstance(item, Pending):
                    self._consume(item)
                item = next(self.job.items)
        except (StopIteration, CancelRequested, GeneratorExit):
            pass
        except UserError as exc:
            self.report("ERROR", str(exc))

    def end(self, cancelled: bool) -> bool:
        """Close the job (flushing it first on a cancel) and report; True when it was cancelled."""
        if cancelled and not self.failed:
            self._flush()
        close = getattr(self.job.items, "close", None)
        if close is not None:
            close()
        summary = self.job.close(cancelled)
        if summary:
            self.report("INFO", summary)
        elapsed = time.perf_counter() - self.started
        if cancelled:
            self.report("WARNING", f"Cancelled after {self.done}/{self.job.total} in {elapsed:.1f} s "
                                   f"(results so far are kept)")
        else:
            self.report("INFO", f"Done: {self.done} steps in {elapsed:.1f} s")
        return cancelled

    def run(self) -> bool:
        """Step to the end (Ctrl-C cancels, keeping the results); True when it finished without an error."""
        try:
            while self.step():
                pass
        except KeyboardInterrupt:
            self.end(cancelled=True)
            return False
        return not self.end(cancelled=self.failed)


def run_job(job: Job, report: Report, on_result: Callable[[Any], None] | None = None) -> bool:
    """Run ``job`` to the end in this call (see :meth:`JobRunner.run`); True when it finished without an error."""
    return JobRunner(job, report, on_result).run()
