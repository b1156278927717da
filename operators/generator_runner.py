"""Long operators: step a core generator on a timer with a progress bar and ESC to cancel.

Core exposes long jobs as generators yielding one result per unit of work (a frame). An operator
using :class:`GeneratorOperatorMixin` implements ``start`` (validate input, return the generator and the
number of steps; raise ``UserError`` to refuse before anything changes), ``consume`` (write one result to
the scene: results are written as they arrive, so a cancel keeps everything done so far) and ``finish``.
In the UI it runs modally (timer, ``wm.progress_*``, ESC/right-click cancels); in background mode
(``blender -b``, the bpy module) the same loop runs synchronously. A generator may yield
``core.jobs.Pending`` markers (progress without a result yet); on cancel, ``core.jobs.CancelRequested`` is
thrown into it and whatever it still yields is consumed, so results computed but not yet handed out are kept.
"""

from __future__ import annotations

import time
from typing import Any, Iterator

import bpy

from ..core.jobs import CancelRequested, Pending


class UserError(Exception):
    """Bad input found before any work: reported as an error, the scene unchanged."""


class GeneratorOperatorMixin:
    """Mixin for ``bpy.types.Operator`` subclasses that run a generator."""

    timer_interval: float = 0.01

    # ---- to implement ---------------------------------------------------------------------
    def start(self, context) -> tuple[Iterator[Any], int]:
        raise NotImplementedError

    def consume(self, context, item: Any) -> None:
        raise NotImplementedError

    def finish(self, context, cancelled: bool) -> None:
        pass

    # ---- machinery ------------------------------------------------------------------------
    def _begin(self, context) -> bool:
        try:
            self._gen, self._total = self.start(context)
        except UserError as exc:
            self.report({"ERROR"}, str(exc))
            return False
        self._done = 0
        self._pending = 0  # steps worked on whose results are not handed out yet (core.jobs.Pending)
        self._pending_steps: set = set()
        self._started = time.perf_counter()
        self._failed = False
        return True

    def _step(self, context) -> bool:
        """Advance by one item; False when the generator is exhausted. A ``UserError`` raised by the
        work itself is reported and ends the run, keeping what was done."""
        try:
            item = next(self._gen)
        except StopIteration:
            return False
        except UserError as exc:
            self.report({"ERROR"}, str(exc))
            self._failed = True
            return False
        if isinstance(item, Pending):
            if item.step not in self._pending_steps:  # several ticks may come for one step
                self._pending_steps.add(item.step)
                self._pending += 1
            return True
        self._consume(context, item)
        return True

    def _consume(self, context, item) -> None:
        self.consume(context, item)
        self._done += 1
        self._pending = max(0, self._pending - 1)

    def _flush(self, context) -> None:
        """On cancel: ask the generator for what it computed but has not handed out yet, and keep it."""
        throw = getattr(self._gen, "throw", None)
        if throw is None:
            return
        try:
            item = throw(CancelRequested())
            while True:
                if not isinstance(item, Pending):
                    self._consume(context, item)
                item = next(self._gen)
        except (StopIteration, CancelRequested, GeneratorExit):
            pass
        except UserError as exc:
            self.report({"ERROR"}, str(exc))

    def _end(self, context, cancelled: bool) -> set[str]:
        if cancelled and not self._failed:
            self._flush(context)
        close = getattr(self._gen, "close", None)
        if close is not None:
            close()
        self.finish(context, cancelled)
        elapsed = time.perf_counter() - self._started
        what = "Cancelled after" if cancelled else "Done:"
        self.report({"WARNING" if cancelled else "INFO"},
                    f"{what} {self._done}/{self._total} in {elapsed:.1f} s (results so far are kept)"
                    if cancelled else f"{what} {self._done} steps in {elapsed:.1f} s")
        return {"CANCELLED"} if cancelled else {"FINISHED"}

    def execute(self, context):
        if not self._begin(context):
            return {"CANCELLED"}
        try:
            while self._step(context):
                pass
        except KeyboardInterrupt:
            return self._end(context, cancelled=True)
        return self._end(context, cancelled=self._failed)

    def invoke(self, context, event):
        if bpy.app.background or context.window_manager is None or context.window is None:
            return self.execute(context)
        if not self._begin(context):
            return {"CANCELLED"}
        wm = context.window_manager
        self._timer = wm.event_timer_add(self.timer_interval, window=context.window)
        wm.progress_begin(0, max(1, self._total))
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        wm = context.window_manager
        if event.type in {"ESC", "RIGHTMOUSE"}:
            return self._stop_modal(context, cancelled=True)
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        more = self._step(context)
        wm.progress_update(self._done + self._pending)
        if context.area is not None:
            context.area.tag_redraw()
        if not more:
            return self._stop_modal(context, cancelled=self._failed)
        return {"RUNNING_MODAL"}

    def _stop_modal(self, context, cancelled: bool):
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        return self._end(context, cancelled)


CLASSES: tuple = ()
