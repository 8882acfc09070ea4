"""Scenario loading: presets, overrides, and one precise line for every kind of bad input."""

from __future__ import annotations

import pytest
import yaml

from tvblf_cli.errors import ScenarioError
from tvblf_cli.scenario import Scenario, apply_overrides, deep_merge, load_scenario, load_scenario_text
from tests.conftest import EXAMPLES, PAPER, ROOT


def test_every_shipped_scenario_loads():
    """Every YAML under scenarios/ is a valid scenario, sweep, tune or claims file (each kind loads with its own
    reader; presets that scenarios extend live under configs/)."""
    from tvblf_cli.analysis.claims import load_claims
    from tvblf_cli.experiments.sweep import is_sweep_file, load_sweep_file
    from tvblf_cli.experiments.tune.spec import load_tune_file

    files = sorted((ROOT / "scenarios").rglob("*.yaml"))
    assert files
    n_scenarios = 0
    for path in files:
        if path.name == "claims.yaml":
            load_claims(path)
        elif "space" in (yaml.safe_load(path.read_text()) or {}):  # a tune file (docs/tuning.md)
            load_tune_file(path)
        elif is_sweep_file(path):
            load_sweep_file(path)
        else:
            loaded = load_scenario(path)
            assert loaded.scenario.name == path.stem, path
            n_scenarios += 1
    assert n_scenarios >= 10


def test_article_defaults_are_the_printed_values():
    s = load_scenario(PAPER / "fig1_tracking.yaml").scenario
    c = s.controller
    assert c.w_bar == [100.0, 250.0, 80.0, 10.0, 5.0, 5.0, 5.0]
    assert (c.k1, c.beta, c.k2, c.p, c.k3, c.lam) == (4.0, 0.5, 30.0, 2, 0.5, 5.0)
    assert c.rbf.centers[0] == [-1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.5]
    assert (c.rbf.width, c.rbf.gamma, c.rbf.sigma) == (0.4, 5.0, 0.01)
    assert s.envelope.lower.scale == 0.2 and s.envelope.upper.offset == 3.14
    assert s.duration == 20.0 and s.simulation.timestep == 0.001


def test_resolved_yaml_round_trips():
    loaded = load_scenario(PAPER / "fig1_tracking.yaml", ["controller.k2=12.5"])
    again = load_scenario_text(loaded.resolved_yaml())
    assert again == loaded.scenario and again.controller.k2 == 12.5


def test_overrides_reach_nested_fields_and_lists():
    data = {"a": {"b": 1}, "l": [{"x": 1}, {"x": 2}]}
    apply_overrides(data, ["a.b=3", "l.1.x=[1, 2]", "new.deep=yes"])
    assert data == {"a": {"b": 3}, "l": [{"x": 1}, {"x": [1, 2]}], "new": {"deep": True}}


def test_extends_merges_mappings_and_replaces_other_kinds():
    base = {"envelope": {"kind": "affine", "lower": {"scale": 1}}, "controller": {"k1": 1, "k2": 2}}
    top = {"envelope": {"kind": "funnel", "below": {}}, "controller": {"k2": 5}}
    merged = deep_merge(base, top)
    assert merged["envelope"] == {"kind": "funnel", "below": {}}
    assert merged["controller"] == {"k1": 1, "k2": 5}


def test_funnel_example_switches_envelope_kind():
    s = load_scenario(EXAMPLES / "tight_funnel.yaml").scenario
    assert s.envelope.kind == "funnel" and s.envelope.below.final == 0.005


BAD = [
    ({"controller": {"kind": "tvblf_nn", "k22": 3}}, "controller.k22: unknown key; did you mean 'k2'?"),
    ({"controller": {"kind": "tvblf_nn", "k2": "fast"}}, "controller.k2: expected one number or a list of numbers"),
    ({"controller": {"kind": "tvblf_nn", "w_bar": [1, 2, 3]}}, "controller.w_bar: has 3 values; iiwa14 has 7 joints (joint1, joint2, joint3, joint4, joint5, joint6, joint7)"),
    ({"controller": {"kind": "tvblf_nn", "k1": -1}}, "controller.k1: every value must be > 0"),
    ({"controller": {"kind": "tvblf_nn", "rbf": {"centers": [[0, 1]] * 2}}}, "centers has 2 rows but inputs names 3"),
    ({"controller": {"kind": "nope"}}, "controller.kind: unknown kind 'nope'"),
    ({"duration": -1}, "duration: Input should be greater than 0"),
    ({"simulation": {"control_period": 0.0015}}, "must be a whole multiple of timestep"),
    ({"robot": {"armature": "lots"}}, "robot.armature"),
    ({"name": "has space"}, "name: String should match pattern"),
]


@pytest.mark.parametrize("patch, expected", BAD, ids=[b[1][:40] for b in BAD])
def test_bad_fields_name_the_field(write_scenario, patch, expected):
    body = deep_merge({"duration": 1.0, "controller": {"kind": "tvblf_nn"}}, patch)
    path = write_scenario(body, extends_article=False)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    message = str(info.value)
    assert str(path) in message and expected in message
    assert "\n" not in message


def test_missing_required_field(write_scenario):
    path = write_scenario({"duration": 1.0}, extends_article=False)
    with pytest.raises(ScenarioError, match="controller: required field is missing"):
        load_scenario(path)


@pytest.mark.parametrize("text, expected", [
    ("name: [unclosed\n", "line 2, column 1: YAML syntax error"),
    ("", "empty file"),
    ("- a\n- b\n", "top level is a list"),
    ("!!python/object/apply:os.system ['echo hi']\n", "tag not allowed"),
])
def test_bad_files(tmp_path, text, expected):
    p = tmp_path / "bad.yaml"
    p.write_text(text)
    with pytest.raises(ScenarioError, match=expected):
        load_scenario(p)


def test_binary_and_non_utf8_files(tmp_path):
    p = tmp_path / "bin.yaml"
    p.write_bytes(b"\x00\x01\x02")
    with pytest.raises(ScenarioError, match="binary"):
        load_scenario(p)
    p.write_bytes("name: caf\xe9\n".encode("latin-1"))
    with pytest.raises(ScenarioError, match="not UTF-8"):
        load_scenario(p)


def test_missing_file_and_missing_extends(tmp_path):
    with pytest.raises(ScenarioError, match="no such file"):
        load_scenario(tmp_path / "nothing.yaml")
    p = tmp_path / "a.yaml"
    p.write_text("extends: nowhere.yaml\nname: a\n")
    with pytest.raises(ScenarioError, match="extends: 'nowhere.yaml' not found"):
        load_scenario(p)


def test_extends_cycle(tmp_path):
    (tmp_path / "a.yaml").write_text("extends: b.yaml\nname: a\n")
    (tmp_path / "b.yaml").write_text("extends: a.yaml\n")
    with pytest.raises(ScenarioError, match="cycle"):
        load_scenario(tmp_path / "a.yaml")


def test_bad_overrides(tmp_path):
    with pytest.raises(ScenarioError, match="expected key.path=value"):
        load_scenario(PAPER / "fig1_tracking.yaml", ["duration"])
    with pytest.raises(ScenarioError, match="is not valid YAML"):
        load_scenario(PAPER / "fig1_tracking.yaml", ["duration=[1,"])
    with pytest.raises(ScenarioError, match="unknown key"):
        load_scenario(PAPER / "fig1_tracking.yaml", ["controller.nonsense=1"])


def test_schema_is_json_serialisable():
    import json

    from tvblf_cli.scenario import json_schema

    text = json.dumps(json_schema())
    assert "tvblf_nn" in text and "extends" in text
    assert Scenario.model_fields["controller"].is_required()
    assert yaml.safe_load(text)
