"""`tvblf export` (tvblf_cli/logs/export.py): a log's time series as CSV or Parquet, through the CLI. The values read
back equal the log's exactly (CSV writes 17 significant digits); the columns carry the joint names; bad input is one
line and leaves no file."""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest

from tests.conftest import PAPER, cli_in_process


@pytest.fixture(scope="module")
def log(tmp_path_factory):
    out = tmp_path_factory.mktemp("export")
    import subprocess
    import sys

    res = subprocess.run([sys.executable, "-m", "tvblf_cli", "run", str(PAPER / "fig1_tracking.yaml"),
                          "duration=0.05", "--out", str(out), "--quiet"], capture_output=True, text=True, cwd=out)
    assert res.returncode == 0, res.stderr
    return out / "fig1_tracking.h5"


def _h5(path, name):
    with h5py.File(path) as f:
        return f[name][()], json.loads(f.attrs["joint_names"])


def test_csv_has_the_logs_values_exactly_and_joint_named_columns(log, tmp_path, monkeypatch, capsys):
    target = tmp_path / "q.csv"
    code, out, err = cli_in_process(monkeypatch, capsys, "export", log, "--csv", "--datasets",
                                    "state/q,control/tau", "--out", target)
    assert code == 0, err
    assert out.strip() == f"wrote {target}"
    lines = target.read_text().splitlines()
    assert lines[0].startswith("# tvblf log fig1_tracking.h5") and lines[1].startswith("# units: s,rad,")
    header = lines[2].split(",")
    q, joints = _h5(log, "state/q")
    tau, _ = _h5(log, "control/tau")
    assert header == ["time", *(f"state/q/{j}" for j in joints), *(f"control/tau/{j}" for j in joints)]
    table = np.loadtxt(target, delimiter=",", comments="#", skiprows=3)
    t, _ = _h5(log, "time")
    np.testing.assert_array_equal(table[:, 0], t)
    np.testing.assert_array_equal(table[:, 1:8], q)
    np.testing.assert_array_equal(table[:, 8:], tau)


def test_default_is_every_dataset_beside_the_log(log, monkeypatch, capsys):
    code, _, err = cli_in_process(monkeypatch, capsys, "export", log, "--csv")
    assert code == 0, err
    target = log.with_suffix(".csv")
    header = target.read_text().splitlines()[2].split(",")
    with h5py.File(log) as f:
        n_cols = 1 + sum(f[k].shape[1] if f[k].ndim == 2 else 1 for k in _datasets(f) if k != "time")
    assert len(header) == n_cols and "estimate/n_hat/" + _h5(log, "state/q")[1][0] in header


def _datasets(f):
    names = []
    f.visititems(lambda name, obj: names.append(name) if isinstance(obj, h5py.Dataset) else None)
    return names


def test_parquet_has_the_same_columns_and_values(log, tmp_path, monkeypatch, capsys):
    pq = pytest.importorskip("pyarrow.parquet")
    target = tmp_path / "run.parquet"
    code, _, err = cli_in_process(monkeypatch, capsys, "export", log, "--parquet", "-d", "state/dq", "-o", target)
    assert code == 0, err
    table = pq.read_table(target)
    dq, joints = _h5(log, "state/dq")
    assert table.column_names == ["time", *(f"state/dq/{j}" for j in joints)]
    np.testing.assert_array_equal(np.column_stack([table[c].to_numpy() for c in table.column_names[1:]]), dq)
    assert table.schema.field("state/dq/" + joints[0]).metadata[b"units"] == b"rad/s"


@pytest.mark.parametrize("args, message", [
    ((), "give one of --csv or --parquet"),
    (("--csv", "--parquet"), "give one of --csv or --parquet"),
    (("--csv", "-d", "state/qq"), "dataset 'state/qq' is missing"),
    (("--csv", "-o", "missing/x.csv"), "folder missing does not exist"),
])
def test_bad_input_is_one_line_and_writes_nothing(args, message, log, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    code, _, err = cli_in_process(monkeypatch, capsys, "export", log, *args)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err
    assert not list(tmp_path.iterdir())
