"""Reading a run log back, with checks: a file that is not a complete tvblf log is a one-line LogFormatError."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from tvblf_cli import SCHEMA_VERSION
from tvblf_cli.errors import LogFormatError
from tvblf_cli.logs.format import REQUIRED_ATTRS, REQUIRED_DATASETS, STATUSES, UNITS, _HDF5_SIGNATURE


@dataclass
class RunLog:
    """A log read into memory: attributes and datasets by their HDF5 path."""

    path: Path
    attrs: dict[str, Any]
    data: dict[str, np.ndarray]
    dataset_attrs: dict[str, dict[str, Any]] = field(default_factory=dict)

    @property
    def time(self) -> np.ndarray:
        return self.data["time"]

    @property
    def status(self) -> str:
        return str(self.attrs.get("status", ""))

    @property
    def name(self) -> str:
        return str(self.attrs.get("scenario_name", self.path.stem))

    @property
    def controller(self) -> str:
        return str(self.attrs.get("controller", ""))

    def __getitem__(self, key: str) -> np.ndarray:
        return self.data[key]


_warned: set[tuple[str, int]] = set()


def read_log(path: str | Path, datasets: Iterable[str] | None = None, warn: bool = True,
             optional: Iterable[str] = ()) -> RunLog:
    """Read a tvblf log, checking that it is one and of this schema version. With ``datasets`` only those are
    read (each must exist); ``optional`` names more that are read when the log has them (a law's signals).

    A log whose run diverged or was interrupted is usable (its data stop where the run stopped); with ``warn``
    one line says so on stderr, once per file and process.

    Raises:
        LogFormatError: missing, unreadable, not HDF5, not a tvblf log, another schema version, or missing data.
    """
    path = Path(path)
    try:
        log = _read_log(path, datasets, tuple(optional))
    except OSError as exc:  # permissions, a damaged file h5py opened but cannot read ...
        raise LogFormatError(f"{path}: unreadable ({exc.strerror or exc})") from None
    if warn and log.status != "completed":
        _warn_status(log)
    return log


def _warn_status(log: RunLog) -> None:
    import sys

    try:
        key = (str(log.path.resolve()), log.path.stat().st_mtime_ns)
    except OSError:
        key = (str(log.path), 0)
    if key in _warned:
        return
    _warned.add(key)
    reason = log.attrs.get("status_reason") or "no reason recorded"
    end = f"t = {float(log.time[-1]):g} s" if "time" in log.data and len(log.time) else "no rows"
    sys.stderr.write(f"tvblf: warning: {log.path}: the run ended {log.status!r} ({reason}); its data stop there "
                     f"({end})\n")


def _per_joint(name: str) -> bool:
    """Whether a dataset has one column per joint: all but a disturbance's own signals (the dragged body's position,
    quaternion and velocity have 3, 4 and 3 columns; docs/log-format.md); disturbance/tau_ext is per joint. The
    task/ group (the flange's pose) is Cartesian: 3 or 4 columns, or one."""
    return (not name.startswith("disturbance/") or name == "disturbance/tau_ext") and not name.startswith("task/")


def _read_log(path: Path, datasets: Iterable[str] | None, optional: tuple[str, ...] = ()) -> RunLog:
    import h5py

    where = str(path)
    if not path.exists():
        raise LogFormatError(f"{where}: no such file")
    if path.is_dir():
        raise LogFormatError(f"{where}: is a directory, expected a .h5 run log")
    with open(path, "rb") as fh:
        head = fh.read(8)
    if head != _HDF5_SIGNATURE:
        raise LogFormatError(f"{where}: not an HDF5 file (expected a tvblf run log written by 'tvblf run')")
    try:
        fh5 = h5py.File(path, "r")
    except OSError as exc:
        raise LogFormatError(f"{where}: unreadable HDF5 file (truncated or damaged?): {exc}") from None
    with fh5:
        attrs = {k: _decode(v) for k, v in fh5.attrs.items()}
        if "schema_version" not in attrs or "scenario_yaml" not in attrs:
            raise LogFormatError(f"{where}: HDF5 file but not a tvblf run log (no schema_version/scenario_yaml attributes)")
        version = attrs["schema_version"]
        if not isinstance(version, int) or version != SCHEMA_VERSION:
            raise LogFormatError(
                f"{where}: schema_version {version} is not supported (this tvblf reads version {SCHEMA_VERSION})"
            )
        for key in REQUIRED_ATTRS:
            if key not in attrs:
                raise LogFormatError(f"{where}: attribute {key!r} is missing")
        if attrs["status"] not in STATUSES:
            raise LogFormatError(f"{where}: attribute 'status' is {attrs['status']!r}; allowed: {', '.join(STATUSES)}")
        wanted = list(datasets) if datasets is not None else _all_datasets(fh5)
        wanted += [name for name in optional if name not in wanted and isinstance(fh5.get(name), h5py.Dataset)]
        for name in REQUIRED_DATASETS:
            if name not in fh5 or not isinstance(fh5[name], h5py.Dataset):
                raise LogFormatError(f"{where}: dataset {name!r} is missing (a schema {SCHEMA_VERSION} log has "
                                     f"{', '.join(REQUIRED_DATASETS)})")
            ndim = 1 if name == "time" else 2
            if fh5[name].ndim != ndim or fh5[name].dtype.kind != "f":
                raise LogFormatError(f"{where}: dataset {name!r} has shape {fh5[name].shape} and type "
                                     f"{fh5[name].dtype}; expected {'(T,)' if ndim == 1 else '(T, joints)'} floats")
        _check_units(fh5, where, wanted)
        _check_shapes(fh5, where, wanted)
        data: dict[str, np.ndarray] = {}
        ds_attrs: dict[str, dict[str, Any]] = {}
        for name in wanted:
            if name not in fh5:
                raise LogFormatError(f"{where}: dataset {name!r} is missing")
            try:
                ds = fh5[name]
                # float32 storage (simulation.log_float32) is widened on read, exactly: readers see float64 only
                data[name] = ds.astype(np.float64)[()] if ds.dtype == np.float32 else ds[()]
            except (OSError, KeyError) as exc:
                raise LogFormatError(f"{where}: dataset {name!r} is unreadable (truncated?): {exc}") from None
            ds_attrs[name] = {k: _decode(v) for k, v in fh5[name].attrs.items()}
    times = data.get("time")
    if times is not None and times.size and not np.isfinite(times).all():  # every figure's and metric's x axis
        k = int(np.flatnonzero(~np.isfinite(times))[0])
        raise LogFormatError(f"{where}: dataset 'time' is {times[k]} at row {k}; a run log's times are finite (row "
                             "k at k x log_every x timestep)")
    return RunLog(path, attrs, data, ds_attrs)


def _check_units(fh5: Any, where: str, wanted: list[str]) -> None:
    """Every dataset whose meaning the schema fixes carries its documented units."""
    for name in [*REQUIRED_DATASETS, *(w for w in wanted if w not in REQUIRED_DATASETS)]:
        expected = UNITS.get(name)
        if expected is None or name not in fh5:
            continue
        units = _decode(fh5[name].attrs.get("units"))
        if units is None:
            raise LogFormatError(f"{where}: dataset {name!r} has no 'units' attribute; expected {expected!r}")
        if units != expected:
            raise LogFormatError(f"{where}: dataset {name!r} has units {units!r}; expected {expected!r}")


def _check_shapes(fh5: Any, where: str, wanted: list[str]) -> None:
    """One row per logged step in every dataset, one column per joint in every joint-major dataset (checked on the
    file's shapes, before anything is read: a cut or mixed file would otherwise fail later, inside a metric)."""
    import collections

    names = [*REQUIRED_DATASETS, *(w for w in wanted if w not in REQUIRED_DATASETS and w in fh5)]
    shapes = {name: fh5[name].shape for name in names}
    rows = shapes["time"][0]
    for name, shape in shapes.items():
        if len(shape) and shape[0] != rows:
            raise LogFormatError(f"{where}: dataset {name!r} has {shape[0]} rows but 'time' has {rows}; every "
                                 "dataset has one row per logged step")
    # Per-joint datasets only: a disturbance's own signals (the dragged object's position, quaternion, velocity)
    # have their own widths (docs/log-format.md).
    columns = {name: shape[1] for name, shape in shapes.items() if len(shape) == 2 and _per_joint(name)}
    joints = collections.Counter(columns.values()).most_common(1)[0][0]
    for name, count in columns.items():
        if count != joints:
            other = next(n for n, c in columns.items() if c == joints)
            raise LogFormatError(f"{where}: dataset {name!r} has {count} columns but {other!r} has {joints}; every "
                                 "dataset has one per joint")


def _all_datasets(fh5: Any) -> list[str]:
    import h5py

    names: list[str] = []
    fh5.visititems(lambda name, obj: names.append(name) if isinstance(obj, h5py.Dataset) else None)
    return names


def _decode(value: Any) -> Any:
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    if isinstance(value, np.generic):
        return value.item()
    return value
