"""Determinism: the same scenario gives the same log, bit for bit; the log's resolved scenario reproduces the log.

"Bit for bit" is checked on the raw bytes of every dataset (np.array_equal would call -0.0 equal to 0.0 and could
not compare NaN payloads), on every dataset attribute, and on every root attribute except the three that describe
the act of running rather than its result: created_utc, wall_time_s and (for a rerun from another file)
scenario_source/scenario_path.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from tvblf_cli.logs import RunLog, read_log
from tvblf_cli.scenario import Scenario, load_scenario
from tvblf_cli.sim.driver import run
from tests.conftest import PAPER

RUN_SPECIFIC = {"created_utc", "wall_time_s", "task_log_seconds", "ik_seconds"}  # clocks, not results


def _scenario(tmp_path: Path) -> Path:
    """Half a second of the article's experiment with every source of variation a run has: a control period of
    two physics steps, decimated logging, and, when the schema offers it, seeded sensor noise."""
    body = yaml.safe_load(load_scenario(PAPER / "fig1_tracking.yaml").resolved_yaml())
    body.update(name="det", duration=0.5, seed=7)
    body["simulation"].update(control_period=0.002, log_every=3)
    if "sensor_noise" in str(Scenario.model_json_schema()):
        body["disturbances"] = [{"kind": "sensor_noise", "q_std": 1e-4, "dq_std": 1e-3}]
    path = tmp_path / "det.yaml"
    path.write_text(yaml.safe_dump(body, sort_keys=False))
    return path


def _assert_identical(a: RunLog, b: RunLog, ignore: set[str] = RUN_SPECIFIC) -> None:
    assert sorted(a.data) == sorted(b.data)
    for name in a.data:
        assert a[name].dtype == b[name].dtype and a[name].shape == b[name].shape, name
        assert a[name].tobytes() == b[name].tobytes(), f"dataset {name} differs"
        assert a.dataset_attrs[name] == b.dataset_attrs[name], name
    keys = (set(a.attrs) | set(b.attrs)) - ignore
    for key in sorted(keys):
        va, vb = a.attrs.get(key), b.attrs.get(key)
        same = (va.tobytes() == vb.tobytes()) if hasattr(va, "tobytes") else va == vb
        assert same, f"attribute {key}: {va!r} != {vb!r}"


def test_same_scenario_twice_is_bit_identical(tmp_path):
    path = _scenario(tmp_path)
    a = read_log(run(load_scenario(path), tmp_path / "a").path)
    b = read_log(run(load_scenario(path), tmp_path / "b").path)
    assert a.status == "completed" and len(a.time) == 167  # ceil(500 steps / 3)
    if "measured/q" in a.data:  # the noise is really there: what the law saw is not the true state
        assert (a["measured/q"] != a["state/q"]).mean() > 0.9
    _assert_identical(a, b)


def test_resolved_scenario_in_the_log_reproduces_it(tmp_path, run_cli):
    """Run a scenario, take attrs['scenario_yaml'] out of its log, run that text in a fresh process: same log."""
    first = read_log(run(load_scenario(_scenario(tmp_path)), tmp_path / "first").path)
    resolved = tmp_path / "resolved.yaml"
    resolved.write_text(first.attrs["scenario_yaml"])
    res = run_cli("run", resolved, "--out", tmp_path / "again", "--quiet")
    assert res.returncode == 0, res.stderr
    again = read_log(tmp_path / "again" / "det.h5")
    assert again.attrs["scenario_yaml"] == first.attrs["scenario_yaml"]  # resolving is idempotent
    _assert_identical(first, again, RUN_SPECIFIC | {"scenario_source", "scenario_path", "robot_model_path"})
