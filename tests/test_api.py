"""The Python API (docs/python-api.md): load with overrides, run (with a law defined in Python), read logs."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tvblf_cli import api
from tvblf_cli.errors import ScenarioError
from tests.conftest import PAPER, ROOT


def test_load_applies_string_and_mapping_overrides():
    sc = api.load(PAPER / "fig1_tracking.yaml", "duration=0.5", {"controller.k2": 20.0, "seed": 3})
    assert sc.scenario.duration == 0.5 and sc.scenario.controller.k2 == 20.0 and sc.scenario.seed == 3
    with pytest.raises(ScenarioError, match="did you mean"):
        api.load(PAPER / "fig1_tracking.yaml", {"controller.k22": 20.0})


def test_run_returns_the_log_as_arrays(tmp_path):
    log = api.run(api.load(PAPER / "fig1_tracking.yaml", "duration=0.3"), out=tmp_path)
    assert log.status == "completed" and log.time.shape == (300,)
    assert log["state/q"].shape == (300, 7) and log["state/q"].dtype == np.float64
    again = api.read(tmp_path / "fig1_tracking.h5")
    assert again["control/tau"].tobytes() == log["control/tau"].tobytes()


def test_a_law_defined_in_python_runs_and_its_source_is_recorded(tmp_path):
    """A PD law written here against the built-in pd with gravity compensation off: the same law, so the same log
    to rounding (numpy's vector arithmetic against numba's scalar loop: last-bit differences at most)."""
    def control(q, dq, qd, dqd, params):
        return params.kp * (qd - q) + params.kd * (dqd - dq)

    sc = api.load(PAPER / "fig1_tracking.yaml", "duration=0.5")
    mine = api.run(sc, out=tmp_path / "mine", law=control, params={"kp": 2000.0, "kd": 200.0})
    builtin = api.run(api.load(PAPER / "fig1_tracking.yaml", "duration=0.5",
                               "controller={kind: pd, kp: 2000.0, kd: 200.0, gravity_compensation: false}"),
                      out=tmp_path / "builtin")
    np.testing.assert_allclose(mine["control/tau"], builtin["control/tau"], rtol=0, atol=1e-9)
    import h5py

    with h5py.File(mine.path) as f:
        assert "params.kp * (qd - q)" in f["controller"].attrs["law_source"]
        assert f["controller"].attrs["law_origin"] == "function"


def test_a_failing_python_law_returns_its_log_with_the_reason(tmp_path):
    def control(t, q):
        if t > 0.01:
            raise ValueError("no")
        return 0.0 * q

    log = api.run(api.load(PAPER / "fig1_tracking.yaml", "duration=0.1"), out=tmp_path, law=control)
    assert log.status == "failed" and "ValueError: no" in log.attrs["status_reason"]
    assert len(log.time) == 11


def test_to_pandas_has_one_column_per_dataset_and_joint(tmp_path):
    pd = pytest.importorskip("pandas")
    log = api.run(api.load(PAPER / "fig1_tracking.yaml", "duration=0.1"), out=tmp_path)
    frame = api.to_pandas(log, ["state/q", "control/tau"])
    assert isinstance(frame, pd.DataFrame) and frame.shape == (100, 14)
    np.testing.assert_array_equal(frame["state/q"].to_numpy(), log["state/q"])
    assert frame.index.name == "time"


def test_to_pandas_names_the_joint_columns_by_the_logs_joint_names(tmp_path):
    """Issue 29: the columns were '0'..'6' (the JSON list of names was read as a string)."""
    pytest.importorskip("pandas")
    log = api.run(api.load(PAPER / "fig1_tracking.yaml", "duration=0.01"), out=tmp_path)
    frame = api.to_pandas(log, ["state/q", "time"])
    names = api.joint_names(log)
    assert len(names) == 7 and names == json.loads(log.attrs["joint_names"])
    assert list(frame["state/q"].columns) == names
    np.testing.assert_array_equal(frame["state/q"][names[1]].to_numpy(), log["state/q"][:, 1])


def test_every_documented_name_is_in_all():
    for name in ("load", "run", "read", "to_pandas", "joint_names", "with_law", "RunLog", "LoadedScenario",
                 "TvblfError"):
        assert name in api.__all__ and hasattr(api, name)


def test_the_python_api_pages_examples_run_as_written(tmp_path, monkeypatch):
    """docs/python-api.md's first two blocks, shortened to 0.05 s and writing into tmp_path: they use no file a
    newcomer lacks, and the second block's log does not replace the first's."""
    pytest.importorskip("pandas")
    import re

    text = (ROOT / "docs" / "python-api.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)[:2]
    code = "\n".join(blocks).replace('"duration=5"', '"duration=0.05"').replace('out="outputs"', "out=OUT")
    assert "OUT" in code and "fig5_drag" not in code
    monkeypatch.chdir(ROOT)
    scope = {"OUT": str(tmp_path)}
    exec(compile(code, "docs/python-api.md", "exec"), scope)  # noqa: S102 (the docs' own example)
    assert scope["log"].path != scope["log_pd"].path
    assert scope["log"].path.exists() and scope["log_pd"].path.exists()
    assert list(scope["frame"]["state/q"].columns) == api.joint_names(scope["log"])
