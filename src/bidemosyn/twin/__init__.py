"""The MuJoCo twin of the paper's workcell: objects, scenes, captures, an executor and tasks.

Public entry points (see docs/tasks.md):
- :func:`bidemosyn.twin.tasks.get_task` -> :class:`~bidemosyn.twin.tasks.base.Task`
- :func:`bidemosyn.twin.scene.build_scene` -> :class:`~bidemosyn.twin.scene.Scene`
- :func:`bidemosyn.twin.render.render_capture` -> :class:`bidemosyn.capture.Capture`
- :func:`bidemosyn.twin.executor.execute` -> :class:`~bidemosyn.twin.executor.ExecutionResult`

The pipeline never imports this package's ground truth; only evaluation code does.
"""
