"""How operators run the adapters' public functions: once, with reports, or as a modal job.

:class:`ReportingOperatorMixin`: ``execute`` calls ``run(context, report)``; a ``UserError`` is reported as an
error and cancels (the function raised it before changing anything).

:class:`JobOperatorMixin`, for long jobs with a progress bar and ESC to cancel: the operator implements
``start`` (make the job from its properties: a :class:`~.jobs.Job`, validated before anything changes; a
``UserError`` refuses) and may implement ``on_result`` (after each result is written, e.g. show its frame).
In the UI it runs modally (timer, ``wm.progress_*``, ESC/right-click cancels); in background mode
(``blender -b``, the bpy module) the same job runs to the end in ``execute`` (:meth:`.jobs.JobRunner.run`).
"""

from __future__ import annotations

from typing import Any

import bpy

from .jobs import Job, JobRunner, Report, UserError


class ReportingOperatorMixin:
    """Mixin for ``bpy.types.Operator`` subclasses that call one public function: implement ``run``."""

    def run(self, context, report: Report) -> None:
        raise NotImplementedError

    def execute(self, context):
        try:
            self.run(context, lambda level, message: self.report({level}, message))
        except UserError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        return {"FINISHED"}


class JobOperatorMixin:
    """Mixin for ``bpy.types.Operator`` subclasses that run a :class:`~.jobs.Job`."""

    timer_interval: float = 0.01

    # ---- to implement ---------------------------------------------------------------------
    def start(self, context) -> Job:
        raise NotImplementedError

    def on_result(self, context, item: Any) -> None:
        pass

    # ---- machinery ------------------------------------------------------------------------
    def _begin(self, context) -> bool:
        try:
            job = self.start(context)
        except UserError as exc:
            self.report({"ERROR"}, str(exc))
            return False
        self._runner = JobRunner(job, lambda level, message: self.report({level}, message),
                                 lambda item: self.on_result(context, item))
        return True

    def execute(self, context):
        if not self._begin(context):
            return {"CANCELLED"}
        return {"FINISHED"} if self._runner.run() else {"CANCELLED"}

    def invoke(self, context, event):
        if bpy.app.background or context.window_manager is None or context.window is None:
            return self.execute(context)
        if not self._begin(context):
            return {"CANCELLED"}
        wm = context.window_manager
        self._timer = wm.event_timer_add(self.timer_interval, window=context.window)
        wm.progress_begin(0, max(1, self._runner.job.total))
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        wm = context.window_manager
        if event.type in {"ESC", "RIGHTMOUSE"}:
            return self._stop_modal(context, cancelled=True)
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        runner = self._runner
        more = runner.step()
        wm.progress_update(runner.done + runner.pending)
        if context.area is not None:
            context.area.tag_redraw()
        if not more:
            return self._stop_modal(context, cancelled=runner.failed)
        return {"RUNNING_MODAL"}

    def _stop_modal(self, context, cancelled: bool):
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        return {"CANCELLED"} if self._runner.end(cancelled) else {"FINISHED"}
