"""Long operators: step a core generator on a timer with a progress bar and ESC to cancel.

Core exposes long jobs as generators yielding one result per unit of work (a frame). An operator
using :class:`GeneratorOperatorMixin` implements ``start`` (validate input, return the generator and the
number of steps; raise ``UserError`` to refuse before anything changes), ``consume`` (write one result to
the scene: results are written as they arrive, so a cancel keeps everything done so far) and ``finish``.
In the UI it runs modally (timer, ``wm.progress_*``, ESC/right-click cancels); in background mode
(``blender -b``, the bpy module) the same loop runs synchronously.
"""

from __future__ import annotations

import time
from typing import Any, Iterator

import bpy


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
        self.consume(context, item)
        self._done += 1
        return True

    def _end(self, context, cancelled: bool) -> set[str]:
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
        wm.progress_update(self._done)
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
