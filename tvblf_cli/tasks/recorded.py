"""trajectory.kind: file -- the replay of recorded joint positions (CSV, NPZ, or an HDF5 dataset such as a tvblf
log's state/q), interpolated through the samples by a C2 spline, or near them by a smoothing spline.

Readers (docs/tasks.md):
- CSV (.csv, .txt, .tsv; comma, semicolon, tab or space separated; '#' comments): a time column, then one column
  per joint. A header row is allowed; with one, columns named dq* / ddq* are velocities / accelerations (as many as
  the position columns) and are used instead of the spline's.
- NPZ: arrays ``time`` (or ``t``) and ``q`` ((K, n) or (K,) for one joint), optional ``dq``, ``ddq``; ``dataset``
  and ``time_dataset`` name others.
- HDF5 (.h5, .hdf5): ``dataset`` (default ``state/q``, a tvblf log's joint positions) and ``time_dataset``
  (default ``time``).
Times are shifted so that the first sample is at t = 0. Without velocities the reference is the interpolating
spline of tasks/ppoly.py (quintic, C4, through every sample). ``smoothing: sigma`` (rad) fits instead a quintic
smoothing spline per joint whose RMS distance to the samples is about sigma (FITPACK's s = K sigma^2); the fit
residual at the samples is what ``validate`` prints and the log keeps (trajectory_fit_residual_*).
"""

from __future__ import annotations

import hashlib
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import Field

from tvblf_cli.errors import ScenarioError
from tvblf_cli.scenario.types import StrictModel
from tvblf_cli.tasks import ppoly

MAX_FILE_BYTES = 1 << 30
TEXT_IN_LOG_BYTES = 1 << 20
"""A file up to this size goes into the log's provenance as text (CSV) ; larger ones, and binary files, by hash and
size only."""
CSV_SUFFIXES = (".csv", ".txt", ".tsv", ".dat")
HDF5_SUFFIXES = (".h5", ".hdf5")


class FileSpec(StrictModel):
    """A recorded motion: times and joint positions (velocities, accelerations if given) from a file."""

    kind: Literal["file"] = "file"
    path: str = Field(min_length=1, max_length=4096, description="CSV, NPZ or HDF5 file, relative to the scenario "
                      "file (the resolved scenario holds the absolute path)")
    dataset: str | None = Field(default=None, min_length=1, description="HDF5/NPZ: the positions (default "
                                "state/q for HDF5, q for NPZ)")
    time_dataset: str | None = Field(default=None, min_length=1, description="HDF5/NPZ: the times (default time; "
                                     "NPZ also t)")
    smoothing: float = Field(default=0.0, ge=0, le=10.0, description="0: through every sample. > 0: a smoothing "
                             "spline whose RMS distance to the samples is about this (rad), for noisy recordings")

    def loaded(self) -> "Recording":
        return load(self)

    @property
    def n_joints(self) -> int:
        return self.loaded().q.shape[1]

    def misfit(self, n: int) -> tuple[str, str] | None:
        m = self.n_joints
        if m != n:
            return "path", f"{self.path}: {m} joint column{'s' if m != 1 else ''} after the time; the arm has {n} joints"
        return None

    def segments(self, n: int) -> ppoly.Segments:
        fit = self.misfit(n)
        if fit is not None:
            raise ScenarioError(f"trajectory.{fit[0]}: {fit[1]}")
        return self.loaded().segments

    def packed(self, n: int) -> tuple[int, np.ndarray]:
        return ppoly.KIND, ppoly.pack(self.segments(n))

    def provenance(self, n: int) -> dict[str, Any]:
        rec = self.loaded()
        return {
            "trajectory_file_path": str(rec.path),
            "trajectory_file_sha256": rec.sha256,
            "trajectory_file_size": rec.size,
            "trajectory_file_text": rec.text,
            "trajectory_file_samples": int(rec.q.shape[0]),
            "trajectory_fit_residual_rms": rec.residual_rms.tolist(),
            "trajectory_fit_residual_max": rec.residual_max.tolist(),
        }


@dataclass(frozen=True)
class Recording:
    path: Path
    sha256: str
    size: int
    text: str
    times: np.ndarray
    q: np.ndarray
    segments: ppoly.Segments
    residual_rms: np.ndarray
    residual_max: np.ndarray


_CACHE: dict[tuple[Any, ...], Recording] = {}


def load(spec: FileSpec) -> Recording:
    """Read, check and fit the file once per (content, options): validate, build and every sample share it."""
    path = Path(spec.path).expanduser()
    where = f"trajectory.path: {spec.path}"
    try:
        st = path.stat()
    except OSError:
        raise ScenarioError(f"{where}: no such file") from None
    if not path.is_file():
        raise ScenarioError(f"{where}: not a regular file")
    if st.st_size > MAX_FILE_BYTES:
        raise ScenarioError(f"{where}: {st.st_size} bytes; at most {MAX_FILE_BYTES} are read")
    key = (str(path.resolve()), st.st_size, st.st_mtime_ns, spec.dataset, spec.time_dataset, spec.smoothing)
    if key in _CACHE:
        return _CACHE[key]
    raw = path.read_bytes()
    suffix = path.suffix.lower()
    if suffix == ".npz":
        t, q, dq, ddq = _read_npz(path, spec, where)
        text = ""
    elif suffix in HDF5_SUFFIXES:
        t, q, dq, ddq = _read_hdf5(path, spec, where)
        text = ""
    elif suffix in CSV_SUFFIXES:
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise ScenarioError(f"{where}: not UTF-8 text (byte {exc.start})") from None
        t, q, dq, ddq = _read_csv(text, where)
        if len(raw) > TEXT_IN_LOG_BYTES:
            text = ""
    else:
        raise ScenarioError(f"{where}: unknown file type {suffix or '(none)'!r} (allowed: "
                            f"{', '.join(CSV_SUFFIXES + ('.npz',) + HDF5_SUFFIXES)})")
    rec = _fit(path, raw, text, t, q, dq, ddq, spec, where)
    _CACHE[key] = rec
    return rec


def _check_times_and_rows(t: np.ndarray, q: np.ndarray, where: str) -> None:
    if t.shape[0] < 2:
        raise ScenarioError(f"{where}: too few rows ({t.shape[0]}); at least 2 samples are needed")
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise ScenarioError(f"{where}: time of row {bad[0]} is {t[bad[0]]}; every time must be finite")
    steps = np.diff(t)
    if np.any(steps <= 0):
        i = int(np.argmax(steps <= 0)) + 1
        what = "duplicated" if steps[i - 1] == 0 else "not sorted"
        raise ScenarioError(f"{where}: times {what}: row {i} has t = {t[i]:.9g} s after t = {t[i - 1]:.9g} s "
                            "(times must strictly increase)")
    bad = np.argwhere(~np.isfinite(q))
    if bad.size:
        r, c = bad[0]
        raise ScenarioError(f"{where}: row {r}, joint column {c} is {q[r, c]}; every value must be finite")


def _fit(path: Path, raw: bytes, text: str, t: np.ndarray, q: np.ndarray, dq: np.ndarray | None,
         ddq: np.ndarray | None, spec: FileSpec, where: str) -> Recording:
    _check_times_and_rows(t, q, where)
    for name, block in (("dq", dq), ("ddq", ddq)):
        if block is not None:
            _check_times_and_rows(t, block, f"{where} ({name})")
    t = t - t[0]
    residual = np.zeros_like(q)
    if spec.smoothing > 0:
        if dq is not None or ddq is not None:
            raise ScenarioError(f"{where}: smoothing fits positions only; the file also gives velocities or "
                                "accelerations (drop them, or set smoothing: 0)")
        qs, dq, ddq = _smooth(t, q, spec.smoothing, where)
        residual = qs - q
        q = qs
    seg = ppoly.build(t, q, dq, ddq, where=where)
    return Recording(
        path=path.resolve(), sha256=hashlib.sha256(raw).hexdigest(), size=len(raw), text=text, times=t,
        q=q, segments=seg, residual_rms=np.sqrt(np.mean(residual ** 2, axis=0)),
        residual_max=np.abs(residual).max(axis=0),
    )


def _smooth(t: np.ndarray, q: np.ndarray, sigma: float, where: str) -> tuple[np.ndarray, ...]:
    """Per joint, FITPACK's quintic smoothing spline with s = K sigma^2; its values and derivatives at the
    samples become the knots."""
    from scipy.interpolate import UnivariateSpline

    K = t.shape[0]
    if K < 6:
        raise ScenarioError(f"{where}: smoothing needs at least 6 rows ({K} given)")
    out = [np.empty_like(q) for _ in range(3)]
    for j in range(q.shape[1]):
        spl = UnivariateSpline(t, q[:, j], k=5, s=K * sigma ** 2)
        for o in range(3):
            out[o][:, j] = spl(t, nu=o)
    return out[0], out[1], out[2]


_NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$|^[+-]?(nan|inf|infinity)$", re.IGNORECASE)


def _split(line: str) -> list[str]:
    for sep in (",", ";", "\t"):
        if sep in line:
            return [x.strip() for x in line.split(sep)]
    return line.split()


def _read_csv(text: str, where: str) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray | None]:
    rows: list[list[float]] = []
    header: list[str] | None = None
    width = 0
    for lineno, line in enumerate(text.splitlines(), start=1):
        body = line.split("#", 1)[0].strip()
        if not body:
            continue
        cells = _split(body)
        if not rows and header is None and not all(_NUMBER.match(c) for c in cells):
            header = cells
            width = len(cells)
            continue
        if not width:
            width = len(cells)
        if len(cells) != width:
            raise ScenarioError(f"{where}: line {lineno} has {len(cells)} columns; "
                                f"{'the header' if header else 'the first row'} has {width}")
        for c, cell in enumerate(cells):
            if not _NUMBER.match(cell):
                raise ScenarioError(f"{where}: line {lineno}, column {c + 1}: {cell[:40]!r} is not a number")
        values = [float(c) for c in cells]
        for c, v in enumerate(values):
            if not math.isfinite(v):
                raise ScenarioError(f"{where}: line {lineno}, column {c + 1} is {cells[c]}; every value must be "
                                    "finite")
        rows.append(values)
    if width < 2:
        raise ScenarioError(f"{where}: missing columns: {width} column(s); a time column then one per joint is "
                            "needed")
    if not rows:
        raise ScenarioError(f"{where}: too few rows (0); at least 2 samples are needed")
    A = np.asarray(rows, dtype=np.float64)
    t, rest = A[:, 0], A[:, 1:]
    if header is None:
        return t, rest, None, None
    names = [h.lower() for h in header[1:]]
    kinds = ["ddq" if h.startswith("ddq") else "dq" if h.startswith("dq") else "q" for h in names]
    q = rest[:, [i for i, k in enumerate(kinds) if k == "q"]]
    blocks: list[np.ndarray | None] = []
    for kind in ("dq", "ddq"):
        cols = [i for i, k in enumerate(kinds) if k == kind]
        if cols and len(cols) != q.shape[1]:
            raise ScenarioError(f"{where}: {len(cols)} {kind} column(s) for {q.shape[1]} position columns (one "
                                "per joint, or none)")
        blocks.append(rest[:, cols] if cols else None)
    if q.shape[1] == 0:
        raise ScenarioError(f"{where}: missing columns: no position column after the time")
    return t, q, blocks[0], blocks[1]


def _as_2d(a: np.ndarray, name: str, where: str) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    if a.ndim == 1:
        return a[:, None]
    if a.ndim != 2:
        raise ScenarioError(f"{where}: {name} has shape {a.shape}; expected (samples, joints)")
    return a


def _rows_match(t: np.ndarray, blocks: dict[str, np.ndarray], where: str) -> None:
    for name, a in blocks.items():
        if a.shape[0] != t.shape[0]:
            raise ScenarioError(f"{where}: {name} has {a.shape[0]} rows, the times {t.shape[0]}")


def _read_npz(path: Path, spec: FileSpec, where: str) -> tuple[np.ndarray, np.ndarray, Any, Any]:
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except Exception as exc:  # a damaged or foreign file: one line
        raise ScenarioError(f"{where}: cannot read as NPZ ({exc})") from None
    tkey = spec.time_dataset or next((k for k in ("time", "t") if k in arrays), "time")
    qkey = spec.dataset or "q"
    for key in (tkey, qkey):
        if key not in arrays:
            raise ScenarioError(f"{where}: no array {key!r} (arrays: {', '.join(sorted(arrays)) or 'none'})")
    t = np.asarray(arrays[tkey], dtype=np.float64).reshape(-1)
    q = _as_2d(arrays[qkey], qkey, where)
    extra = {k: _as_2d(arrays[k], k, where) for k in ("dq", "ddq") if k in arrays and spec.dataset is None}
    _rows_match(t, {qkey: q, **extra}, where)
    for k, a in extra.items():
        if a.shape != q.shape:
            raise ScenarioError(f"{where}: {k} has shape {a.shape}, q {q.shape}")
    return t, q, extra.get("dq"), extra.get("ddq")


def _read_hdf5(path: Path, spec: FileSpec, where: str) -> tuple[np.ndarray, np.ndarray, None, None]:
    import h5py

    qkey = spec.dataset or "state/q"
    tkey = spec.time_dataset or "time"
    try:
        with h5py.File(path, "r") as f:
            for key in (qkey, tkey):
                if key not in f or not isinstance(f[key], h5py.Dataset):
                    names: list[str] = []
                    f.visititems(lambda name, obj: names.append(name) if isinstance(obj, h5py.Dataset) else None)  # noqa: B023 (called at once)
                    raise ScenarioError(f"{where}: no dataset {key!r} (datasets: {', '.join(names[:20]) or 'none'})")
            q = _as_2d(f[qkey][()], qkey, where)
            t = np.asarray(f[tkey][()], dtype=np.float64).reshape(-1)
    except ScenarioError:
        raise
    except Exception as exc:
        raise ScenarioError(f"{where}: cannot read as HDF5 ({exc})") from None
    _rows_match(t, {qkey: q}, where)
    return t, q, None, None
