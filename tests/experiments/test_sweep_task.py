"""Cartesian tasks end to end through `tvblf sweep` (the flange metrics in the summary) and `tvblf reproduce
--claims` (a claim judged on a flange metric)."""

from __future__ import annotations

import json

import numpy as np
import yaml

from tests.conftest import EXAMPLES

CIRCLE = EXAMPLES / "tasks" / "panda_circle_computed_torque.yaml"
SHORT = ["duration=0.6", "trajectory.path.ramp=0.3"]


def test_sweep_summary_has_the_flange_metrics_of_each_run(run_cli, tmp_path):
    """Two gains of computed torque on the Panda circle: each row carries the flange metrics, equal to those of
    its own log (read back as compare reads them), and the stiffer gain tracks the circle better."""
    from tvblf_cli.analysis.metrics import TASK_METRICS, task_metrics
    from tvblf_cli.logs import read_log

    out = tmp_path / "s"
    res = run_cli("sweep", CIRCLE, *SHORT, "controller.kp=25,400", "--jobs", "1", "--after", "0.2", "--out", out)
    assert res.returncode == 0, res.stderr
    doc = json.loads((out / "summary.json").read_text())
    rows = doc["runs"]
    assert [r["status"] for r in rows] == ["completed", "completed"]
    for row in rows:
        log = read_log(out / "runs" / f"{row['run']}.h5")
        want = task_metrics(log, after=0.2)
        for name in TASK_METRICS:
            got = row["metrics"][name]
            assert len(got) == 1
            assert (np.isnan(got[0]) and np.isnan(want[name])) or got[0] == want[name], name
    soft, stiff = (r["metrics"]["rms_pos_err"][0] for r in rows)
    assert 0 < stiff < soft
    assert np.isfinite(rows[0]["metrics"]["min_task_margin"][0])  # the example's 5 mm tube


def test_reproduce_judges_a_claim_on_a_flange_metric(run_cli, tmp_path):
    claims = {
        "runs": {"circle": {"scenario": str(CIRCLE), "overrides": SHORT}},
        "claims": [
            {"id": "T1", "statement": "Computed torque keeps the flange within 1 mm of the circle after 0.2 s.",
             "criteria": [{"kind": "threshold", "run": "circle", "metric": "max_pos_err",
                           "window": {"start": 0.2}, "op": "<", "value": 0.001}],
             "expected": "reproduced"},
            {"id": "T2", "statement": "... and within 1 nm (it cannot).",
             "criteria": [{"kind": "threshold", "run": "circle", "metric": "max_pos_err",
                           "window": {"start": 0.2}, "op": "<", "value": 1e-9}],
             "expected": "not_reproduced"},
        ],
    }
    path = tmp_path / "claims.yaml"
    path.write_text(yaml.safe_dump(claims, sort_keys=False))
    res = run_cli("reproduce", "--claims", path, "--out", tmp_path / "o", "--no-figures")
    assert res.returncode == 0, res.stderr
    data = json.loads((tmp_path / "o" / "claims.json").read_text())
    verdicts = {c["id"]: c["verdict"] for c in data["claims"]}
    assert verdicts == {"T1": "reproduced", "T2": "not_reproduced"}
    measured = data["claims"][0]["criteria"][0]["measured"]["circle"]
    assert 1e-9 < float(np.asarray(measured).reshape(-1)[0]) < 1e-3
