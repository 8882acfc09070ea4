"""trajectory.kind: file -- CSV, NPZ and HDF5 readers, through the samples by default, smoothing, bad files."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from tvblf_cli.errors import ScenarioError
from tvblf_cli.tasks.recorded import FileSpec
from tvblf_cli.tasks.reference import sample


def _motion(K=41, n=2):
    t = np.linspace(0.0, 2.0, K)
    return t, np.column_stack([0.4 * np.sin((j + 1) * t) for j in range(n)])


def _csv(path, t, q, header=True):
    lines = (["time," + ",".join(f"q{j}" for j in range(q.shape[1]))] if header else [])
    lines += [",".join(repr(float(v)) for v in (t[k], *q[k])) for k in range(len(t))]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_csv_is_interpolated_through_every_sample_and_c2(tmp_path):
    t, q = _motion()
    spec = FileSpec(path=str(_csv(tmp_path / "m.csv", t, q)))
    Q, DQ, DDQ, _ = sample(spec, t, n=2)
    np.testing.assert_array_equal(Q, q)  # at a sample's time the reference is the sample
    # the spline of a smooth motion: derivatives close to the true ones away from the ends
    inner = slice(5, -5)
    np.testing.assert_allclose(DQ[inner], np.column_stack([0.4 * np.cos(t), 0.8 * np.cos(2 * t)])[inner], atol=1e-5)
    eps = 1e-8
    a, b = sample(spec, t[1:-1] - eps, n=2), sample(spec, t[1:-1] + eps, n=2)
    np.testing.assert_allclose(a[2], b[2], atol=1e-5)  # acceleration continuous across samples


def test_header_free_csv_npz_and_hdf5_give_the_same_reference(tmp_path):
    t, q = _motion()
    _csv(tmp_path / "a.csv", t + 5.0, q, header=False)  # times are shifted to start at 0
    np.savez(tmp_path / "a.npz", time=t, q=q)
    with h5py.File(tmp_path / "log.h5", "w") as f:
        f["time"] = t
        f["state/q"] = q
    ts = np.linspace(0, 2, 77)
    ref = sample(FileSpec(path=str(tmp_path / "a.csv")), ts, n=2)[0]
    for name in ("a.npz", "log.h5"):
        # the CSV's times went through + 5 and - 5: equal to rounding
        np.testing.assert_allclose(sample(FileSpec(path=str(tmp_path / name)), ts, n=2)[0], ref, rtol=0, atol=1e-12)


def test_velocity_columns_named_in_the_header_are_used(tmp_path):
    t, q = _motion(K=11, n=1)
    dq = np.full_like(q, 0.25)
    path = tmp_path / "v.csv"
    path.write_text("t,q1,dq1\n" + "\n".join(f"{t[k]},{q[k, 0]},{dq[k, 0]}" for k in range(len(t))) + "\n")
    assert np.allclose(sample(FileSpec(path=str(path)), t, n=1)[1], 0.25)


def test_smoothing_reports_its_residual(tmp_path):
    t, q = _motion(K=201)
    noisy = q + np.random.default_rng(0).normal(scale=0.01, size=q.shape)
    spec = FileSpec(path=str(_csv(tmp_path / "n.csv", t, noisy)), smoothing=0.01)
    attrs = spec.provenance(2)
    rms = np.array(attrs["trajectory_fit_residual_rms"])
    assert np.all((rms > 0.005) & (rms < 0.015))  # FITPACK aims at sum r^2 = K sigma^2
    Q = sample(spec, t, n=2)[0]
    np.testing.assert_allclose(np.sqrt(np.mean((Q - noisy) ** 2, axis=0)), rms, rtol=1e-9)
    assert np.sqrt(np.mean((Q - q) ** 2)) < 0.01  # nearer the clean motion than the noise is
    assert attrs["trajectory_file_size"] == (tmp_path / "n.csv").stat().st_size and attrs["trajectory_file_text"]


@pytest.mark.parametrize("text, words", [
    ("time,q1\n0,0\n", "too few rows (1)"),
    ("time,q1\n0,0\n1,nan\n", "line 3, column 2 is nan"),
    ("time,q1\n0,0\n1,0.1\n1,0.2\n", "times duplicated: row 2"),
    ("time,q1\n0,0\n2,0.1\n1,0.2\n", "times not sorted: row 2"),
    ("time,q1\n0,0\n1\n", "line 3 has 1 columns; the header has 2"),
    ("time\n0\n1\n", "missing columns"),
    ("time,q1\n0,abc\n", "'abc' is not a number"),
])
def test_bad_csv_names_the_file_and_item(tmp_path, text, words):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ScenarioError) as info:
        FileSpec(path=str(path)).loaded()
    assert words in str(info.value) and "bad.csv" in str(info.value)


def test_wrong_joint_count_missing_dataset_and_unknown_type(tmp_path):
    t, q = _motion(n=3)
    spec = FileSpec(path=str(_csv(tmp_path / "three.csv", t, q)))
    assert "3 joint columns after the time; the arm has 2 joints" in spec.misfit(2)[1]
    np.savez(tmp_path / "x.npz", t=t, positions=q)
    with pytest.raises(ScenarioError, match="no array 'q'"):
        FileSpec(path=str(tmp_path / "x.npz")).loaded()
    with h5py.File(tmp_path / "x.h5", "w") as f:
        f["time"] = t
    with pytest.raises(ScenarioError, match="no dataset 'state/q'"):
        FileSpec(path=str(tmp_path / "x.h5")).loaded()
    (tmp_path / "m.json").write_text("{}")
    with pytest.raises(ScenarioError, match="unknown file type"):
        FileSpec(path=str(tmp_path / "m.json")).loaded()
    with pytest.raises(ScenarioError, match="no such file"):
        FileSpec(path=str(tmp_path / "none.csv")).loaded()
