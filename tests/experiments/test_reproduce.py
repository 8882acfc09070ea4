"""`tvblf reproduce` on a small claims file: verdicts from measurements, report files, exit codes."""

from __future__ import annotations

import json
from pathlib import Path

import yaml

from tvblf_cli.experiments.reproduce import reproduce
from tests.conftest import PAPER


def _claims(tmp_path: Path, expected_c2: str) -> Path:
    short = tmp_path / "short.yaml"
    short.write_text(yaml.safe_dump({"extends": str(PAPER / "fig1_tracking.yaml"), "duration": 2.5}))
    nosat = tmp_path / "short_nosat.yaml"
    nosat.write_text(yaml.safe_dump({"extends": str(short), "controller": {"k3": 0.0}}))
    spec = {
        "runs": {"a": {"scenario": "short.yaml", "quick_duration": 2.2}, "b": {"scenario": "short_nosat.yaml"}},
        "claims": [
            {"id": "C1", "article": "tracks", "expected": "reproduced",
             "criteria": [{"kind": "threshold", "run": "a", "metric": "max_e1", "window": {"start": 2.0},
                           "op": "<", "value": 0.02}]},
            {"id": "C2", "article": "impossible", "expected": expected_c2,
             "criteria": [{"kind": "threshold", "run": "a", "metric": "max_e1", "op": "<", "value": 0.0}]},
            {"id": "C3", "article": "sat helps", "expected": "reproduced",
             "criteria": [{"kind": "ordering", "lower": "a", "higher": "b", "metric": "rms_e1"}]},
        ],
    }
    path = tmp_path / "claims.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


def test_reproduce_writes_report_and_verdicts(tmp_path):
    rep = reproduce(tmp_path / "out", claims_file=_claims(tmp_path, "not_reproduced"), figures=False)
    verdicts = {r.claim.id: r.verdict for r in rep.results}
    # max |e1| < 0 cannot hold; the others are measured facts of these runs (see docs/paper.md)
    assert verdicts == {"C1": "reproduced", "C2": "not_reproduced", "C3": "reproduced"}
    assert rep.ok and rep.all_completed
    report = (tmp_path / "out" / "report.md").read_text()
    assert "2 of 3 claims reproduced" in report
    data = json.loads((tmp_path / "out" / "claims.json").read_text())
    assert data["changed"] == [] and len(data["claims"]) == 3
    assert data["claims"][0]["criteria"][0]["measured"]["a"]
    assert (tmp_path / "out" / "runs" / "a.h5").exists()


def test_quick_mode_uses_quick_durations(tmp_path):
    rep = reproduce(tmp_path / "out", quick=True, claims_file=_claims(tmp_path, "not_reproduced"), figures=False)
    assert rep.runs["a"].duration == 2.2 and rep.runs["a"].quick
    assert rep.runs["b"].duration == 2.5 and not rep.runs["b"].quick
    assert "Quick mode" in (tmp_path / "out" / "report.md").read_text()


def test_run_overrides_and_quick_overrides_reach_the_scenario(tmp_path):
    claims = _claims(tmp_path, "not_reproduced")
    spec = yaml.safe_load(claims.read_text())
    spec["runs"]["b"] = {"scenario": "short.yaml", "overrides": ["controller.k3=0.0"],
                         "quick_overrides": ["duration=2.1"]}
    claims.write_text(yaml.safe_dump(spec, sort_keys=False))
    for quick, duration in ((False, 2.5), (True, 2.1)):
        rep = reproduce(tmp_path / f"out{quick}", quick=quick, claims_file=claims, figures=False)
        run = rep.runs["b"]
        assert run.duration == duration and run.quick == quick
        assert run.overrides == ["controller.k3=0.0"] + (["duration=2.1"] if quick else [])
        from tvblf_cli.logs import read_log

        assert "k3: 0.0" in read_log(run.path).attrs["scenario_yaml"]
        assert {r.claim.id: r.verdict for r in rep.results}["C3"] == "reproduced"  # b is the no-sat run again
        assert "`controller.k3=0.0`" in (tmp_path / f"out{quick}" / "report.md").read_text()


def test_changed_finding_exits_1_and_names_the_claim(tmp_path, run_cli):
    claims = _claims(tmp_path, "reproduced")  # recorded as reproduced, but it cannot be
    res = run_cli("reproduce", "--claims", claims, "--out", tmp_path / "o", "--no-figures")
    assert res.returncode == 1, res.stderr
    assert "claims changed: C2" in res.stderr
    assert (tmp_path / "o" / "report.md").exists()


def test_a_run_declared_to_diverge_is_a_finding_not_a_failure(tmp_path):
    ok = tmp_path / "ok.yaml"
    ok.write_text(yaml.safe_dump({"extends": str(PAPER / "fig1_tracking.yaml"), "duration": 1.0}))
    # without drive inertia and torque limits the explicit 1 ms loop diverges within ms (docs/paper.md, section 6)
    falls = tmp_path / "falls.yaml"
    falls.write_text(yaml.safe_dump({"extends": str(ok), "robot": {"armature": "none", "torque_limits": "none"}}))
    spec = {
        "runs": {"ok": {"scenario": "ok.yaml"}, "falls": {"scenario": "falls.yaml", "status": "diverged"}},
        "claims": [{"id": "F", "article": "it falls", "expected": "reproduced",
                    "criteria": [{"kind": "status", "run": "falls", "status": "diverged"},
                                 {"kind": "threshold", "run": "ok", "metric": "max_e1", "op": "<", "value": 0.02,
                                  "window": {"start_fraction": 0.5}}]}],
        "figures": {"both": {"runs": ["ok"], "figures": ["position_error"]}},
    }
    claims = tmp_path / "claims.yaml"
    claims.write_text(yaml.safe_dump(spec, sort_keys=False))
    rep = reproduce(tmp_path / "out", claims_file=claims)
    assert rep.runs["falls"].status == "diverged" and rep.runs["falls"].ended_at < 0.5
    assert rep.ok and rep.results[0].verdict == "reproduced"
    assert [p.name for p in rep.figures["both"]] == ["position_error.png"]
    report = (tmp_path / "out" / "report.md").read_text()
    assert "runs all ended as declared" in report and "(declared: diverged)" in report
    assert "t in [0.5, end] s" in report  # the second half of the 1 s run, in seconds


def test_a_study_file_draws_its_own_figure_sets_and_a_summary_table(tmp_path):
    """A claims file with statements, a figure set (one figure) and a summary: the report shows the statement, the
    table (worst joint per run) and the set's figure, and nothing of the article's sets."""
    path = _claims(tmp_path, "not_reproduced")
    spec = yaml.safe_load(path.read_text())
    for c in spec["claims"]:
        c["statement"] = c.pop("article")
    spec["figures"] = {"both": {"runs": ["a", "b"], "title": "a and b", "figures": ["position_error"]}}
    spec["summary"] = {"metrics": ["max_e1", "min_margin", "max_band_use"], "window": {"start": 1.0}}
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    rep = reproduce(tmp_path / "out", claims_file=path)
    assert rep.ok, (rep.figure_errors, [r.claim.id for r in rep.changed])
    assert [p.name for p in rep.figures["both"]] == ["position_error.png"] and set(rep.figures) == {"both"}
    report = (tmp_path / "out" / "report.md").read_text()
    assert "> sat helps" in report and "## Summary" in report
    assert "| a | " in report and "max_band_use (1)" in report
    data = json.loads((tmp_path / "out" / "claims.json").read_text())
    row = data["summary"]["rows"]["a"]
    assert row["min_margin"] > 2.0 and 0 < row["max_band_use"] < 0.01  # the article's wide envelope, from the log


def test_runs_in_parallel_give_the_verdicts_values_and_order_of_runs_one_by_one(tmp_path):
    """The runs are independent: run in worker processes (one per core, the dearest first) they measure exactly what
    they measure one after another, and the report lists them in the claims file's order."""
    claims = _claims(tmp_path, "not_reproduced")
    spec = yaml.safe_load(claims.read_text())
    spec["runs"] = {"b": spec["runs"]["b"], "a": spec["runs"]["a"]}  # the cheaper run first in the file
    claims.write_text(yaml.safe_dump(spec, sort_keys=False))
    one = reproduce(tmp_path / "one", quick=True, claims_file=claims, figures=False, jobs=1)
    two = reproduce(tmp_path / "two", quick=True, claims_file=claims, figures=False, jobs=2)
    assert list(one.runs) == list(two.runs) == ["b", "a"]
    strip = lambda path: [{k: v for k, v in c.items()} for c in json.loads(path.read_text())["claims"]]  # noqa: E731
    assert strip(tmp_path / "one" / "claims.json") == strip(tmp_path / "two" / "claims.json")
    table = lambda path: [line.split("|")[1:5] for line in path.read_text().splitlines()  # noqa: E731
                          if line.startswith("| a ") or line.startswith("| b ")]
    assert table(tmp_path / "one" / "report.md") == table(tmp_path / "two" / "report.md")
