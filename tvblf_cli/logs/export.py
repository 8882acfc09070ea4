"""A run log's time series as one table, for tools that do not read HDF5 (spreadsheets, R, MATLAB's readtable):
``tvblf export RUN.h5 --csv`` or ``--parquet``.

One row per logged step; the first column is ``time`` (s), then one column per dataset and joint, named
``<dataset>/<joint name>`` (``state/q/joint1``; the joint names are the log's ``joint_names``) or, for a dataset
that is not per joint, ``<dataset>/<column>`` (``disturbance/object_position/0``) and ``<dataset>`` for a
one-column one. CSV writes every value with 17 significant digits, so reading it back gives the log's float64
values exactly; two comment lines start it (the log and its status; ``# units: s,rad,...`` one per column), which
readers skip with ``comment="#"``. Parquet keeps each column's units in its field metadata.

The file is written to a temporary name beside the target and renamed into place: never a half-written table.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from tvblf_cli.errors import TvblfError
from tvblf_cli.logs.reader import RunLog, _per_joint, read_log
from tvblf_cli.logs.targets import atomic_target, check_file_target

FORMATS = ("csv", "parquet")


def columns(log: RunLog, names: Sequence[str]) -> tuple[list[str], list[str], list[np.ndarray]]:
    """(column names, units, 1-D float arrays) of ``time`` and the datasets ``names`` of ``log``."""
    raw = log.attrs.get("joint_names", [])
    joints = [str(j) for j in (json.loads(raw) if isinstance(raw, str) else raw)]
    out_names, out_units, out_values = ["time"], ["s"], [log.time]
    for name in names:
        arr = np.asarray(log[name], dtype=np.float64)
        attrs = log.dataset_attrs.get(name, {})
        unit = str(attrs.get("units", ""))
        per_joint = attrs.get("joint_units")  # an arm with slide joints: each column's own unit
        per_joint = json.loads(per_joint) if isinstance(per_joint, (str, bytes)) else None
        if arr.ndim == 1:
            labels, cols = [name], [arr]
        else:
            heads = joints if len(joints) == arr.shape[1] and _per_joint(name) else [str(j) for j in
                                                                                     range(arr.shape[1])]
            labels = [f"{name}/{h}" for h in heads]
            cols = [arr[:, j] for j in range(arr.shape[1])]
        out_names += labels
        out_units += ([str(u) for u in per_joint] if isinstance(per_joint, list) and len(per_joint) == len(labels)
                      else [unit] * len(labels))
        out_values += cols
    return out_names, out_units, out_values


def default_datasets(log: RunLog) -> list[str]:
    """Every time series of the log but ``time`` (which is the first column anyway), in the file's order."""
    return [k for k in log.data if k != "time"]


def export(path: str | Path, fmt: str, out: str | Path | None = None,
           datasets: Iterable[str] | None = None) -> Path:
    """Write the log at ``path`` as a ``fmt`` table (``csv`` or ``parquet``) to ``out`` (default: beside the log,
    ``<stem>.csv`` / ``<stem>.parquet``); returns the path written."""
    if fmt not in FORMATS:
        raise TvblfError(f"export: format {fmt!r}: expected one of {', '.join(FORMATS)}")
    path = Path(path)
    target = Path(out) if out is not None else path.with_suffix(f".{fmt}")
    check_file_target(target, "export:")
    if fmt == "parquet":
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            raise TvblfError("export --parquet needs pyarrow: pip install 'tvblf-cli[parquet]' (or pip install "
                             "pyarrow); --csv needs nothing more") from None
    wanted = list(datasets) if datasets is not None else None
    log = read_log(path, ["time", *(d for d in wanted if d != "time")] if wanted is not None else None, warn=False)
    names = [d for d in wanted if d != "time"] if wanted is not None else default_datasets(log)
    header, units, values = columns(log, names)
    with atomic_target(target) as tmp:
        if fmt == "csv":
            _write_csv(tmp, header, units, values, log)
        else:
            _write_parquet(tmp, header, units, values, log)
    return target


def _write_csv(tmp: Path, header: list[str], units: list[str], values: list[np.ndarray], log: RunLog) -> None:
    table = np.column_stack(values) if values[0].size else np.empty((0, len(values)))
    with open(tmp, "w", encoding="utf-8", newline="") as fh:
        fh.write(f"# tvblf log {log.path.name} ({log.attrs.get('scenario_name', '')}, status {log.status})\n")
        fh.write("# units: " + ",".join(units) + "\n")
        fh.write(",".join(header) + "\n")
        np.savetxt(fh, table, fmt="%.17g", delimiter=",")


def _write_parquet(tmp: Path, header: list[str], units: list[str], values: list[np.ndarray], log: RunLog) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    fields = [pa.field(name, pa.float64(), metadata={"units": unit}) for name, unit in zip(header, units)]
    meta = {"tvblf_log": log.path.name, "scenario_name": str(log.attrs.get("scenario_name", "")),
            "status": log.status}
    table = pa.table([pa.array(v) for v in values], schema=pa.schema(fields, metadata=meta))
    pq.write_table(table, tmp)
