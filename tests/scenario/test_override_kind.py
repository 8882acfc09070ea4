"""A changed ``kind`` on the command line replaces its mapping as in a file (docs/scenarios.md, ``extends``), and an
error in a preset's key names the preset whose value the scenario has (issue 29)."""

from __future__ import annotations

import pytest

from tests.conftest import PAPER, ROOT, cli_in_process
from tvblf_cli.laws import registry
from tvblf_cli.scenario import load_scenario

FIG1 = PAPER / "fig1_tracking.yaml"
BIND_PPC = ROOT / "scenarios" / "constrained" / "runs" / "bind_ppc.yaml"


def test_a_changed_kind_gives_that_law_with_its_defaults():
    """fig1's preset sets tvblf_nn keys (w_bar, beta, rbf ...): they used to be refused under ppc."""
    controller = load_scenario(FIG1, ["controller.kind=ppc"]).scenario.controller
    defaults = registry.config_model("ppc").model_validate({"kind": "ppc"})
    assert controller.model_dump() == defaults.model_dump()


@pytest.mark.parametrize("order", [("controller.k1=0.5", "controller.kind=ppc"),
                                   ("controller.kind=ppc", "controller.k1=0.5")])
def test_keys_set_by_other_overrides_survive_the_kind_change_in_either_order(order):
    controller = load_scenario(FIG1, list(order)).scenario.controller
    assert controller.kind == "ppc" and controller.k1 == 0.5


def test_the_same_kind_keeps_the_presets_keys():
    base = load_scenario(FIG1).scenario.controller
    same = load_scenario(FIG1, ["controller.kind=tvblf_nn"]).scenario.controller
    assert same.model_dump() == base.model_dump()


def test_the_kind_change_runs_through_the_cli(tmp_path, monkeypatch, capsys):
    code, out, err = cli_in_process(monkeypatch, capsys, "validate", FIG1, "controller.kind=smc")
    assert code == 0, err
    assert "kind: smc" in out


def test_an_iiwa_tuned_default_on_another_arm_names_the_preset_it_comes_from(monkeypatch, capsys):
    """bind_ppc extends [conditions/bind.yaml, methods/ppc.yaml]; k2's 7 values come from ppc.yaml, not from the
    article preset that bind.yaml extends (whose tvblf_nn controller ppc.yaml replaces)."""
    code, _, err = cli_in_process(monkeypatch, capsys, "validate", BIND_PPC, "robot.model=planar2")
    assert code == 2
    assert err.strip().splitlines() == [err.strip()]
    assert "configs/constrained/methods/ppc.yaml: controller.k2: has 7 values; planar2 has 2 joints" in err
