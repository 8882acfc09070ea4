"""The log's ``task/`` group: the flange's actual and desired pose and the Cartesian error, for every run.

Computed from the logged rows (``state/q`` and ``reference/q`` as stored) by forward kinematics of the plant's own
model, chunk by chunk as the log writer's thread writes each chunk (LogWriter.derive): during the loop, on the
second core, so that neither the hot loop nor the run's wall time pays for it (after the loop it cost 0.3-0.45 s of
a 200 s run at one row per step, the whole of issue 18's margin; docs/performance.md). A sinusoid run's other
datasets are the bits they always were (the group is an addition; tests/test_golden_logs.py), and the group's
values are those of the same kinematics on the log read back (:func:`compute`). Memory: a chunk at a time; the
kinematics is compiled (MuJoCo's mj_kinematics through :mod:`tvblf_cli.engine.mjc`, ~0.6 us a row and side).

Datasets (T rows each, world frame): ``task/flange_pos`` and ``task/flange_pos_d`` (T, 3) m, ``task/flange_quat``
and ``task/flange_quat_d`` (T, 4) unit quaternions [w, x, y, z] (sign chosen with w >= 0),
``task/position_error`` (T,) m = |p_d - p|, ``task/orientation_error`` (T,) rad = the angle of R_d^T R, and with an
``envelope.task``, ``task/margin`` (T,) m (tasks/task_envelope.py).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from tvblf_cli.tasks.flange_fk import FlangeKinematics, _mat_to_quat, flange_rows, quat_angle, rotations_to_quats

__all__ = ["DATASETS", "FlangeKinematics", "TaskRows", "_mat_to_quat", "attach", "compute", "flange_rows", "quat_angle",
           "rotations_to_quats"]

DATASETS = (
    ("task/flange_pos", 3, "m"),
    ("task/flange_pos_d", 3, "m"),
    ("task/flange_quat", 4, "1"),
    ("task/flange_quat_d", 4, "1"),
    ("task/position_error", 0, "m"),
    ("task/orientation_error", 0, "rad"),
)
INPUTS = ("time", "state/q", "reference/q")
"""The streamed datasets the group is computed from."""


class TaskRows:
    """The task/ rows of a block of logged rows (the writer's ``derive`` function, LogWriter.derive): the flange's
    pose by forward kinematics of ``state/q`` and ``reference/q`` as stored, on one private MjData per side (the
    writer's thread calls it while the loop runs on the main thread's plant data)."""

    def __init__(self, model: Any, n: int, margin: Any = None) -> None:
        self.fk, self.fk_d = FlangeKinematics(model, n), FlangeKinematics(model, n)
        self.margin = margin
        self.columns = list(DATASETS) + ([("task/margin", 0, "m")] if margin is not None else [])

    def __call__(self, rows: dict[str, np.ndarray]) -> list[np.ndarray]:
        pos, quat = self.fk(rows["state/q"])
        pos_d, quat_d = self.fk_d(rows["reference/q"])
        out = [pos, pos_d, quat, quat_d, np.linalg.norm(pos_d - pos, axis=1), quat_angle(quat, quat_d)]
        if self.margin is not None:
            out.append(self.margin(rows["time"], pos, pos_d))
        return out


def attach(writer: Any, model: Any, n: int, float32: bool = False, margin: Any = None) -> TaskRows:
    """Declare the task/ datasets on a writer before its first row: each chunk's task/ rows are computed as the
    chunk goes to disk, on the writer's thread during the loop (LogWriter.derive), not after it.

    ``margin``: None, or a function (t, pos, pos_d block) -> margin block of ``envelope.task``."""
    rows = TaskRows(model, n, margin)
    writer.derive(rows.columns, rows, INPUTS, float32=float32)
    return rows


def compute(f: Any, model: Any, n: int, margin: Any = None) -> dict[str, np.ndarray]:
    """The task/ group of an open log computed again from its stored rows, in one block: what :func:`attach`
    writes, for checks (tests/sim/test_task_log.py) and for a log written before the group existed."""
    task = TaskRows(model, n, margin)
    return dict(zip([name for name, _, _ in task.columns], task({name: f[name][()] for name in INPUTS})))
