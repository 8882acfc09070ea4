"""The claims file's schema at each of its bounds (analysis/claims.py): what is refused and, one step inside, what
is accepted; and the evaluation's edges (criteria after a status criterion, notes under conditions, fraction windows
in words, joint numbers against the run's arm)."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from pydantic import ValidationError

from tvblf_cli.analysis.claims import ClaimsFile, Window, evaluate, expand
from tvblf_cli.errors import ScenarioError


def _file() -> dict:
    return {
        "runs": {"a": {"scenario": "s.yaml"}, "b": {"scenario": "s.yaml"}},
        "conditions": {"alt": {"description": "b for a", "runs": {"a": "b"}}},
        "claims": [{"id": "C", "article": "w", "expected": "reproduced",
                    "criteria": [{"kind": "threshold", "run": "a", "metric": "rms_e1", "op": "<", "value": 1.0},
                                 {"kind": "ordering", "lower": "a", "higher": "b", "metric": "rms_e1"},
                                 {"kind": "similar", "runs": ["a", "b"], "metric": "rms_e1", "rel_tol": 0.1}]}],
        "figures": {"set": {"runs": ["a"]}},
        "summary": {"metrics": ["rms_e1"]},
    }


def _with(path: tuple, value):
    data = copy.deepcopy(_file())
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return data


CRIT = ("claims", 0, "criteria")

# (where, refused value, accepted value one step inside the bound)
BOUNDS = {
    "window start >= 0": ((*CRIT, 0, "window"), {"start": -0.1}, {"start": 0.0}),
    "start_fraction >= 0": ((*CRIT, 0, "window"), {"start_fraction": -0.1}, {"start_fraction": 0.0}),
    "start_fraction < 1": ((*CRIT, 0, "window"), {"start_fraction": 1.0}, {"start_fraction": 0.99}),
    "end_fraction > 0": ((*CRIT, 0, "window"), {"end_fraction": 0.0}, {"end_fraction": 0.01}),
    "end_fraction <= 1": ((*CRIT, 0, "window"), {"end_fraction": 1.01}, {"end_fraction": 1.0}),
    "start_fraction < end_fraction": ((*CRIT, 0, "window"), {"start_fraction": 0.5, "end_fraction": 0.5},
                                      {"start_fraction": 0.49, "end_fraction": 0.5}),
    "joints >= 1": ((*CRIT, 0, "joints"), [0], [1]),
    "ordering factor > 0": ((*CRIT, 1, "factor"), 0.0, 0.01),
    "similar rel_tol > 0": ((*CRIT, 2, "rel_tol"), 0.0, 1e-9),
    "similar names two runs": ((*CRIT, 2, "runs"), ["a"], ["a", "b"]),
    "quick_duration > 0": (("runs", "a", "quick_duration"), 0.0, 0.1),
    "a condition replaces a run": (("conditions", "alt", "runs"), {}, {"a": "b"}),
    "a claim has a criterion": ((*CRIT,), [], [{"kind": "threshold", "run": "a", "metric": "rms_e1", "op": "<",
                                                 "value": 1.0}]),
    "a figure set has a run": (("figures", "set", "runs"), [], ["a"]),
    "the summary has a metric": (("summary", "metrics"), [], ["rms_e1"]),
    "claim ids are words": (("claims", 0, "id"), "a claim", "a_claim.v2"),
}


@pytest.mark.parametrize("case", sorted(BOUNDS))
def test_each_bound_refuses_outside_and_accepts_inside(case):
    where, refused, accepted = BOUNDS[case]
    with pytest.raises(ValidationError):
        ClaimsFile.model_validate(_with(where, refused))
    ClaimsFile.model_validate(_with(where, accepted))


def test_joint_numbers_beyond_seven_are_for_larger_arms():
    """The schema does not know the arm: joint 9 is valid for a 9-joint arm and refused, in one line naming the run,
    when the run's arm has fewer joints."""
    spec = ClaimsFile.model_validate(_with((*CRIT, 0, "joints"), [9]))
    claim = spec.claims[0].model_copy(update={"criteria": spec.claims[0].criteria[:1]})
    nine = evaluate(claim, lambda run, metric, window: np.arange(9) * 0.1)
    assert nine.results[0].measured == {"a": [0.8]} and nine.verdict == "reproduced"
    with pytest.raises(ScenarioError, match="^a criterion selects joint 9, but run 'a' has 7 joints$"):
        evaluate(claim, lambda run, metric, window: np.zeros(7))


def test_criteria_after_a_status_criterion_are_judged_too():
    data = _file()
    data["claims"][0]["criteria"] = [{"kind": "status", "run": "a", "status": "completed"},
                                     {"kind": "threshold", "run": "a", "metric": "rms_e1", "op": "<", "value": 1.0}]
    claim = ClaimsFile.model_validate(data).claims[0]
    result = evaluate(claim, lambda run, metric, window: np.full(7, 2.0), status_of=lambda run: ("completed", 20.0))
    assert [r.passed for r in result.results] == [True, False] and result.verdict == "not_reproduced"


@pytest.mark.parametrize("note", [None, "Own note."])
def test_a_conditions_variant_keeps_the_claims_own_note_after_its_own(note):
    data = _file()
    data["claims"][0]["under"] = {"alt": "not_reproduced"}
    if note:
        data["claims"][0]["note"] = note
    variant = expand(ClaimsFile.model_validate(data))[1]
    assert variant.note == "Under condition alt: b for a" + (f"\n\n{note}" if note else "")


@pytest.mark.parametrize("window, words", [
    ({"start_fraction": 0.25, "end_fraction": 0.5}, "t in [25 %, 50 %] of the run"),
    ({"start_fraction": 0.5}, "t in [50 %, end] of the run"),
    ({"end_fraction": 0.75}, "t in [1 s, 75 %] of the run"),
    ({"start_fraction": 0.5, "end": 9.0}, "t in [50 %, 9 s] of the run"),
])
def test_fraction_windows_in_words_before_the_duration_is_known(window, words):
    assert Window.model_validate(window).text() == words


def test_fraction_windows_in_seconds_once_the_duration_is_known():
    assert Window.model_validate({"start_fraction": 0.25, "end_fraction": 0.5}).text(8.0) == "t in [2, 4] s"
    assert Window.model_validate({"start": 1.5}).text() == "t in [1.5, end] s"


def test_an_ordering_without_a_factor_means_plainly_lower():
    """factor defaults to 1: lower < 1 x higher."""
    data = _file()
    data["claims"][0]["criteria"] = [{"kind": "ordering", "lower": "a", "higher": "b", "metric": "rms_e1"}]
    claim = ClaimsFile.model_validate(data).claims[0]
    assert claim.criteria[0].factor == 1.0
    values = {"a": np.full(7, 1.0), "b": np.full(7, 1.5)}
    assert evaluate(claim, lambda run, metric, window: values[run]).verdict == "reproduced"
    values = {"a": np.full(7, 1.5), "b": np.full(7, 1.0)}
    assert evaluate(claim, lambda run, metric, window: values[run]).verdict == "not_reproduced"


def test_a_window_from_the_start_of_the_run_says_0_percent():
    assert Window.model_validate({"start_fraction": 0.0, "end_fraction": 0.5}).text() == "t in [0 %, 50 %] of the run"


@pytest.mark.parametrize("short, other", [("a", "b"), ("b", "a")])
def test_a_similar_criterion_names_the_run_whose_arm_lacks_the_joint(short, other):
    data = _file()
    data["claims"][0]["criteria"] = [{"kind": "similar", "runs": ["a", "b"], "metric": "rms_e1", "rel_tol": 0.1,
                                      "joints": [9]}]
    claim = ClaimsFile.model_validate(data).claims[0]
    joints = {short: 7, other: 9}
    with pytest.raises(ScenarioError, match=f"but run '{short}' has 7 joints$"):
        evaluate(claim, lambda run, metric, window: np.ones(joints[run]))


def test_the_claims_yaml_keeps_the_results_order():
    import yaml

    from tvblf_cli.analysis.claims import dump_claims_json, yaml_text

    data = _file()
    data["claims"][0]["criteria"] = data["claims"][0]["criteria"][:1]
    result = evaluate(ClaimsFile.model_validate(data).claims[0], lambda run, metric, window: np.zeros(7))
    doc = dump_claims_json([result])
    assert yaml.safe_load(yaml_text([result])) == doc
    first = doc[0] if isinstance(doc, list) else next(iter(doc.values()))
    loaded = yaml.safe_load(yaml_text([result]))
    loaded_first = loaded[0] if isinstance(loaded, list) else next(iter(loaded.values()))
    assert list(loaded_first) == list(first) and list(first) != sorted(first)
