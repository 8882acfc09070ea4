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
    for form, law in (("python", WRITER_PY),):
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


@pytest.mark.parametrize("form", ["python"])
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


WRITE_NB = """
from numba import njit

@njit
def control(t, {args}, tau):
    for i in range(q.shape[0]):
        tau[i] = 400.0 * (qd[i] - q[i]) + 40.0 * (dqd[i] - dq[i])
    {write}
"""


WRITES = ("{name}[0] = 1.0", "{name}[:] = -5.0", "{name} += 1.0", "{name}.fill(0.0)")


@pytest.mark.parametrize("name, write", [(nm, WRITES[i % len(WRITES)]) for i, nm in enumerate(INPUTS)],
                         ids=list(INPUTS))
def test_a_compiled_law_cannot_write_into_its_inputs(name, write, tmp_path, monkeypatch, capsys):
    """A compiled law gets its inputs as read-only arrays (no copy per step): a write into one is refused when
    numba compiles the law, one line naming the argument and the line, exit 2, nothing written."""
    stmt = write.format(name=name)
    if name in ("k_a", "dk_a", "ddk_a", "k_b", "dk_b", "ddk_b") and stmt.startswith(name + " +="):
        stmt = f"{name}[0] += 1.0"  # an env row is a view of env: rebinding it would not be a write
    law = WRITE_NB.format(args=", ".join(INPUTS), write=stmt)
    out = tmp_path / "out"
    code, _, err = cli_in_process(monkeypatch, capsys, "run", write_case(tmp_path, law), "--out", out, "--quiet")
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1, err
    assert f"control writes into its input '{name}' (line 8: {stmt})" in lines[0], lines[0]
    assert "a compiled law's inputs are read-only" in lines[0], lines[0]
    assert not out.exists() or list(out.iterdir()) == []


def test_a_compiled_law_writing_through_another_name_is_refused_too(tmp_path, monkeypatch, capsys):
    """The write goes through a tuple of the inputs (the source shows no input by name): numba still refuses it."""
    law = WRITER_NB
    code, _, err = cli_in_process(monkeypatch, capsys, "run", write_case(tmp_path, law, params={
        "step": 3, "which": 3, "joint": 0, "value": -5.0}), "--out", tmp_path / "out", "--quiet")
    assert code == 2 and "control writes into one of its inputs (numba: " in err, err
    assert "a compiled law's inputs are read-only" in err and len(err.strip().splitlines()) == 1, err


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
START_TIMEOUT = 240.0  # a cold numba cache compiles the law first
EXIT_TIMEOUT = 120.0   # the emergency stop's 2 s grace plus writing the log, under load


@pytest.fixture(scope="module")
def warm_loop(tmp_path_factory):
    """One short run in a child process first, so that the compiled loop is in numba's on-disk cache: the signal
    must find the law stuck, not the loop still compiling (minutes on a loaded 2-core machine)."""
    folder = tmp_path_factory.mktemp("warm")
    path = write_case(folder, PD_LAW, duration=0.005)
    subprocess.run([sys.executable, "-m", "tvblf_cli", "run", str(path), "--out", str(folder / "out"), "--quiet"],
                   capture_output=True, timeout=900, cwd=folder, check=True)


@pytest.mark.parametrize("law, signum, handler_stops", [
    (STUCK_PY, signal.SIGINT, True), (SLEEPY, signal.SIGTERM, True),
    (STUCK_SWALLOWING, signal.SIGINT, False), (STUCK_NB, signal.SIGTERM, False)],
    ids=["python-while-true", "python-sleeping", "python-swallowing", "numba-while"])
def test_a_signal_stops_a_stuck_law(tmp_path, law, signum, handler_stops, warm_loop):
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


# --- every hook mistake is one line naming the file and the hook, exit 2, before the run -------------------------

_CONTROL = "\ndef control(q, dq, qd, dqd):\n    return 400.0 * (qd - q) + 40.0 * (dqd - dq)\n"
HOOK_MISTAKES = {
    "PARAMS a number": ("PARAMS = 5", "PARAMS must be a dict of defaults or types"),
    "PARAMS a list": ("PARAMS = ['kp', 'kd']", "PARAMS must be a dict of defaults or types"),
    "PARAMS an object": ("PARAMS = {'kp': object()}", "PARAMS['kp']: expected a default"),
    "SIGNALS a number": ("SIGNALS = 5", "SIGNALS must map signal names to units"),
    "SIGNALS a bad name": ("SIGNALS = {'e 2': 'rad'}", "SIGNALS: 'e 2' is not a valid signal name"),
    "SIGNALS units not text": ("SIGNALS = {'e2': 5}", "SIGNALS: the units of 'e2' must be a string"),
    "init a string": ("def init(n):\n    return 'zeros'", "init() must return a dict of state arrays, got str"),
    "init ragged": ("def init(n):\n    return {'w': [[1.0, 2.0], [3.0]]}", "init() returned 'w' = list"),
    "init text entry": ("def init(n):\n    return {'w': 'abc'}", "init() returned 'w' = str 'abc'"),
    "init bad key": ("def init(n):\n    return {'1w': [0.0]}", "init() returned the key '1w'"),
    "init not a function": ("init = {'w': [0.0]}", "init must be a function"),
    "prepare a list": ("def prepare(params):\n    return [1, 2]", "prepare() must return a dict of parameter values"),
    "prepare ragged": ("def prepare(params):\n    return {'g': [[1.0], [2.0, 3.0]]}", "prepare() returned 'g' = list"),
    "prepare complex": ("def prepare(params):\n    return {'g': 1j}", "prepare() returned a complex value for 'g'"),
    "describe a number": ("def describe(params):\n    return 5", "describe() must return a dict of log attributes"),
    "describe an object": ("def describe(params):\n    return {'when': object()}",
                           "describe() returned 'when' = an object"),
    "describe a dict entry": ("def describe(params):\n    return {'gains': {'kp': 1}}",
                              "describe() returned 'gains' = dict"),
    "sys.exit at import": ("import sys\nsys.exit(3)", "line 2: importing the law called sys.exit(3)"),
    "os._exit at import": ("import os\nos._exit(0)", "line 2: importing the law called os._exit(0)"),
    "sys.exit in init": ("import sys\ndef init(n):\n    sys.exit(4)", "init() called sys.exit(4)"),
    "os._exit in prepare": ("import os\ndef prepare(params):\n    os._exit(1)", "prepare() called os._exit(1)"),
    "raise in describe": ("def describe(params):\n    raise KeyError('x')", "describe() raised KeyError: 'x'"),
}


# validate and run check a law the same way (scenario loading, then the door): run is checked on a few cases only
CASES = [(case, "validate") for case in sorted(HOOK_MISTAKES)] + [
    (case, "run") for case in ("PARAMS a number", "init ragged", "describe an object", "os._exit at import")]


@pytest.mark.parametrize("case, command", CASES)
def test_a_hook_mistake_is_one_line_before_the_run(case, command, tmp_path, monkeypatch, capsys):
    hook, expected = HOOK_MISTAKES[case]
    path = write_case(tmp_path, hook + "\n" + _CONTROL)
    out = tmp_path / "out"
    args = ["run", path, "--out", out, "--quiet"] if command == "run" else ["validate", path]
    code, _, err = cli_in_process(monkeypatch, capsys, *args)
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and "Traceback" not in err, err
    assert "case_law.py" in lines[0] and expected in lines[0], lines[0]
    assert not out.exists() or not list(out.iterdir())


def test_keyboard_interrupt_while_the_law_imports_is_a_line_and_130(tmp_path, monkeypatch, capsys):
    path = write_case(tmp_path, "raise KeyboardInterrupt\n" + _CONTROL)
    code, _, err = cli_in_process(monkeypatch, capsys, "run", path, "--out", tmp_path / "out", "--quiet")
    assert code == 130 and "case_law.py: interrupted (SIGINT) while importing the law; nothing was written" in err, err
    assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("command", ["run", "validate"])
def test_keyboard_interrupt_while_the_scenario_loads_is_a_line_and_130(command, tmp_path, monkeypatch, capsys):
    import tvblf_cli.scenario as scenario_room

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(scenario_room, "load_scenario", interrupted)
    path = write_case(tmp_path, _CONTROL)
    args = ["run", path, "--out", tmp_path / "out"] if command == "run" else ["validate", path]
    code, _, err = cli_in_process(monkeypatch, capsys, *args)
    assert code == 130 and "interrupted while the scenario was loaded; nothing was written" in err, err
    assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("returned, expected", [
    ("np.full(7, 1.0 + 2.0j)", "control returned complex values"),
    ("np.ones(7, dtype=bool)", "control returned boolean values"),
    ("['a'] * 7", "control returned <U1 values"),
], ids=["complex", "boolean", "text"])
def test_torques_that_are_not_real_numbers_are_refused(returned, expected, tmp_path, monkeypatch, capsys):
    law = f"import numpy as np\ndef control(q):\n    return {returned}\n"
    code, _, err = cli_in_process(monkeypatch, capsys, "run", write_case(tmp_path, law), "--out", tmp_path / "out",
                                  "--quiet")
    assert code == 3 and expected in err and "(step 0)" in err, err


def test_sys_exit_inside_control_is_a_failure_with_its_log(tmp_path, monkeypatch, capsys):
    law = "import sys\ndef control(q, dq, qd, dqd, t):\n    if t > 0.01:\n        sys.exit(0)\n" \
          "    return 400.0 * (qd - q) + 40.0 * (dqd - dq)\n"
    code, _, err = cli_in_process(monkeypatch, capsys, "run", write_case(tmp_path, law), "--out", tmp_path / "out",
                                  "--quiet")
    assert code == 3 and "control called sys.exit(0) (line 4)" in err and "(step 11)" in err, err
    with h5py.File(tmp_path / "out" / "case.h5") as f:
        assert f.attrs["status"] == "failed" and len(f["time"]) == 11


# --- claims are checked before anything runs ---------------------------------------------------------------------

BAD_CLAIMS = {
    "unknown metric": ({"kind": "threshold", "run": "a", "metric": "rms_e9", "op": "<", "value": 1.0},
                       "claim C1: unknown metric 'rms_e9'; did you mean 'rms_e1'?"),
    "joint out of range": ({"kind": "threshold", "run": "a", "metric": "rms_e1", "joints": [9], "op": "<",
                            "value": 1.0}, "claim C1: joints: joint 9 does not exist: run 'a' has 7 joints"),
    "window past the end": ({"kind": "threshold", "run": "a", "metric": "rms_e1", "window": {"start": 5.0},
                             "op": "<", "value": 1.0},
                            "claim C1: window: starts at t = 5 s, at or after the end of run 'a' (duration 0.04 s)"),
    "per metric unknown": ({"kind": "threshold", "run": "a", "metric": "rms_e1", "per": "rms_x", "op": "<",
                            "value": 1.0}, "claim C1: unknown metric 'rms_x'"),
}


@pytest.mark.parametrize("case", sorted(BAD_CLAIMS))
def test_a_bad_claim_is_refused_before_any_run(case, tmp_path, monkeypatch, capsys):
    criterion, expected = BAD_CLAIMS[case]
    scenario = write_case(tmp_path, PD_LAW)
    claims = tmp_path / "claims.yaml"
    claims.write_text(yaml.safe_dump({"runs": {"a": {"scenario": scenario.name}},
                                      "claims": [{"id": "C1", "statement": "s", "expected": "reproduced",
                                                  "criteria": [criterion]}]}, sort_keys=False))
    out = tmp_path / "rep"
    (out / "runs").mkdir(parents=True)
    earlier = out / "runs" / "a.h5"
    earlier.write_bytes(b"the earlier log")
    code, _, err = cli_in_process(monkeypatch, capsys, "reproduce", "--claims", claims, "--out", out, "--no-figures")
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1, err
    assert f"{claims}: {expected}" in lines[0], lines[0]
    assert earlier.read_bytes() == b"the earlier log"
    assert sorted(p.name for p in (out / "runs").iterdir()) == ["a.h5"]


# --- exit codes mean one thing each ------------------------------------------------------------------------------

def test_a_bug_is_a_traceback_and_exit_70_not_1(tmp_path, monkeypatch, capsys):
    """Exit 1 is a command's own negative finding (sweep, reproduce, model); a bug has a code of its own."""
    import tvblf_cli.scenario as scenario_room

    def broken(*args, **kwargs):
        raise RuntimeError("a bug")

    monkeypatch.setattr(scenario_room, "load_scenario", broken)
    code, _, err = cli_in_process(monkeypatch, capsys, "validate", write_case(tmp_path, PD_LAW))
    assert code == 70, err
    assert "Traceback" in err and err.strip().splitlines()[-1].startswith("tvblf: error: internal error (RuntimeError)")


# --- runs are independent: a law file's module state is fresh for every run ----------------------------------------

def test_module_state_is_fresh_for_every_run_in_one_process(tmp_path, monkeypatch, capsys):
    """A warm process (a sweep's worker) runs the same law file again: its module-level counter starts at 0 each
    time, so the second run is the first one's twin (it failed at "module global counter at 41" before)."""
    law = """
    CALLS = [0]

    def control(q, dq, qd, dqd):
        CALLS[0] += 1
        if CALLS[0] > 41:
            raise RuntimeError(f"module global counter at {CALLS[0]}")
        return 400.0 * (qd - q) + 40.0 * (dqd - dq)
    """
    path = write_case(tmp_path, law)  # 40 steps: 41 control updates at most
    logs = []
    for i in range(3):
        out = tmp_path / f"out{i}"
        code, _, err = cli_in_process(monkeypatch, capsys, "run", path, "--out", out, "--quiet")
        assert code == 0, err
        logs.append(_datasets(out / "case.h5"))
    for name, values in logs[0].items():
        for other in logs[1:]:
            np.testing.assert_array_equal(other[name], values, err_msg=name)


def test_compare_counts_nan_positions_as_violations(tmp_path, monkeypatch, capsys):
    """A log whose positions turn NaN (written by hand: the loop stops before logging one) is not scored as
    never leaving the envelope."""
    path = write_case(tmp_path, PD_LAW)
    out = tmp_path / "out"
    assert cli_in_process(monkeypatch, capsys, "run", path, "--out", out, "--quiet")[0] == 0
    log = out / "case.h5"
    with h5py.File(log, "r+") as f:
        q = f["state/q"][()]
        q[10:15, 2] = np.nan
        f["state/q"][...] = q
    from tvblf_cli.analysis import metrics
    from tvblf_cli.logs import read_log

    values = metrics.all_metrics(read_log(log, warn=False), after=0.0)
    assert values["violations"][2] == 1 and values["violation_time"][2] == pytest.approx(5e-3)
    assert values["violations"][0] == 0 and np.isnan(values["min_margin"][2])
