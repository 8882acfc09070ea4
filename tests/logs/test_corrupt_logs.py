"""Logs damaged in every way a file can be while still opening as HDF5: each is refused by the commands that read
logs with one line naming the file, the dataset and what is allowed, exit 2, no traceback and nothing written.

Each damaged file is a copy of a real run's log with one change made with h5py, the way a user's script, a copy
cut short or another program's writer could leave it.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import PAPER, cli_in_process

UNITS = {
    # docs/log-format.md, "Datasets" (typed from the documentation, not read from the code)
    "time": "s", "state/q": "rad", "state/dq": "rad/s", "state/ddq": "rad/s^2", "reference/q": "rad",
    "reference/dq": "rad/s", "reference/ddq": "rad/s^2", "envelope/lower": "rad", "envelope/upper": "rad",
    "control/tau": "N m", "control/tau_cmd": "N m", "estimate/n_hat": "N m", "estimate/n_true": "N m",
    "disturbance/tau_ext": "N m",
}


@pytest.fixture(scope="module")
def good(tmp_path_factory) -> Path:
    from tvblf_cli.scenario import load_scenario
    from tvblf_cli.sim.driver import run

    out = tmp_path_factory.mktemp("good")
    return run(load_scenario(PAPER / "fig1_tracking.yaml", ["duration=0.5"]), out).path


def _replace(f, name: str, data, units: str | None = "keep") -> None:
    old = f[name]
    keep = old.attrs.get("units")
    del f[name]
    ds = f.create_dataset(name, data=data)
    if units == "keep":
        if keep is not None:
            ds.attrs["units"] = keep
    elif units is not None:
        ds.attrs["units"] = units


CASES = {
    # name: (edit, the one line must contain)
    "q_cut_to_400_rows": (lambda f: _replace(f, "state/q", f["state/q"][:400]),
                          "dataset 'state/q' has 400 rows but 'time' has 500"),
    "time_cut_to_400_rows": (lambda f: _replace(f, "time", f["time"][:400]), "has 500 rows but 'time' has 400"),
    "aux_signal_longer": (lambda f: _replace(f, "controller/alpha", np.vstack([f["controller/alpha"][()]] * 2)),
                          "dataset 'controller/alpha' has 1000 rows but 'time' has 500"),
    "q_as_integers": (lambda f: _replace(f, "state/q", np.round(f["state/q"][()]).astype(np.int64)),
                      "dataset 'state/q' has shape"),
    "tau_as_text": (lambda f: _replace(f, "control/tau", np.full(f["control/tau"].shape, b"1.0")),
                    "dataset 'control/tau' has shape"),
    "q_complex": (lambda f: _replace(f, "state/q", f["state/q"][()] + 0j), "dataset 'state/q' has shape"),
    "time_2d": (lambda f: _replace(f, "time", f["time"][()][:, None]),
                "dataset 'time' has shape (500, 1) and type float64; expected (T,) floats"),
    "q_1d": (lambda f: _replace(f, "state/q", f["state/q"][:, 0]),
             "dataset 'state/q' has shape (500,) and type float64; expected (T, joints) floats"),
    "q_six_joints": (lambda f: _replace(f, "state/q", f["state/q"][:, :6]),
                     "dataset 'state/q' has 6 columns but 'state/dq' has 7; every dataset has one per joint"),
    "q_units_missing": (lambda f: _replace(f, "state/q", f["state/q"][()], units=None),
                        "dataset 'state/q' has no 'units' attribute; expected 'rad'"),
    "q_units_degrees": (lambda f: _replace(f, "state/q", np.degrees(f["state/q"][()]), units="deg"),
                        "dataset 'state/q' has units 'deg'; expected 'rad'"),
    "tau_units_wrong": (lambda f: f["control/tau"].attrs.__setitem__("units", "N"),
                        "dataset 'control/tau' has units 'N'; expected 'N m'"),
    "time_units_ms": (lambda f: f["time"].attrs.__setitem__("units", "ms"),
                      "dataset 'time' has units 'ms'; expected 's'"),
    # the root attributes a log must carry (docs/log-format.md; schema_version's absence means "not a tvblf log")
    "no_scenario_name": (lambda f: f.attrs.__delitem__("scenario_name"), "attribute 'scenario_name' is missing"),
    "no_scenario_yaml": (lambda f: f.attrs.__delitem__("scenario_yaml"),  # with schema_version, what marks a log
                         "HDF5 file but not a tvblf run log (no schema_version/scenario_yaml attributes)"),
    "no_status": (lambda f: f.attrs.__delitem__("status"), "attribute 'status' is missing"),
    "no_controller": (lambda f: f.attrs.__delitem__("controller"), "attribute 'controller' is missing"),
}


@pytest.fixture
def damaged(good, tmp_path):
    import h5py

    def make(case: str) -> Path:
        path = tmp_path / f"{case}.h5"
        shutil.copy(good, path)
        with h5py.File(path, "a") as f:
            CASES[case][0](f)
        return path

    return make




def test_the_written_log_has_the_documented_units(good):
    from tvblf_cli.logs import read_log

    log = read_log(good)
    for name, units in UNITS.items():
        assert log.dataset_attrs[name].get("units") == units, name


@pytest.mark.parametrize("case", sorted(CASES))
def test_read_log_refuses_with_one_line(case, damaged):
    from tvblf_cli.errors import LogFormatError
    from tvblf_cli.logs import read_log

    path = damaged(case)
    with pytest.raises(LogFormatError) as info:
        read_log(path)
    text = str(info.value)
    assert "\n" not in text and text.startswith(f"{path}: ") and CASES[case][1] in text, text


@pytest.mark.parametrize("case", sorted(CASES))
def test_compare_exits_2_with_one_line_and_writes_nothing(case, damaged, good, tmp_path, monkeypatch, capsys):
    path = damaged(case)
    out = tmp_path / "out"
    out.mkdir()
    code, stdout, err = cli_in_process(monkeypatch, capsys, "compare", good, path, "--after", "0", "--json", out / "c.json")
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1, err
    assert lines[0].startswith(f"tvblf: error: {path}: ") and CASES[case][1] in lines[0], err
    assert "Traceback" not in err and list(out.iterdir()) == []


@pytest.mark.parametrize("case", ["q_cut_to_400_rows", "q_units_degrees", "q_six_joints"])
def test_plot_exits_2_with_one_line(case, damaged, tmp_path, monkeypatch, capsys):
    path = damaged(case)
    out = tmp_path / "out"
    out.mkdir()
    code, _, err = cli_in_process(monkeypatch, capsys, "plot", path, "--out", out, "--figure", "position_error")
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and CASES[case][1] in lines[0], err
    assert list(out.iterdir()) == []


def test_a_cut_log_is_refused_by_a_real_process(damaged, good, run_cli, tmp_path):
    """The issue's case: state/q cut to 400 rows used to end in an IndexError traceback with exit 1."""
    path = damaged("q_cut_to_400_rows")
    res = run_cli("compare", good, path, "--after", "0")
    assert res.returncode == 2, res.stderr
    assert len(res.stderr.strip().splitlines()) == 1 and "Traceback" not in res.stderr
    assert "dataset 'state/q' has 400 rows but 'time' has 500" in res.stderr


# ----------------------------------------------------------------------------------------------------------------
# What the reader says about a log that is not damaged but did not complete, and a few rarer damages


def _copy(good: Path, tmp_path: Path, name: str, edit) -> Path:
    import h5py

    path = tmp_path / name
    shutil.copy(good, path)
    with h5py.File(path, "a") as f:
        edit(f)
    return path


def test_an_unfinished_log_is_read_with_one_warning_once(good, tmp_path, capsys):
    from tvblf_cli.logs import read_log

    def interrupted(f):
        f.attrs["status"] = "interrupted"
        f.attrs["status_reason"] = "SIGINT at t = 0.5 s"

    path = _copy(good, tmp_path, "int.h5", interrupted)
    capsys.readouterr()
    read_log(path, warn=False)
    assert capsys.readouterr().err == ""
    log = read_log(path)
    assert log.status == "interrupted"
    assert capsys.readouterr().err == (f"tvblf: warning: {path}: the run ended 'interrupted' (SIGINT at t = 0.5 s); "
                                       "its data stop there (t = 0.499 s)\n")
    read_log(path)  # once per file and process
    assert capsys.readouterr().err == ""
    read_log(good)  # a completed log says nothing
    assert capsys.readouterr().err == ""


def test_an_unfinished_log_without_rows_says_so(good, tmp_path, capsys):
    from tvblf_cli.logs import read_log

    def empty(f):
        f.attrs["status"] = "diverged"
        f.attrs["status_reason"] = "the controller commanded a non-finite torque at t = 0 s (step 0)"
        names = []
        f.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
        for n in names:
            _replace(f, n, f[n][:0])

    import h5py

    path = _copy(good, tmp_path, "empty.h5", empty)
    capsys.readouterr()
    assert len(read_log(path).time) == 0
    assert capsys.readouterr().err.endswith("its data stop there (no rows)\n")


def test_hdf5_with_only_one_of_the_identifying_attributes_is_not_a_log(tmp_path):
    import h5py

    from tvblf_cli.errors import LogFormatError
    from tvblf_cli.logs import read_log

    for attr in ("schema_version", "scenario_yaml"):
        path = tmp_path / f"{attr}.h5"
        with h5py.File(path, "w") as f:
            f.attrs[attr] = 1 if attr == "schema_version" else "name: x"
            f["time"] = np.arange(3.0)
        with pytest.raises(LogFormatError, match="HDF5 file but not a tvblf run log"):
            read_log(path)


def test_a_dataset_whose_data_cannot_be_read_is_one_line(good, tmp_path):
    """The file's metadata are intact but a dataset's data live in an external file that is gone."""
    from tvblf_cli.errors import LogFormatError
    from tvblf_cli.logs import read_log

    def external(f):
        shape = f["controller/alpha"].shape
        del f["controller/alpha"]
        f.create_dataset("controller/alpha", shape=shape, dtype="f8",
                         external=[(str(tmp_path / "gone.bin"), 0, int(np.prod(shape)) * 8)])

    path = _copy(good, tmp_path, "ext.h5", external)
    with pytest.raises(LogFormatError) as info:
        read_log(path)
    assert str(info.value).startswith(f"{path}: dataset 'controller/alpha' is unreadable (truncated?)")


def test_measured_state_units_are_checked_too(tmp_path):
    """The optional measured/* datasets (measurement disturbances) have fixed units as well; they come after the
    controller's own signals, whose units the reader does not fix."""
    from tvblf_cli.errors import LogFormatError
    from tvblf_cli.logs import read_log
    from tvblf_cli.scenario import load_scenario
    from tvblf_cli.sim.driver import run

    log = run(load_scenario(PAPER / "fig1_tracking.yaml", ["duration=0.1", "name=meas",
                                                           "disturbances=[{kind: acceleration, source: exact}]"]),
              tmp_path).path
    assert read_log(log).dataset_attrs["measured/q"]["units"] == "rad"
    bad = _copy(log, tmp_path, "bad_meas.h5", lambda f: f["measured/dq"].attrs.__setitem__("units", "deg/s"))
    with pytest.raises(LogFormatError, match="dataset 'measured/dq' has units 'deg/s'; expected 'rad/s'"):
        read_log(bad)


def test_a_log_says_its_name_and_controller(good):
    from tvblf_cli.logs import read_log

    log = read_log(good)
    assert (log.name, log.controller, log.status) == ("fig1_tracking", "tvblf_nn", "completed")


def test_writer_edges(tmp_path):
    """A log with no rows has datasets of length 0 (a run that diverged at its first step); rows counts what was
    appended; attributes go where they are asked to; aborting twice (or after the file is gone) is harmless."""
    import h5py

    from tvblf_cli.logs import LogWriter

    w = LogWriter(tmp_path / "empty.h5", [("time", 0, "s"), ("a/b", 3, "m")], chunk_rows=4)
    assert w.rows == 0
    w.file.require_group("g")
    w.set_attrs({"x": 1}, where="g")
    w.set_attrs({"y": 2})
    path = w.finish()
    with h5py.File(path, "r") as f:
        assert f["time"].shape == (0,) and f["a/b"].shape == (0, 3)
        assert dict(f["g"].attrs) == {"x": 1} and f.attrs["y"] == 2 and "x" not in f.attrs
    w = LogWriter(tmp_path / "rows.h5", [("time", 0, "s"), ("a/b", 2, "m")], chunk_rows=4)
    w.append(np.zeros((6, 3)))
    assert w.rows == 6
    w.abort()
    w.abort()
    assert not list(tmp_path.glob(".rows.h5.tmp*"))
