"""Claim criteria evaluated on synthetic per-joint metrics with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from tvblf_cli.analysis.claims import Claim, ClaimsFile, Window, evaluate, load_claims
from tvblf_cli.errors import ScenarioError
from tests.conftest import PAPER

METRICS = {
    ("a", "err"): np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]),
    ("b", "err"): np.array([2.0, 2.0, 6.0, 8.0, 10.0, 12.0, 14.0]),
    ("a", "scale"): np.full(7, 10.0),
}


def metric_of(run: str, metric: str, window: Window) -> np.ndarray:
    return METRICS[(run, metric)]


def _claim(*criteria, expected="reproduced"):
    return Claim.model_validate({"id": "x", "article": "words", "criteria": list(criteria), "expected": expected})


def test_threshold_all_any_max_mean():
    assert evaluate(_claim({"kind": "threshold", "run": "a", "metric": "err", "op": "<", "value": 8}), metric_of).verdict == "reproduced"
    assert evaluate(_claim({"kind": "threshold", "run": "a", "metric": "err", "op": "<", "value": 7}), metric_of).verdict == "not_reproduced"
    r = evaluate(_claim({"kind": "threshold", "run": "a", "metric": "err", "op": ">", "value": 6.5, "require": "any"}), metric_of)
    assert r.verdict == "reproduced"
    r = evaluate(_claim({"kind": "threshold", "run": "a", "metric": "err", "op": "<=", "value": 4, "require": "mean"}), metric_of)
    assert r.verdict == "reproduced" and r.results[0].value == pytest.approx(4.0)
    r = evaluate(_claim({"kind": "threshold", "run": "a", "metric": "err", "op": "<", "value": 2, "joints": [1]}), metric_of)
    assert r.verdict == "reproduced" and r.results[0].measured == {"a": [1.0]}


def test_threshold_relative_to_another_metric():
    r = evaluate(_claim({"kind": "threshold", "run": "a", "metric": "err", "per": "scale", "op": "<", "value": 0.75}), metric_of)
    assert r.verdict == "reproduced"
    r = evaluate(_claim({"kind": "threshold", "run": "a", "metric": "err", "per": "scale", "op": "<", "value": 0.65}), metric_of)
    assert r.verdict == "not_reproduced"


def test_ordering_with_factor():
    # a < 0.9 b fails on joint 2 only (2 vs 1.8)
    r = evaluate(_claim({"kind": "ordering", "lower": "a", "higher": "b", "metric": "err", "factor": 0.9}), metric_of)
    assert r.verdict == "not_reproduced"
    r = evaluate(_claim({"kind": "ordering", "lower": "a", "higher": "b", "metric": "err", "factor": 0.9,
                         "joints": [3, 4, 5, 6, 7]}), metric_of)
    assert r.verdict == "reproduced"
    r = evaluate(_claim({"kind": "ordering", "lower": "a", "higher": "b", "metric": "err", "require": "mean"}), metric_of)
    assert r.results[0].value == pytest.approx(28 / 54)


def test_similar():
    r = evaluate(_claim({"kind": "similar", "runs": ["a", "b"], "metric": "err", "rel_tol": 0.5, "joints": [3, 4, 5, 6, 7]}), metric_of)
    assert r.verdict == "reproduced" and r.results[0].value == pytest.approx(0.5)
    r = evaluate(_claim({"kind": "similar", "runs": ["a", "b"], "metric": "err", "rel_tol": 0.49, "joints": [3]}), metric_of)
    assert r.verdict == "not_reproduced"


def test_expected_is_compared():
    r = evaluate(_claim({"kind": "threshold", "run": "a", "metric": "err", "op": "<", "value": 0}, expected="reproduced"), metric_of)
    assert not r.as_expected
    r = evaluate(_claim({"kind": "threshold", "run": "a", "metric": "err", "op": "<", "value": 0}, expected="not_reproduced"), metric_of)
    assert r.as_expected


def test_claims_file_checks_runs_are_declared(tmp_path):
    with pytest.raises(ValueError, match="not declared"):
        ClaimsFile.model_validate({"runs": {}, "claims": [
            {"id": "x", "article": "w", "expected": "reproduced",
             "criteria": [{"kind": "threshold", "run": "ghost", "metric": "m", "op": "<", "value": 1}]}]})
    p = tmp_path / "c.yaml"
    p.write_text("runs: {}\nclaims:\n  - {id: x, article: w, expected: maybe, criteria: []}\n")
    with pytest.raises(ScenarioError, match=r"c.yaml: claims.0"):
        load_claims(p)


def test_shipped_claims_file_is_valid_and_covers_the_issue():
    spec = load_claims(PAPER / "claims.yaml")
    ids = {c.id for c in spec.claims}
    assert {"C1_tracking", "C2_constraint", "C3_chattering", "C4_fitting", "C5_saturation", "C6_drag",
            "C7_binding_envelope"} <= ids
    for name, run in spec.runs.items():
        assert (PAPER / run.scenario).exists(), name


def _conditional_file(**claim_extra):
    return {
        "runs": {"a": {"scenario": "s.yaml"}, "b": {"scenario": "s.yaml", "overrides": ["controller.k3=0"]},
                 "a2": {"scenario": "s.yaml", "overrides": ["duration=3"], "quick_overrides": ["duration=2"]}},
        "conditions": {"other": {"description": "a2 instead of a", "runs": {"a": "a2"}}},
        "claims": [{"id": "C", "article": "w", "expected": "reproduced",
                    "criteria": [{"kind": "ordering", "lower": "a", "higher": "b", "metric": "err"},
                                 {"kind": "threshold", "run": "a", "metric": "err", "op": "<", "value": 8},
                                 {"kind": "similar", "runs": ["b", "a"], "metric": "err", "rel_tol": 0.1}],
                    **claim_extra}],
    }


def test_a_claim_is_judged_again_under_its_conditions():
    from tvblf_cli.analysis.claims import expand

    spec = ClaimsFile.model_validate(_conditional_file(under={"other": "not_reproduced"}))
    claims = expand(spec)
    assert [c.id for c in claims] == ["C", "C.other"]
    base, other = claims
    assert other.expected == "not_reproduced" and not other.under
    # every criterion's runs replaced as the condition says, nothing else changed
    assert (other.criteria[0].lower, other.criteria[0].higher) == ("a2", "b")
    assert other.criteria[1].run == "a2" and other.criteria[2].runs == ["b", "a2"]
    assert (base.criteria[0].lower, base.criteria[1].run) == ("a", "a")
    assert other.note.startswith("Under condition other: a2 instead of a")
    assert spec.runs["b"].overrides == ["controller.k3=0"] and spec.runs["a2"].quick_overrides == ["duration=2"]


@pytest.mark.parametrize("change, message", [
    ({"under": {"ghost": "reproduced"}}, "condition 'ghost' is not declared"),
    ({"under": {"other": "maybe"}}, "under.other"),
])
def test_conditions_are_checked(change, message):
    with pytest.raises(ValueError, match=message):
        ClaimsFile.model_validate(_conditional_file(**change))


def test_a_condition_must_name_declared_runs_and_touch_the_claim():
    data = _conditional_file(under={"other": "reproduced"})
    data["conditions"]["other"]["runs"] = {"a": "nowhere"}
    with pytest.raises(ValueError, match="condition other: run 'nowhere' is not declared"):
        ClaimsFile.model_validate(data)
    data = _conditional_file(under={"other": "reproduced"})
    data["conditions"]["other"]["runs"] = {"a2": "a"}
    with pytest.raises(ValueError, match="condition 'other' replaces none of its runs"):
        ClaimsFile.model_validate(data)


def test_shipped_drag_claims_are_judged_under_both_models_and_gazebo_conditions():
    from tvblf_cli.analysis.claims import expand

    ids = {c.id for c in expand(load_claims(PAPER / "claims.yaml"))}
    for claim in ("C6_drag", "C6b_drag_recovery", "C8_drag_dithering", "C9_start_transient"):
        assert {claim, f"{claim}.body", f"{claim}.gazebo", f"{claim}.gazebo_body"} <= ids


def test_fraction_windows_resolve_per_run_duration():
    seen = []

    def metric_at(run, metric, window):
        seen.append(window.bounds({"a": 20.0, "b": 10.0}[run]))
        return METRICS[(run, metric)]

    c = _claim({"kind": "ordering", "lower": "a", "higher": "b", "metric": "err", "factor": 1.1,
                "window": {"start_fraction": 0.5}})
    r = evaluate(c, metric_at, duration_of={"a": 20.0, "b": 10.0}.get)
    assert seen == [(10.0, None), (5.0, None)]  # the second half of each run
    assert "t in [10, end] s" in r.results[0].text
    assert "t in [50 %, end] of the run" in evaluate(c, metric_at).results[0].text  # without durations: as written
    assert Window(start_fraction=0.25, end_fraction=0.75).bounds(8.0) == (2.0, 6.0)


@pytest.mark.parametrize("bad, message", [
    ({"start": 1.0, "start_fraction": 0.5}, "start or start_fraction"),
    ({"end": 3.0, "end_fraction": 0.5}, "end or end_fraction"),
    ({"start_fraction": 0.6, "end_fraction": 0.5}, "below end_fraction"),
    ({"start_fraction": 1.0}, "less than 1"),
])
def test_fraction_windows_refuse_two_forms_of_one_edge(bad, message):
    with pytest.raises(ValueError, match=message):
        Window.model_validate(bad)


def test_status_criterion_compares_how_the_run_ended():
    statuses = {"a": ("diverged", 6.5), "b": ("completed", 20.0)}
    r = evaluate(_claim({"kind": "status", "run": "a", "status": "diverged"},
                        {"kind": "status", "run": "b", "status": "completed"}), metric_of, statuses.get)
    assert r.verdict == "reproduced"
    assert r.results[0].measured == {"a: diverged, ended at t (s)": [6.5]}
    assert evaluate(_claim({"kind": "status", "run": "b", "status": "diverged"}), metric_of,
                    statuses.get).verdict == "not_reproduced"


def test_shipped_learning_study_is_valid_and_its_figures_exist():
    from tests.conftest import ROOT
    from tvblf_cli.figures import FIGURES

    folder = ROOT / "scenarios" / "learning"
    spec = load_claims(folder / "claims.yaml")
    for name, run in spec.runs.items():
        assert (folder / run.scenario).exists(), name
    drawn = {f"figures/{key}/{fig}.png" for key, fs in spec.figures.items() for fig in fs.figures}
    assert all(fig in FIGURES for fs in spec.figures.values() for fig in fs.figures)
    for claim in spec.claims:
        assert claim.figure in drawn, claim.id
    assert {c.id for c in spec.claims} >= {"L1_fit", "C3_with_learning", "C4_with_learning", "C6_with_learning",
                                            "L4_noise", "L5_measured_acceleration", "L6_delay", "L8_boundary"}


_CRIT = {"kind": "threshold", "run": "a", "metric": "max_e1", "op": "<", "value": 1}


@pytest.mark.parametrize("words", [{}, {"article": "w", "statement": "s"}])
def test_a_claim_has_exactly_one_wording(words):
    with pytest.raises(ValueError, match="exactly one of article"):
        Claim.model_validate({"id": "x", "expected": "reproduced", "criteria": [_CRIT], **words})


def test_a_study_claim_is_worded_as_a_statement():
    c = Claim.model_validate({"id": "x", "statement": "ppc keeps the band", "expected": "reproduced",
                              "criteria": [_CRIT]})
    assert c.words == "ppc keeps the band" and c.article is None


@pytest.mark.parametrize("extra, message", [
    ({"figures": {"f": {"runs": ["a", "ghost"]}}}, "figures f: run 'ghost' is not declared"),
    ({"summary": {"metrics": ["max_e1", "max_err"]}}, "summary: unknown metric 'max_err'"),
])
def test_figure_sets_and_summary_name_known_runs_and_metrics(extra, message):
    with pytest.raises(ValueError, match=message):
        ClaimsFile.model_validate({"runs": {"a": {"scenario": "a.yaml"}}, "claims": [
            {"id": "x", "statement": "w", "expected": "reproduced", "criteria": [_CRIT]}], **extra})


@pytest.mark.parametrize("name", ["constrained", "adaptive"])
def test_shipped_study_claims_file_is_valid(name):
    """scenarios/<study>/claims.yaml: every run's scenario exists, every claim is a statement, every figure set
    and the summary name declared runs and known metrics (ClaimsFile checks the last two)."""
    study = PAPER.parent / name
    spec = load_claims(study / "claims.yaml")
    for name, run in spec.runs.items():
        assert (study / run.scenario).exists(), name
    assert all(c.statement and c.article is None for c in spec.claims)
    assert spec.figures and spec.summary


@pytest.mark.parametrize("kind", ["ppc", "funnel"])
def test_the_studys_method_files_are_the_laws_defaults(kind):
    """configs/constrained/methods/<kind>.yaml writes the defaults out for the reader; the study must run exactly
    the defaults that docs/rivals.md says were chosen by measurement."""
    from tvblf_cli.laws import registry
    from tvblf_cli.scenario import load_scenario

    run = PAPER.parent / "constrained" / "runs" / f"bind_{kind}.yaml"
    assert load_scenario(run).scenario.controller == registry.config_model(kind)()


def test_constraint_metrics_cover_the_whole_log_by_default():
    """Issue 29: a "never leaves the envelope" claim judged from t = 1 s missed start-up violations. The synthetic
    log is outside its envelope for t < 1 s only; the default window sees it, a window from 1 s does not, and the
    tracking metrics keep their 1 s default."""
    from tests.analysis.test_metrics import _synthetic_log
    from tvblf_cli.experiments.reproduce import _metric_lookup

    metric_of = _metric_lookup({"run": _synthetic_log()})
    kept = {"kind": "threshold", "run": "run", "metric": "min_margin", "op": ">", "value": 0.0}
    assert evaluate(_claim(kept), metric_of).verdict == "not_reproduced"
    assert evaluate(_claim({**kept, "window": {"end": 3.0}}), metric_of).verdict == "not_reproduced"
    assert evaluate(_claim({**kept, "window": {"start": 1.0}}), metric_of).verdict == "reproduced"
    never = {"kind": "threshold", "run": "run", "metric": "violations", "op": "<=", "value": 0.0}
    assert evaluate(_claim(never), metric_of).verdict == "not_reproduced"
    tracking = _claim({"kind": "threshold", "run": "run", "metric": "max_e1", "op": "<", "value": 0.02})
    assert tracking.criteria[0].window.start == 1.0 and evaluate(tracking, metric_of).verdict == "reproduced"
    assert _claim(kept).criteria[0].window.start == 0.0
