"""`tvblf model ARM --along SCENARIO`: M(q)'s diagonal along the reference (MuJoCo, cross-checked against Pinocchio
at the same states), the suggested W̄ and the search ranges it prints."""

from __future__ import annotations

import numpy as np
import pytest

from tests.conftest import EXAMPLES, PAPER, main_in_process
from tvblf_cli.experiments.tune.inertia import ARTICLE_VELOCITY_PER_WBAR, inertia_along, suggestions
from tvblf_cli.scenario import load_scenario

FIG1 = PAPER / "fig1_tracking.yaml"


@pytest.fixture(scope="module")
def found():
    return inertia_along(load_scenario(FIG1, ["duration=6.3"]), samples=64)


def test_the_diagonal_agrees_with_pinocchio_and_moves_with_the_pose(found):
    assert found.pinocchio_error is not None and found.pinocchio_error < 1e-9
    assert found.diag.shape == (64, 7) and np.all(found.diag > 0)
    # joint 7's inertia about its own axis does not depend on the pose; joint 1's does (the arm swings about it)
    assert np.ptp(found.diag[:, 6]) < 1e-12 * found.diag[0, 6]
    assert np.ptp(found.diag[:, 0]) > 0.1 * found.diag[:, 0].mean()


def test_the_diagonal_at_a_sample_is_mujocos_mass_matrix_there(found):
    """Independent of the sampling loop: one state set by hand, q = sin t at the 10th sample time."""
    import mujoco

    from tvblf_cli.robots import build_mujoco

    loaded = load_scenario(FIG1)
    m, d = build_mujoco(loaded.scenario.robot, loaded.scenario.simulation, arm=loaded.arm)
    d.qpos[:7] = np.sin(found.times[10])
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    np.testing.assert_allclose(found.diag[10], np.diag(M)[:7], rtol=1e-13)


def test_suggested_w_bar_is_the_mean_to_two_digits_and_the_ranges_scale_with_it(found):
    w = found.suggested_w_bar
    mean = found.diag.mean(axis=0)
    assert all(abs(a - b) <= 0.05 * b for a, b in zip(w, mean))
    ranges = dict(suggestions([2.0] * 7))
    funnel = dict(ranges["funnel"])["controller.gain"]
    assert f"{2.0 * ARTICLE_VELOCITY_PER_WBAR:.4g}" in funnel
    # every suggested range parses in the tune file's grammar
    from tvblf_cli.experiments.tune.spec import parse_dimension

    for law, entries in suggestions(w):
        for key, text in entries:
            dim = parse_dimension(key, text.strip('"'), law)
            assert dim.low < dim.high


def test_the_cli_prints_the_table_and_a_bad_scenario_is_one_line(monkeypatch, capsys, tmp_path):
    from tvblf_cli.cli import app
    from typer.testing import CliRunner

    res = CliRunner().invoke(app, ["model", "iiwa14", "--along", str(FIG1)])
    assert res.exit_code == 0, res.output
    assert "M(q) diagonal along the reference" in res.output and "suggested W̄" in res.output
    assert "funnel:" in res.output and "MuJoCo and Pinocchio agree on the diagonal" in res.output
    code, err = main_in_process(monkeypatch, capsys, "model", "iiwa14", "--along", tmp_path / "none.yaml")
    assert code == 2 and len(err.strip().splitlines()) == 1


def test_validate_prints_the_same_table_as_yaml_comments():
    """`tvblf validate` shares the table with `tvblf model --along`: the same lines, each a YAML comment, so its
    output stays a scenario that loads."""
    import yaml
    from typer.testing import CliRunner

    from tvblf_cli.cli import app

    planar = EXAMPLES / "arms" / "planar2_tvblf_nn.yaml"
    val = CliRunner().invoke(app, ["validate", str(planar)])
    assert val.exit_code == 0, val.output
    model = CliRunner().invoke(app, ["model", "planar2", "--along", str(planar)])
    assert model.exit_code == 0, model.output
    table = model.output[model.output.index("M(q) diagonal along the reference"):].strip().splitlines()
    assert len(table) > 10 and "suggested W̄" in model.output
    lines = val.output.splitlines()
    start = lines.index(f"# {table[0]}")
    assert lines[start:start + len(table)] == [f"# {line}".rstrip() for line in table]
    assert yaml.safe_load(val.output)["robot"]["model"] == "planar2"


def test_every_example_tune_file_is_valid_and_each_built_in_law_has_one():
    """scenarios/examples/tune/: one per built-in law, each loading (every condition at both ends of every range);
    the tuned study's four files too, on one budget, sampler, objective and constraints."""
    from tests.conftest import EXAMPLES, ROOT
    from tvblf_cli.experiments.tune import load_tune_file

    files = sorted((EXAMPLES / "tune").glob("*.yaml"))
    kinds = {load_scenario(load_tune_file(f, quick=True).conditions[0].path).scenario.controller.kind for f in files}
    # every law the registry ships (a law added later fails here until it has its example)
    from tvblf_cli.laws import registry

    assert set(registry.kinds()) <= kinds, sorted(set(registry.kinds()) - kinds)
    assert {f.stem for f in files} >= set(registry.kinds())
    folder = ROOT / "scenarios" / "constrained" / "tuned"
    for prefix, count in (("tune_", 4), ("tune_c3_", 2)):
        study = [load_tune_file(f) for f in sorted(folder.glob(f"{prefix}*.yaml"))
                 if prefix == "tune_c3_" or not f.name.startswith("tune_c3_")]
        assert len(study) == count
        policy = {(s.trials, s.batch, s.sampler, s.seed, s.startup, s.objective, s.constraints, len(s.conditions))
                  for s in study}
        assert len(policy) == 1, prefix


def test_the_tuned_study_claims_file_loads_and_every_run_is_valid():
    """scenarios/constrained/tuned/claims.yaml: the schema of claims files, every run's scenario valid, and each
    tuned run is its law's tuned method over a condition of the study."""
    from tests.conftest import ROOT
    from tvblf_cli.analysis.claims import expand, load_claims

    folder = ROOT / "scenarios" / "constrained" / "tuned"
    spec = load_claims(folder / "claims.yaml")
    assert any(c.id.endswith(".tuned") for c in expand(spec))
    for name, run in spec.runs.items():
        loaded = load_scenario(folder / run.scenario)
        if name.startswith("tuned_"):
            law = name.rsplit("_", 1)[-1] if not name.endswith("tvblf_nn") else "tvblf_nn"
            assert loaded.scenario.controller.kind == law
