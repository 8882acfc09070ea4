"""Law files beside a scenario (docs/laws.md): what a user writes runs, every mistake is one line through the CLI,
and a law file is recorded in its log well enough to rerun it bit for bit."""

from __future__ import annotations

import textwrap
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml

from tests.conftest import EXAMPLES, ROOT, cli_in_process

ARTICLE = ROOT / "configs" / "article.yaml"

PD = """
import numpy as np

def control(q, dq, qd, dqd, params):
    return params.kp * (qd - q) + params.kd * (dqd - dq)
"""


def _write(tmp_path: Path, law: str, params: dict | None = None, name: str = "case", duration: float = 0.2,
           law_name: str = "law.py", **controller) -> Path:
    laws = tmp_path / "laws"
    laws.mkdir(parents=True, exist_ok=True)
    (laws / law_name).write_text(textwrap.dedent(law))
    body = {"extends": str(ARTICLE), "name": name, "duration": duration,
            "controller": {"kind": "plugin", "path": f"laws/{law_name}",
                           "params": params if params is not None else {"kp": 400.0, "kd": 40.0}, **controller}}
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(body, sort_keys=False))
    return path




def _run(monkeypatch, capsys, path: Path, out: Path, *extra: str) -> tuple[int, str]:
    code, _, err = cli_in_process(monkeypatch, capsys, "run", path, *extra, "--out", out, "--quiet")
    return code, err


# --- what the minimal form promises -------------------------------------------------------------------

def test_the_minimal_law_file_runs_from_any_folder(tmp_path, monkeypatch, capsys):
    path = _write(tmp_path, PD, params={"kp": 4000.0, "kd": 400.0}, duration=2.0)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)  # the law's path is relative to the scenario file, not to the working folder
    code, err = _run(monkeypatch, capsys, path, tmp_path / "out")
    assert code == 0, err
    with h5py.File(tmp_path / "out" / "case.h5") as f:
        q, qd = f["state/q"][()], f["reference/q"][()]
        # PD without gravity compensation holds the arm off by about G/Kp: at most ~65 N m / 4000 N m/rad = 0.016 rad
        # on this arm, plus a small lag; a law that did nothing would let the arm fall by radians within a second
        assert np.abs(q - qd)[1000:].max() < 0.05
        assert f["controller"].attrs["law_origin"] == "file"
        assert f["controller"].attrs["law_source"] == textwrap.dedent(PD)


def test_a_law_path_is_relative_to_the_file_that_names_it(tmp_path, monkeypatch, capsys):
    """A preset in another folder names its law file relative to itself; a scenario extending it still finds it."""
    preset_dir = tmp_path / "presets"
    preset = _write(preset_dir, PD, name="preset")
    scenario = tmp_path / "top.yaml"
    scenario.write_text(yaml.safe_dump({"extends": str(preset), "name": "top", "duration": 0.1}))
    code, err = _run(monkeypatch, capsys, scenario, tmp_path / "out")
    assert code == 0, err


def test_lists_arrive_as_float_arrays_and_numbers_as_floats(tmp_path, monkeypatch, capsys):
    law = """
    import numpy as np
    SEEN = []

    def control(q, dq, qd, dqd, params):
        SEEN.append((type(params.kp), params.kp.dtype, type(params.kd)))
        return params.kp * (qd - q) + params.kd * (dqd - dq)
    """
    path = _write(tmp_path, law, params={"kp": [400, 400, 400, 400, 400, 400, 400], "kd": 40})
    code, err = _run(monkeypatch, capsys, path, tmp_path / "out")
    assert code == 0, err
    import sys

    module = next(m for name, m in sys.modules.items() if name.startswith("tvblf_law_law_") and hasattr(m, "SEEN"))
    assert module.SEEN[0] == (np.ndarray, np.float64, float)


# --- mistakes found before the run: exit 2, one line naming the law file, nothing written ----------------------

BEFORE_RUN = {
    "syntax error": ("def control(q params):\n    return q\n", {}, "laws/law.py, line 1: syntax error"),
    "raises on import": ("import numpy as np\nx = 1 / 0\ndef control(q):\n    return q\n", {},
                         "laws/law.py, line 2: importing the law raised ZeroDivisionError"),
    "no control": ("def controller(q):\n    return q\n", {},
                   "no function named 'control' was found (it defines: controller)"),
    "unknown argument": ("def control(q, qdes):\n    return q\n", {},
                         "control has an argument 'qdes' that tvblf does not pass"),
    "typo in params": ("from tvblf_cli.laws.params import per_joint\nPARAMS = {'kp': per_joint(1.0)}\n"
                       "def control(q, params):\n    return -params.kp * q\n", {"kpp": 3.0},
                       "controller.params.kpp: unknown parameter; did you mean 'kp'?"),
    "missing param": ("PARAMS = {'kp': float}\ndef control(q, params):\n    return -params.kp * q\n", {},
                      "controller.params.kp: required parameter is missing"),
    "wrong length": ("from tvblf_cli.laws.params import per_joint\nPARAMS = {'kp': per_joint(1.0)}\n"
                     "def control(q, params):\n    return -params.kp * q\n", {"kp": [1.0, 2.0, 3.0]},
                     "controller.params.kp has 3 values; iiwa14 has 7 joints"),
    "numba cannot compile": ("import numba\n@numba.njit\ndef control(q):\n    d = {'a': object()}\n    return q\n",
                             {}, "numba cannot compile control"),
    "compiled returns a scalar": ("import numba\n@numba.njit\ndef control(q):\n    return 1.0\n", {},
                                  "control returns float64; it must return a 1-D float array"),
}


@pytest.mark.parametrize("case", sorted(BEFORE_RUN))
def test_mistakes_before_the_run_are_one_line_and_write_nothing(case, tmp_path, monkeypatch, capsys):
    law, params, expected = BEFORE_RUN[case]
    path = _write(tmp_path, law, params=params)
    code, err = _run(monkeypatch, capsys, path, tmp_path / "out")
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert expected in lines[0], lines[0]
    assert not list((tmp_path / "out").glob("*.h5")) if (tmp_path / "out").exists() else True


def test_a_missing_law_file_is_named(tmp_path, monkeypatch, capsys):
    path = _write(tmp_path, PD)
    (tmp_path / "laws" / "law.py").unlink()
    code, err = _run(monkeypatch, capsys, path, tmp_path / "out")
    assert code == 2 and "law.py: law file not found" in err and len(err.strip().splitlines()) == 1


# --- failures during the run: exit 3, the log up to that step kept with its status and reason ---------------------

RAISE_AT_STEP_150 = """
import numpy as np

def control(t, q, dq, qd, dqd, params):
    if t >= 0.15:
        raise RuntimeError("gain table exhausted")
    return params.kp * (qd - q) + params.kd * (dqd - dq)
"""


@pytest.mark.parametrize("compiled", [False, True, "model"], ids=["python", "compiled", "compiled-model-based"])
def test_an_exception_inside_the_law_keeps_the_log_and_names_the_line(compiled, tmp_path, monkeypatch, capsys):
    """A compiled law keeps no message; tvblf replays the failing step in Python (with the Python model for a
    model-based law) to report it."""
    law = RAISE_AT_STEP_150
    if compiled == "model":
        law = law.replace("def control(t, q, dq, qd, dqd, params):", "def control(t, q, dq, qd, dqd, params, model):")
        law = law.replace("import numpy as np", "import numpy as np\nfrom tvblf_cli.laws import kit")
        law = law.replace("    return params.kp", "    g = np.zeros(q.shape[0])\n    kit.gravity(model, q, g)\n"
                                                  "    return g + params.kp")
    if compiled:
        law = "import numba\n" + law.replace("def control", "@numba.njit\ndef control")
    path = _write(tmp_path, law)
    code, err = _run(monkeypatch, capsys, path, tmp_path / "out")
    assert code == 3, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    line = 1 + textwrap.dedent(law).splitlines().index("        raise RuntimeError(\"gain table exhausted\")")
    assert f"RuntimeError: gain table exhausted (line {line})" in err
    with h5py.File(tmp_path / "out" / "case.h5") as f:
        assert f.attrs["status"] == "failed"
        assert "t = 0.15 s (step 150)" in f.attrs["status_reason"]
        assert f["time"].shape == (150,)  # steps 0..149 ran and were logged; step 150 never applied a torque


def test_a_law_failing_after_an_event_keeps_exactly_the_rows_before_it(tmp_path, monkeypatch, capsys):
    """A payload picked up at 0.1 s ends a loop chunk in the middle of the writer's chunk, so the failing chunk
    starts at row 100 of it: the run must keep rows 0..149 (not count the rows of the earlier chunk twice)."""
    path = _write(tmp_path, RAISE_AT_STEP_150)
    body = yaml.safe_load(path.read_text())
    body["disturbances"] = [{"kind": "payload", "mass": 1.0, "com": [0.0, 0.0, 0.05], "inertia": [0.01] * 3,
                             "start": 0.1, "end": 0.18}]
    path.write_text(yaml.safe_dump(body, sort_keys=False))
    code, err = _run(monkeypatch, capsys, path, tmp_path / "out")
    assert code == 3 and "gain table exhausted" in err, err
    with h5py.File(tmp_path / "out" / "case.h5") as f:
        assert f.attrs["status"] == "failed" and "(step 150)" in f.attrs["status_reason"]
        np.testing.assert_allclose(f["time"][()], np.arange(150) * 1e-3, rtol=0, atol=1e-12)
        assert np.abs(f["disturbance/tau_ext"][100:]).max() > 0 == np.abs(f["disturbance/tau_ext"][:100]).max()


def test_a_wrong_number_of_torques_fails_the_run(tmp_path, monkeypatch, capsys):
    law = "import numpy as np\ndef control(q):\n    return np.zeros(3)\n"
    path = _write(tmp_path, law, params={})
    code, err = _run(monkeypatch, capsys, path, tmp_path / "out")
    assert code == 3 and "control returned shape (3,); it must return 7 torques" in err
    with h5py.File(tmp_path / "out" / "case.h5") as f:
        assert f.attrs["status"] == "failed" and f["time"].shape == (0,)


def test_a_non_finite_torque_is_a_divergence(tmp_path, monkeypatch, capsys):
    law = "import numpy as np\ndef control(t, q):\n    return q * np.inf if t > 0.05 else 0.0 * q\n"
    path = _write(tmp_path, law, params={})
    code, err = _run(monkeypatch, capsys, path, tmp_path / "out")
    assert code == 3 and "non-finite torque" in err
    with h5py.File(tmp_path / "out" / "case.h5") as f:
        assert f.attrs["status"] == "diverged"


# --- the nn law as a file gives the built-in nn --------------------------------------------------------------

@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "python"])
def test_adaptive_nn_law_file_gives_the_builtin_nn_trajectory(compiled, tmp_path, monkeypatch, capsys):
    """Same arithmetic, so the same trajectory: the compiled form bit for bit (same operations in the same order),
    the Python form to rounding (numpy's exp and min/max against numba's may differ in the last bit); 1e-9 rad is
    the issue's bound and far above rounding, far below any real difference of law."""
    out = tmp_path / "out"
    over = ["duration=2.0", f"controller.compiled={'true' if compiled else 'false'}"]
    assert _run(monkeypatch, capsys, EXAMPLES / "plugin_nn.yaml", out, *over)[0] == 0
    assert _run(monkeypatch, capsys, EXAMPLES / "nn.yaml", out, "duration=2.0")[0] == 0
    with h5py.File(out / "plugin_nn.h5") as a, h5py.File(out / "nn.h5") as b:
        for name in ("state/q", "state/dq", "control/tau", "estimate/n_hat", "controller/e2"):
            np.testing.assert_allclose(a[name][()], b[name][()], rtol=0, atol=1e-9 * max(1.0, np.abs(b[name][()]).max()),
                                       err_msg=name)
        if compiled:
            assert a["state/q"][()].tobytes() == b["state/q"][()].tobytes()


# --- provenance ---------------------------------------------------------------------------------------------------

def test_the_logs_resolved_scenario_reruns_the_law_file_bit_for_bit(tmp_path, monkeypatch, capsys):
    import hashlib

    path = _write(tmp_path, PD, duration=0.5)
    assert _run(monkeypatch, capsys, path, tmp_path / "a")[0] == 0
    with h5py.File(tmp_path / "a" / "case.h5") as f:
        resolved = f.attrs["scenario_yaml"]
        attrs = dict(f["controller"].attrs)
        first = {k: f[k][()].tobytes() for k in ("state/q", "control/tau")}
    assert attrs["law_sha256"] == hashlib.sha256(textwrap.dedent(PD).encode()).hexdigest()
    again = tmp_path / "elsewhere" / "resolved.yaml"
    again.parent.mkdir()
    again.write_text(resolved)  # in another folder: the resolved scenario names the law by its absolute path
    assert _run(monkeypatch, capsys, again, tmp_path / "b")[0] == 0
    with h5py.File(tmp_path / "b" / "case.h5") as f:
        assert {k: f[k][()].tobytes() for k in ("state/q", "control/tau")} == first


def test_validate_shows_the_law_parameters_with_their_defaults(tmp_path, monkeypatch, capsys):
    law = "from tvblf_cli.laws.params import per_joint\nPARAMS = {'kp': per_joint(100.0), 'kd': 7.5}\n" \
          "def control(q, params):\n    return -params.kp * q\n"
    path = _write(tmp_path, law, params={"kp": 3.0})
    code, out, err = cli_in_process(monkeypatch, capsys, "validate", path)
    assert code == 0, err
    resolved = yaml.safe_load(out[out.index("name:"):]) if "name:" in out else yaml.safe_load(out)
    assert resolved["controller"]["params"] == {"kp": 3.0, "kd": 7.5}


# --- installed laws: the tvblf.controllers entry point ---------------------------------------------------------

def test_an_installed_entry_point_law_is_a_kind(tmp_path):
    """A package registering a law under tvblf.controllers (here a dist-info folder on the path, as pip leaves it)
    makes `kind: my_pd` a controller kind with flat keys, validated by the law's pydantic PARAMS."""
    import os
    import subprocess
    import sys

    site = tmp_path / "site"
    (site / "my_laws").mkdir(parents=True)
    (site / "my_laws" / "__init__.py").write_text("")
    (site / "my_laws" / "gain.py").write_text(textwrap.dedent('''
        """Proportional-derivative law from an installed package."""
        from pydantic import BaseModel, ConfigDict

        class PARAMS(BaseModel):
            model_config = ConfigDict(extra="forbid")
            kp: float = 4000.0
            kd: float = 400.0

        def control(q, dq, qd, dqd, params):
            return params.kp * (qd - q) + params.kd * (dqd - dq)
        '''))
    info = site / "my_laws-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: my-laws\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[tvblf.controllers]\nmy_pd = my_laws.gain\n")
    scenario = tmp_path / "ep.yaml"
    scenario.write_text(yaml.safe_dump({"extends": str(ARTICLE), "name": "ep", "duration": 0.2,
                                        "controller": {"kind": "my_pd", "kp": 3000.0}}))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), os.environ.get("PYTHONPATH", "")])}

    def cli(*args):
        return subprocess.run([sys.executable, "-m", "tvblf_cli", *map(str, args)], capture_output=True, text=True,
                              env=env, cwd=tmp_path, timeout=240)

    res = cli("run", scenario, "--out", tmp_path / "out", "--quiet")
    assert res.returncode == 0, res.stderr
    with h5py.File(tmp_path / "out" / "ep.h5") as f:
        assert f["controller"].attrs["law_origin"] == "entry_point"
        assert f.attrs["controller"] == "my_pd"
    bad = cli("validate", scenario, "controller.kpp=1.0")
    assert bad.returncode == 2 and "kpp" in bad.stderr and "Traceback" not in bad.stderr
    assert '"my_pd"' in cli("schema").stdout


def test_measurement_disturbances_apply_to_what_the_law_receives(tmp_path, monkeypatch, capsys):
    """With sensor noise the law sees the noisy q: the q it logs is the log's measured/q, not state/q."""
    law = """
    SIGNALS = {"q_seen": "rad"}

    def control(q, dq, qd, dqd, params, signals):
        signals.q_seen[:] = q
        return params.kp * (qd - q) + params.kd * (dqd - dq)
    """
    path = _write(tmp_path, law, params={"kp": 4000.0, "kd": 400.0})
    body = yaml.safe_load(path.read_text())
    body["disturbances"] = [{"kind": "sensor_noise", "q_std": 1e-3, "dq_std": 1e-2, "seed": 4}]
    path.write_text(yaml.safe_dump(body))
    code, err = _run(monkeypatch, capsys, path, tmp_path / "out")
    assert code == 0, err
    with h5py.File(tmp_path / "out" / "case.h5") as f:
        seen, measured, true = f["controller/q_seen"][()], f["measured/q"][()], f["state/q"][()]
    assert seen.tobytes() == measured.tobytes()
    assert (seen - true).std() == pytest.approx(1e-3, rel=0.1)  # the noise is really there (1e-3 rad std)
