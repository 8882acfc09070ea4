"""The law door under faults (issue 28): a law cannot change the log, cannot outlast a signal, and its mistakes
reach the user as one line. Every case goes through the CLI entry point; runs are a few dozen steps."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.conftest import ROOT, cli_in_process

ARTICLE = ROOT / "configs" / "article.yaml"
INPUTS = ("q", "dq", "ddq", "qd", "dqd", "ddqd", "lower", "upper", "k_a", "dk_a", "ddk_a", "k_b", "dk_b", "ddk_b")
STEPS = 40


def write_case(folder: Path, law: str, name: str = "case", duration: float = STEPS * 1e-3, params: dict | None = None,
               **extra: object) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{name}_law.py").write_text(textwrap.dedent(law))
    body = {"extends": str(ARTICLE), "name": name, "duration": duration,
            "controller": {"kind": "plugin", "path": f"{name}_law.py", "params": params or {}}, **extra}
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(body, sort_keys=False))
    return path


# --- the log is what happened: writes into any input, either law form -------------------------------------------

_ARGS = ", ".join(INPUTS)
WRITER_PY = f"""
import numpy as np

def control(t, {_ARGS}, params):
    tau = 400.0 * (qd - q) + 40.0 * (dqd - dq)
    if int(round(t * 1000.0)) == int(params.step):
        arrays = ({_ARGS},)
        arrays[int(params.which)][int(params.joint)] = params.value
    return tau
"""
WRITER_NB = f"""
import numpy as np
from numba import njit

@njit
def control(t, {_ARGS}, params, tau):
    for i in range(q.shape[0]):
        tau[i] = 400.0 * (qd[i] - q[i]) + 40.0 * (dqd[i] - dq[i])
    if int(round(t * 1000.0)) == int(params.step):
        arrays = ({_ARGS},)
        arrays[int(params.which)][int(params.joint)] = params.value
"""
# sensor noise and a delay: the measured blocks are logged, so writes into q/dq/ddq would show there
NOISY = {"disturbances": [{"kind": "sensor_noise", "q_std": 1e-4, "dq_std": 1e-3}, {"kind": "delay", "periods": 2}]}


def _datasets(path: Path) -> dict[str, np.ndarray]:
    with h5py.File(path) as f:
        out: dict[str, np.ndarray] = {}
        f.visititems(lambda name, obj: out.__setitem__(name, obj[()]) if isinstance(obj, h5py.Dataset) else None)
        return out


@pytest.fixture(scope="module")
def clean_logs(tmp_path_factory):
    """The clean run of each law form (the law never writes): the reference every faulty run is held to."""
    import pytest as _pytest

    mp = _pytest.MonkeyPatch()
    base = tmp_path_factory.mktemp("clean")
    logs = {}
    for form, law in (("python", WRITER_PY), ("numba", WRITER_NB)):
        path = write_case(base / form, law, name=form, params={"step": -1, "which": 0, "joint": 0, "value": 0.0},
                          **NOISY)
        from tvblf_cli.cli import main

        mp.setattr(sys, "argv", ["tvblf", "run", str(path), "--out", str(base / form / "out"), "--quiet"])
        try:
            main()
        except SystemExit as exc:
            assert not exc.code, exc
        logs[form] = (path, _datasets(base / form / "out" / f"{form}.h5"))
    mp.undo()
    return logs


@pytest.mark.parametrize("form", ["python", "numba"])
@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(which=st.integers(0, len(INPUTS) - 1), joint=st.integers(0, 6), step=st.integers(0, STEPS - 1),
       value=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.just(-5.0)))
def test_a_law_writing_into_its_inputs_cannot_change_the_log(form, which, joint, step, value, clean_logs, tmp_path,
                                                              monkeypatch, capsys):
    clean_path, clean = clean_logs[form]
    params = {"step": step, "which": which, "joint": joint, "value": value}
    scenario = yaml.safe_load(clean_path.read_text())
    scenario["controller"]["params"] = params
    case = tmp_path / f"w{os.getpid()}_{which}_{joint}_{step}.yaml"
    case.write_text(yaml.safe_dump(scenario, sort_keys=False))
    (tmp_path / f"{form}_law.py").write_text((clean_path.parent / f"{form}_law.py").read_text())
    out = tmp_path / "out"
    code, _, err = cli_in_process(monkeypatch, capsys, "run", case, "--out", out, "--quiet")
    got = _datasets(out / f"{form}.h5")
    with h5py.File(out / f"{form}.h5") as f:
        status, reason = f.attrs["status"], f.attrs["status_reason"]
    if code == 0:  # the value written was the one already there: nothing changed, nothing to report
        assert status == "completed"
        rows = len(clean["time"])
    else:  # detected: the run stops at that update, naming the argument, and keeps every step before it
        assert code == 3, err
        assert status == "failed" and f"control wrote into its input '{INPUTS[which]}'" in reason, reason
        assert f"(step {step})" in reason and len(err.strip().splitlines()) == 1, err
        rows = step
    assert set(got) == set(clean)
    for name, values in clean.items():
        assert len(got[name]) == rows, name
        np.testing.assert_array_equal(got[name], values[:rows], err_msg=name)


def test_a_law_that_takes_env_is_told_which_row_it_wrote(tmp_path, monkeypatch, capsys):
    law = """
    def control(q, dq, qd, dqd, env):
        env[3, 1] = 0.0
        return 400.0 * (qd - q) + 40.0 * (dqd - dq)
    """
    code, _, err = cli_in_process(monkeypatch, capsys, "run", write_case(tmp_path, law), "--out", tmp_path / "out",
                                  "--quiet")
    assert code == 3 and "control wrote into its input 'env[3] (its row k_b)' (element 1" in err, err


# --- a stop is a stop ------------------------------------------------------------------------------------------

STUCK_PY = """
def control(q, dq, qd, dqd, t):
    if t > 0.02:
        while True:
            pass
    return 400.0 * (qd - q) + 40.0 * (dqd - dq)
"""
STUCK_SWALLOWING = """
def control(q, dq, qd, dqd, t):
    while t > 0.02:
        try:
            while True:
                pass
        except BaseException:  # swallows even the stop: only the emergency stop ends it
            pass
    return 400.0 * (qd - q) + 40.0 * (dqd - dq)
"""
SLEEPY = """
import time

def control(q, dq, qd, dqd):
    time.sleep(0.01)
    return 400.0 * (qd - q) + 40.0 * (dqd - dq)
"""
STUCK_NB = """
from numba import njit

@njit
def control(q, dq, qd, dqd, t, tau):
    x = 0.0
    while t > 0.02 and x >= 0.0:
        x += 1.0
        if x > 1e300:
            x = 0.0
    for i in range(q.shape[0]):
        tau[i] = 400.0 * (qd[i] - q[i]) + 40.0 * (dqd[i] - dq[i]) + x * 0.0
"""
START_TIMEOUT = 240.0  # a cold numba cache compiles the loop first
EXIT_TIMEOUT = 60.0    # the emergency stop's 2 s grace plus writing the log, under load


@pytest.mark.parametrize("law, signum, handler_stops", [
    (STUCK_PY, signal.SIGINT, True), (SLEEPY, signal.SIGTERM, True),
    (STUCK_SWALLOWING, signal.SIGINT, False), (STUCK_NB, signal.SIGTERM, False)],
    ids=["python-while-true", "python-sleeping", "python-swallowing", "numba-while"])
def test_a_signal_stops_a_stuck_law(tmp_path, law, signum, handler_stops):
    path = write_case(tmp_path, law, duration=3600.0, simulation={"log_every": 10})
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "tvblf_cli", "run", str(path), "--out", str(out), "--quiet"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    try:
        tmp = out / f".case.h5.tmp-{proc.pid}"
        deadline = time.monotonic() + START_TIMEOUT
        while not tmp.exists():
            assert proc.poll() is None, proc.stderr.read()
            assert time.monotonic() < deadline, "the run did not start"
            time.sleep(0.05)
        time.sleep(1.0)  # the law is stuck from t = 0.02 s on (or sleeping through every update)
        proc.send_signal(signum)
        _, err = proc.communicate(timeout=EXIT_TIMEOUT)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate(timeout=30)
    assert proc.returncode == 128 + signum, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and f"interrupted by {signum.name}" in lines[0], err
    assert ("did not return" not in lines[0]) == handler_stops, lines[0]
    assert sorted(p.name for p in out.iterdir()) == ["case.h5"]  # no temporary file left
    with h5py.File(out / "case.h5") as f:
        assert f.attrs["status"] == "interrupted"
        steps, rows = int(f.attrs["steps"]), len(f["time"])
        assert rows == -(-steps // 10)  # every row up to the last complete step
        if law is not SLEEPY:
            assert steps == 21  # the update at t = 0.021 s never returned
        assert np.isfinite(f["state/q"][()]).all()


def test_os_exit_inside_control_leaves_no_temporary_file_for_the_next_run(tmp_path, monkeypatch, capsys):
    law = """
    import os

    def control(q, dq, qd, dqd, t):
        if t > 0.01:
            os._exit(0)
        return 400.0 * (qd - q) + 40.0 * (dqd - dq)
    """
    path = write_case(tmp_path, law)
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-m", "tvblf_cli", "run", str(path), "--out", str(out), "--quiet"],
                          capture_output=True, text=True, timeout=240, cwd=tmp_path)
    assert done.returncode != 0
    assert "os._exit" in done.stderr and len(done.stderr.strip().splitlines()) == 1, done.stderr
    stale = out / ".case.h5.tmp-999999999"  # what a process that really died (SIGKILL) leaves behind
    stale.write_bytes(b"partial")
    (tmp_path / "case_law.py").write_text(textwrap.dedent(PD_LAW))
    code, _, err = cli_in_process(monkeypatch, capsys, "run", path, "--out", out, "--quiet")
    assert code == 0, err
    assert sorted(p.name for p in out.iterdir()) == ["case.h5"]


PD_LAW = """
def control(q, dq, qd, dqd):
    return 400.0 * (qd - q) + 40.0 * (dqd - dq)
"""
