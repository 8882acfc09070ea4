"""Every criterion of every shipped claim (scenarios/paper/claims.yaml) judged on metric values whose verdict is
known by construction: values on the right side of the criterion pass, one joint on the wrong side fails it, the
joints a criterion does not select never matter, and a claim is reproduced exactly when all its criteria pass.

Until now the shipped claims were judged only by the reproduction (real runs), where a wrong comparison, a swapped
run or a window ignored would change a verdict only if the simulation happened to sit on the other side.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from tests.conftest import PAPER
from tvblf_cli.analysis.claims import Ordering, Similar, Threshold, dump_claims_json, evaluate, load_claims

CLAIMS = load_claims(PAPER / "claims.yaml")
N = 7


def _selected(c) -> list[int]:
    return list(range(N)) if c.joints == "all" else [j - 1 for j in c.joints]


def _key(run: str, metric: str, window) -> tuple:
    return (run, metric, window.start, window.end)


def _arrays(c, ok: bool, bad_joints: str) -> dict[tuple, np.ndarray]:
    """Metric arrays that make criterion ``c`` pass (ok) or fail. ``bad_joints``: which selected joints are put on
    the wrong side when failing ('one' or 'all'); unselected joints are always on the wrong side."""
    sel = _selected(c)
    mask = np.zeros(N, bool)
    mask[sel] = True
    wrong = np.zeros(N, bool)
    if not ok:
        wrong[sel if bad_joints == "all" else sel[-1:]] = True
    wrong |= ~mask
    if isinstance(c, Threshold):
        delta = 0.5 * max(abs(c.value), 1.0)
        good, bad = (c.value - delta, c.value + delta) if c.op in ("<", "<=") else (c.value + delta, c.value - delta)
        arrays = {_key(c.run, c.metric, c.window): np.where(wrong, bad, good)}
        if c.per is not None:
            arrays[_key(c.run, c.per, c.window)] = np.ones(N)
        return arrays
    if isinstance(c, Ordering):
        higher = np.full(N, 2.0)
        lower = np.where(wrong, 2.0 * c.factor * higher, 0.5 * c.factor * higher)
        return {_key(c.lower, c.metric, c.window): lower,
                _key(c.higher, c.metric, c.higher_window or c.window): higher}
    assert isinstance(c, Similar)
    b = np.full(N, 3.0)
    a = np.where(wrong, b * (1 + 2 * c.rel_tol), b * (1 + 0.5 * c.rel_tol))
    return {_key(c.runs[0], c.metric, c.window): a, _key(c.runs[1], c.metric, c.window): b}


def _metric_of(arrays: dict[tuple, np.ndarray]):
    def metric_of(run: str, metric: str, window: Any) -> np.ndarray:
        return arrays[_key(run, metric, window)]

    return metric_of


def _cases():
    for claim in CLAIMS.claims:
        for i, _ in enumerate(claim.criteria):
            yield pytest.param(claim, i, id=f"{claim.id}-{i}")


@pytest.mark.parametrize("claim, index", list(_cases()))
def test_criterion_passes_and_fails_where_it_should(claim, index):
    c = claim.criteria[index]
    one = claim.model_copy(update={"criteria": [c]})
    ok = evaluate(one, _metric_of(_arrays(c, ok=True, bad_joints="one")))
    assert ok.results[0].passed and ok.verdict == "reproduced", ok.results[0].text
    # 'all' fails with one selected joint wrong; 'any', 'max', 'mean' with every selected joint wrong
    fail = evaluate(one, _metric_of(_arrays(c, ok=False, bad_joints="one" if c.require == "all" else "all")))
    assert not fail.results[0].passed and fail.verdict == "not_reproduced", fail.results[0].text
    if c.require == "any" or len(_selected(c)) > 1 and c.require == "all":
        # 'any' still passes with all but one selected joint wrong; 'all' never does
        mixed = _arrays(c, ok=False, bad_joints="one")
        res = evaluate(one, _metric_of(mixed))
        assert res.results[0].passed is (c.require == "any")


@pytest.mark.parametrize("claim", CLAIMS.claims, ids=[c.id for c in CLAIMS.claims])
def test_claim_is_reproduced_exactly_when_every_criterion_passes(claim):
    arrays: dict[tuple, np.ndarray] = {}
    for c in claim.criteria:
        arrays.update(_arrays(c, ok=True, bad_joints="one"))
    res = evaluate(claim, _metric_of(arrays))
    assert res.verdict == "reproduced" and res.as_expected is (claim.expected == "reproduced")
    for i, c in enumerate(claim.criteria):
        broken = dict(arrays)
        broken.update(_arrays(c, ok=False, bad_joints="all"))
        res = evaluate(claim, _metric_of(broken))
        assert res.verdict == "not_reproduced", (claim.id, i)
        assert [r.passed for r in res.results][i] is False


def test_threshold_boundaries_and_operators():
    """At the boundary: < and > fail, <= and >= pass (the comparison is the printed one, not a neighbour)."""
    from tvblf_cli.analysis.claims import Claim

    for op, at_boundary in (("<", False), ("<=", True), (">", False), (">=", True)):
        claim = Claim.model_validate({"id": "b", "article": "a", "expected": "reproduced", "criteria": [
            {"kind": "threshold", "run": "r", "metric": "m", "op": op, "value": 0.02}]})
        res = evaluate(claim, lambda run, metric, window: np.full(N, 0.02))
        assert res.results[0].passed is at_boundary, op


def test_aggregates_report_their_value():
    from tvblf_cli.analysis.claims import Claim

    values = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0])
    for require, want in (("max", 7.0), ("mean", 4.0)):
        claim = Claim.model_validate({"id": "b", "article": "a", "expected": "reproduced", "criteria": [
            {"kind": "threshold", "run": "r", "metric": "m", "op": "<", "value": 4.5, "require": require}]})
        res = evaluate(claim, lambda run, metric, window: values)
        assert res.results[0].value == want and res.results[0].passed is (want < 4.5)
        ordering = Claim.model_validate({"id": "o", "article": "a", "expected": "reproduced", "criteria": [
            {"kind": "ordering", "lower": "a", "higher": "b", "metric": "m", "factor": 0.9, "require": require}]})
        res = evaluate(ordering, lambda run, metric, window: values if run == "a" else 2 * values)
        assert res.results[0].value == pytest.approx(0.5) and res.results[0].passed
        similar = Claim.model_validate({"id": "s", "article": "a", "expected": "reproduced", "criteria": [
            {"kind": "similar", "runs": ["a", "b"], "metric": "m", "rel_tol": 0.05, "require": require}]})
        res = evaluate(similar, lambda run, metric, window: values if run == "a" else 1.1 * values)
        assert res.results[0].value == pytest.approx(abs(1 / 1.1 - 1)) and not res.results[0].passed


def test_claims_json_carries_the_measured_values():
    claim = next(c for c in CLAIMS.claims if c.id == "C6b_drag_recovery")
    arrays: dict[tuple, np.ndarray] = {}
    for c in claim.criteria:
        arrays.update(_arrays(c, ok=True, bad_joints="one"))
    (doc,) = dump_claims_json([evaluate(claim, _metric_of(arrays))])
    assert doc["id"] == "C6b_drag_recovery" and doc["verdict"] == "reproduced" and doc["expected"] == "reproduced"
    assert doc["as_expected"] is True
    (crit,) = doc["criteria"]
    c = claim.criteria[0]
    lo = arrays[_key(c.lower, c.metric, c.window)].tolist()
    hi = arrays[_key(c.higher, c.metric, c.higher_window)].tolist()
    assert crit["measured"] == {"fig5_drag t in [15, 20] s": lo, "fig5_drag t in [1, 4.5] s": hi}
    assert crit["criterion"] == ("max_e1(fig5_drag, t in [15, 20] s) < 1.1 x max_e1(fig5_drag, t in [1, 4.5] s) "
                                 "[all of all joints]")


def _one(criterion: dict):
    from tvblf_cli.analysis.claims import Claim

    return Claim.model_validate({"id": "x", "article": "a", "expected": "reproduced", "criteria": [criterion]})


def test_ordering_and_similar_boundaries():
    """The comparisons are the printed ones: ordering is strict (lower < factor x higher), similar is inclusive
    (|a/b - 1| <= rel_tol); 0.5 and 0.25 are exact in binary, so the boundary cases are exact."""
    ones = np.ones(N)
    for require in ("all", "max"):
        res = evaluate(_one({"kind": "ordering", "lower": "a", "higher": "b", "metric": "m", "factor": 0.5,
                             "require": require}), lambda run, metric, window: 0.5 * ones if run == "a" else ones)
        assert res.results[0].passed is False, require
    res = evaluate(_one({"kind": "similar", "runs": ["a", "b"], "metric": "m", "rel_tol": 0.25}),
                   lambda run, metric, window: 1.25 * ones if run == "a" else ones)
    assert res.results[0].passed is True and res.results[0].value == 0.25
    res = evaluate(_one({"kind": "similar", "runs": ["a", "b"], "metric": "m", "rel_tol": 0.25, "require": "max"}),
                   lambda run, metric, window: 1.25 * ones if run == "a" else ones)
    assert res.results[0].passed is True


def test_ordering_default_factor_is_one_and_a_zero_baseline_is_infinite():
    res = evaluate(_one({"kind": "ordering", "lower": "a", "higher": "b", "metric": "m"}),
                   lambda run, metric, window: np.full(N, 1.5) if run == "a" else np.ones(N))
    assert res.results[0].passed is False  # 1.5 < 1 x 1 is false (a factor of 2 would pass it)
    res = evaluate(_one({"kind": "ordering", "lower": "a", "higher": "b", "metric": "m", "require": "max"}),
                   lambda run, metric, window: np.ones(N) if run == "a" else np.zeros(N))
    assert res.results[0].value == float("inf") and res.results[0].passed is False


def test_similar_max_and_mean_reduce_before_dividing():
    """require: max compares max(a)/max(b), mean compares mean(a)/mean(b) (not the max or mean of the ratios)."""
    a = np.array([1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 8.0])
    b = np.full(N, 2.0)
    for require, want in (("max", 8.0 / 2.0 - 1.0), ("mean", abs(np.mean(a) / 2.0 - 1.0))):
        res = evaluate(_one({"kind": "similar", "runs": ["a", "b"], "metric": "m", "rel_tol": 0.1,
                             "require": require}), lambda run, metric, window: a if run == "a" else b)
        assert res.results[0].value == pytest.approx(want, rel=1e-12), require
    res = evaluate(_one({"kind": "similar", "runs": ["a", "b"], "metric": "m", "rel_tol": 0.1}),
                   lambda run, metric, window: a if run == "a" else b)
    assert res.results[0].text == "|m(a) / m(b) - 1| <= 0.1 [all of all joints, t in [1, end] s]"
    assert res.results[0].measured == {"a": a.tolist(), "b": b.tolist()}


def test_claims_schema_limits():
    from pydantic import ValidationError

    from tvblf_cli.analysis.claims import RunSpec

    with pytest.raises(ValidationError):
        _one({"kind": "threshold", "run": "r", "metric": "m", "op": "<", "value": 1, "joints": [0]})  # 1-based
    # any arm: the schema takes joint 8; the run's own joint count is checked when the claim is judged
    # (tests/analysis/test_claims_schema.py)
    assert _one({"kind": "threshold", "run": "r", "metric": "m", "op": "<", "value": 1, "joints": [8]})
    with pytest.raises(ValidationError):
        _one({"kind": "similar", "runs": ["a", "b", "c"], "metric": "m", "rel_tol": 0.1})
    assert RunSpec(scenario="x.yaml", quick_duration=0.5).quick_duration == 0.5
    with pytest.raises(ValidationError):
        RunSpec(scenario="x.yaml", quick_duration=0.0)

