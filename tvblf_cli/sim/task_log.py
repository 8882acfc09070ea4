"""The log's ``task/`` group: the flange's actual and desired pose and the Cartesian error, for every run.

Computed after the loop, from the rows already logged (``state/q`` and ``reference/q``), by forward kinematics of
the plant's own model, before the log is renamed into place: the hot loop does not pay for it, and a sinusoid
run's other datasets are the bits they always were (the group is an addition; tests/test_golden_logs.py). Rows are
read and written in blocks, so memory does not grow with the run's length; the kinematics is compiled (MuJoCo's
mj_kinematics through :mod:`tvblf_cli.engine.mjc`, ~1 us a row).

Datasets (T rows each, world frame): ``task/flange_pos`` and ``task/flange_pos_d`` (T, 3) m, ``task/flange_quat``
and ``task/flange_quat_d`` (T, 4) unit quaternions [w, x, y, z] (sign chosen with w >= 0),
``task/position_error`` (T,) m = |p_d - p|, ``task/orientation_error`` (T,) rad = the angle of R_d^T R, and with an
``envelope.task``, ``task/margin`` (T,) m (tasks/task_envelope.py).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from tvblf_cli.tasks.flange_fk import FlangeKinematics, _mat_to_quat, flange_rows, quat_angle, rotations_to_quats

__all__ = ["DATASETS", "FlangeKinematics", "_mat_to_quat", "flange_rows", "quat_angle", "rotations_to_quats", "write"]

DATASETS = (
    ("task/flange_pos", 3, "m"),
    ("task/flange_pos_d", 3, "m"),
    ("task/flange_quat", 4, "1"),
    ("task/flange_quat_d", 4, "1"),
    ("task/position_error", 0, "m"),
    ("task/orientation_error", 0, "rad"),
)
BLOCK_ROWS = 8192
"""Rows read, converted and written at a time (rounded down to whole chunks of the log, at least one): a few MB at
most, so a long run's peak memory is its short run's (tests/experiments/test_bench.py:
test_memory_does_not_grow_with_duration; 65 536 rows cost ~25 MB more). The blocks go to disk as whole chunks,
around HDF5's chunk cache (LogWriter.write_derived: through it, a 3600 s run at log_every 10 peaked 50 MB higher
than a 60 s one)."""


def _uncached(f: Any, name: str) -> Any:
    """Dataset ``name`` of file ``f`` opened without a chunk cache: its blocks are read once, in order, and the
    cache (8 MiB per dataset in h5py 3.16) would only fill to its size (+16 MB of peak memory for state/q and
    reference/q of a long run)."""
    import h5py

    dapl = h5py.h5p.create(h5py.h5p.DATASET_ACCESS)
    dapl.set_chunk_cache(0, 0, 1.0)
    return h5py.Dataset(h5py.h5d.open(f.id, name.encode(), dapl=dapl))


def write(writer: Any, model: Any, n: int, float32: bool = False, margin: Any = None) -> None:
    """Add the task/ datasets to the writer's file (every row is on disk: after ``writer.end_rows()``).

    ``margin``: None, or a function (t, pos, pos_d block) -> margin block of ``envelope.task``."""
    f = writer.file
    rows = int(f["time"].shape[0])
    names = list(DATASETS) + ([("task/margin", 0, "m")] if margin is not None else [])
    out = {}
    for name, width, units in names:
        shape = (rows,) if width == 0 else (rows, width)
        out[name] = writer.create_derived(name, shape, units, float32)
    fk, fk_d = FlangeKinematics(model, n), FlangeKinematics(model, n)  # one MjData per thread
    if rows == 0:
        return
    from concurrent.futures import ThreadPoolExecutor

    q, q_d = _uncached(f, "state/q"), _uncached(f, "reference/q")
    chunk = int(next(iter(out.values())).chunks[0])
    step = chunk * max(1, BLOCK_ROWS // chunk)
    # The desired rows' kinematics on a second thread (the compiled kinematics releases the GIL): this group is
    # most of what a log_every-1 run pays after its loop (~0.6 us of mj_kinematics per row and side)
    with ThreadPoolExecutor(1, thread_name_prefix="tvblf-task-fk") as pool:
        for start in range(0, rows, step):
            stop = min(rows, start + step)
            desired = pool.submit(fk_d, q_d[start:stop])
            pos, quat = fk(q[start:stop])
            pos_d, quat_d = desired.result()
            _write_block(writer, out, f, margin, start, stop, pos, quat, pos_d, quat_d)


def _write_block(writer: Any, out: dict[str, Any], f: Any, margin: Any, start: int, stop: int, pos: np.ndarray,
                 quat: np.ndarray, pos_d: np.ndarray, quat_d: np.ndarray) -> None:
    """Rows ``start:stop`` of every task/ dataset from the two sides' poses."""
    block = {"task/flange_pos": pos, "task/flange_pos_d": pos_d, "task/flange_quat": quat,
             "task/flange_quat_d": quat_d, "task/position_error": np.linalg.norm(pos_d - pos, axis=1),
             "task/orientation_error": quat_angle(quat, quat_d)}
    if margin is not None:
        block["task/margin"] = margin(f["time"][start:stop], pos, pos_d)
    for name, values in block.items():
        writer.write_derived(out[name], start, values)
