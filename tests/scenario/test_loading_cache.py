"""A parsed scenario file is reused only for the very same text (scenario/loading._parse_cached): a tune or sweep
plans hundreds of runs from one file, but an edit between two loads is always seen and no caller shares state."""

from __future__ import annotations

import pytest
import yaml

from tvblf_cli.errors import ScenarioError
from tvblf_cli.scenario import load_scenario
from tvblf_cli.scenario.schema import dump_yaml
from tests.conftest import PAPER

BASE = PAPER / "fig1_tracking.yaml"


def _write(path, duration):
    path.write_text(f"extends: {BASE}\nname: cached\nduration: {duration}\n")


def test_an_edit_of_the_same_size_between_two_loads_is_seen(tmp_path):
    f = tmp_path / "s.yaml"
    _write(f, 1.5)
    assert load_scenario(f).scenario.duration == 1.5
    _write(f, 2.5)  # same length, written within the file system's time-stamp granularity
    assert load_scenario(f).scenario.duration == 2.5


def test_changing_a_loaded_scenario_does_not_reach_the_next_load(tmp_path):
    f = tmp_path / "s.yaml"
    _write(f, 1.5)
    first = load_scenario(f, ["controller.k1=7"])
    second = load_scenario(f)
    assert first.scenario.controller.k1 != second.scenario.controller.k1
    assert load_scenario(f).resolved_yaml() == second.resolved_yaml()


def test_a_broken_file_fails_every_time_not_only_the_first(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text("name: [unclosed\n")
    for _ in range(2):
        with pytest.raises(ScenarioError, match="YAML syntax error"):
            load_scenario(f)


def test_the_resolved_text_is_what_the_pure_python_dumper_writes():
    """dump_yaml uses libyaml's emitter where present; its text must be PyYAML's own (logs carry it)."""
    loaded = load_scenario(BASE)
    data = loaded.scenario.model_dump(mode="json")
    assert dump_yaml(loaded.scenario) == yaml.safe_dump(data, sort_keys=False, allow_unicode=True)
