"""Generated network layouts (laws/rbf_layouts.py): each layout against its closed form, the width rule against the
geometry, the printed layout's symmetry, and their placement and wording in a scenario."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from tests.conftest import PAPER, main_in_process
from tvblf_cli.errors import ScenarioError
from tvblf_cli.laws import rbf_layouts as L
from tvblf_cli.laws.builtin.tvblf_nn import TvblfNnConfig, prepare
from tvblf_cli.laws.rbf import ARTICLE_CENTERS, RbfSpec
from tvblf_cli.scenario import load_scenario
from tvblf_cli.tasks import reference

FIG1 = PAPER / "fig1_tracking.yaml"


def _net(overrides: list[str]) -> RbfSpec:
    return load_scenario(FIG1, overrides).scenario.controller.rbf


def test_the_article_layout_is_unchanged_by_default():
    net = RbfSpec()
    np.testing.assert_array_equal(net.centers_matrix(), np.array(ARTICLE_CENTERS))
    assert net.width_value() == 0.4
    assert load_scenario(FIG1).scenario.controller.rbf.centers == ARTICLE_CENTERS  # written out, not generated


def test_orbit_of_sin_t_is_the_unit_circle_at_equal_phases():
    net = _net(["controller.rbf.centers={kind: orbit, nodes: 16}", "controller.rbf.inputs=[q, dq, ddq, e1, alpha]"])
    phase = 2 * np.pi * np.arange(16) / 16
    X = net.centers_matrix()
    np.testing.assert_allclose(X[0], np.sin(phase), atol=1e-15)     # q on the reference: sin t
    np.testing.assert_allclose(X[1], np.cos(phase), atol=1e-15)     # dq: cos t
    np.testing.assert_allclose(X[2], -np.sin(phase), atol=1e-15)    # ddq: -sin t
    np.testing.assert_array_equal(X[3], 0.0)                        # e1 vanishes on the reference
    np.testing.assert_allclose(X[4], np.cos(phase), atol=1e-15)     # alpha = dq_d there


def test_orbit_follows_amplitude_and_frequency_over_one_period():
    # q_d = 0.5 sin(2 t + 0.3) + 0.1: period pi; the nodes at t_k = k pi / 5.
    net = _net(["trajectory={kind: sinusoid, amplitude: 0.5, frequency: 2.0, phase: 0.3, offset: 0.1}",
                "controller.rbf.centers={kind: orbit, nodes: 5}", "controller.rbf.inputs=[q, dq]"])
    t = np.arange(5) * np.pi / 5
    np.testing.assert_allclose(net.centers_matrix(), [0.5 * np.sin(2 * t + 0.3) + 0.1, np.cos(2 * t + 0.3)],
                               atol=1e-15)


def test_orbit_over_the_run_samples_the_duration():
    net = _net(["controller.rbf.centers={kind: orbit, nodes: 4, span: duration}", "controller.rbf.inputs=[q]",
                "duration=2.0"])
    np.testing.assert_allclose(net.centers_matrix(), [np.sin([0.0, 0.5, 1.0, 1.5])], atol=1e-15)


def test_grid_is_the_product_of_the_ranges_first_input_slowest():
    X = L.grid_centers(L.GridLayout(ranges=[[-1.0, 1.0], [0.0, 4.0]], nodes=[3, 5]))
    assert X.shape == (2, 15)
    np.testing.assert_array_equal(X[0], np.repeat([-1.0, 0.0, 1.0], 5))
    np.testing.assert_array_equal(X[1], np.tile([0.0, 1.0, 2.0, 3.0, 4.0], 3))
    assert L.grid_centers(L.GridLayout(ranges=[[0.0, 1.0]] * 3, nodes=4)).shape == (3, 64)


def test_random_layout_is_seeded_and_inside_its_ranges():
    spec = {"ranges": [[-1.0, 1.0], [2.0, 3.0]], "nodes": 200}
    a = L.random_centers(L.RandomLayout(**spec, seed=7))
    np.testing.assert_array_equal(a, L.random_centers(L.RandomLayout(**spec, seed=7)))
    assert not np.array_equal(a, L.random_centers(L.RandomLayout(**spec, seed=8)))
    assert a[0].min() >= -1 and a[0].max() < 1 and a[1].min() >= 2 and a[1].max() < 3
    # 200 uniform draws: each mean within 4 standard errors of the range's middle (fails for a wrong scaling)
    assert abs(a[0].mean()) < 4 * 2 / np.sqrt(12 * 200) and abs(a[1].mean() - 2.5) < 4 / np.sqrt(12 * 200)


def test_spacing_rule_is_the_nearest_neighbour_distance():
    circle = np.array([np.sin(2 * np.pi * np.arange(16) / 16), np.cos(2 * np.pi * np.arange(16) / 16)])
    assert L.nearest_spacing(circle) == pytest.approx(2 * np.sin(np.pi / 16), rel=1e-12)  # chord of 1/16 turn
    grid = L.grid_centers(L.GridLayout(ranges=[[0.0, 3.0], [0.0, 1.0]], nodes=[4, 3]))
    assert L.nearest_spacing(grid) == pytest.approx(0.5)  # the finer of the two steps (1 and 0.5)
    net = _net(["controller.rbf.centers={kind: orbit, nodes: 16}", "controller.rbf.inputs=[q, dq]",
                "controller.rbf.width={rule: spacing, factor: 0.5}"])
    assert net.width_value() == pytest.approx(np.sin(np.pi / 16), rel=1e-12)


def test_printed_centres_see_the_reference_symmetrically_and_faintly():
    """All printed centres lie on x1 = x2 = x3: along (sin t, cos t, -sin t) each activation depends on t only through
    sin^2 t and cos t, so it is even about t = 0 (docs/paper.md: why the printed network is inert)."""

    def sample(times):
        return np.sin(times)[:, None], np.cos(times)[:, None], -np.sin(times)[:, None]

    t = np.linspace(0.1, 3.0, 30)
    X = np.array(ARTICLE_CENTERS)
    h_plus = L.activations_along(X, 0.4, ["q", "dq", "ddq"], sample, t)
    h_minus = L.activations_along(X, 0.4, ["q", "dq", "ddq"], sample, -t)
    np.testing.assert_allclose(h_plus, h_minus, rtol=1e-12)
    h = L.activations_along(X, 0.4, ["q", "dq", "ddq"], sample, np.linspace(0, 2 * np.pi, 2000))
    # closed form of the nearest approach: |x - c|^2 >= 2/3 at the best a (derivation notes 3(g): at most 0.096
    # for the printed nodes), so no node sees more than exp(-(2/3)/(2 * 0.16)) = 0.125
    assert h.max() <= np.exp(-(2 / 3) / 0.32) + 1e-12
    assert 0.09 < h.max() < 0.1


def test_reference_period():
    assert reference.period(reference.SinusoidSpec()) == pytest.approx(2 * np.pi)
    assert reference.period(reference.SinusoidSpec(frequency=4.0)) == pytest.approx(np.pi / 2)
    assert reference.period(reference.SinusoidSpec(frequency=[1.0] * 6 + [2.0])) is None
    # a joint that does not move does not spoil the period of the others
    assert reference.period(reference.SinusoidSpec(frequency=[1.0] * 6 + [2.0],
                                                   amplitude=[1.0] * 6 + [0.0])) == pytest.approx(2 * np.pi)
    assert reference.period(reference.SinusoidSpec(amplitude=0.0)) is None


def test_an_orbit_network_built_without_a_scenario_says_so():
    cfg = TvblfNnConfig.model_validate({"rbf": {"centers": {"kind": "orbit", "nodes": 8}, "inputs": ["q", "dq"]}})
    with pytest.raises(ScenarioError, match="orbit layout is placed from the scenario's trajectory"):
        prepare(cfg, 7)


def test_validate_prints_the_resolved_network_as_yaml_comments(run_cli):
    res = run_cli("validate", FIG1, "controller.rbf.centers={kind: orbit, nodes: 8}", "controller.rbf.inputs=[q, dq]",
                  "controller.rbf.width={rule: spacing}")
    assert res.returncode == 0, res.stderr
    comments = [line[2:] for line in res.stdout.splitlines() if line.startswith("# ")]
    comments = comments[next(i for i, c in enumerate(comments) if c.startswith("controller.rbf resolved")):]
    assert comments[0].startswith("controller.rbf resolved: 8 nodes on inputs [q, dq], width 0.765367")  # 2 sin(pi/8)
    rows = yaml.safe_load("\n".join(comments[1:4]))["centers"]
    np.testing.assert_allclose(rows, [np.sin(np.arange(8) * np.pi / 4), np.cos(np.arange(8) * np.pi / 4)], atol=1e-6)
    assert comments[4].startswith("along the reference (one period): largest activation 1;")
    # the output is still the resolved scenario: YAML that loads (comments ignored) and keeps the layout as written
    assert yaml.safe_load(res.stdout)["controller"]["rbf"]["centers"] == {"kind": "orbit", "nodes": 8, "span": "period"}


@pytest.mark.parametrize("overrides, expected", [
    (["controller.rbf.centers={kind: orbit, nodes: 4}", "trajectory.frequency=[1,1,1,1,1,1,2]"],
     "controller: rbf.centers: kind orbit with span: period needs a periodic reference"),
    (["controller.rbf.centers={kind: orbit, nodes: 4, span: duration}", "trajectory.frequency=[1,1,1,1,1,1,2]"],
     "controller: rbf.centers: kind orbit: the joints' references differ"),
    (["controller.rbf.centers={kind: grid, nodes: 3, ranges: [[0, 1]]}"],
     "controller.rbf: centers: the layout has 1 ranges but inputs names 3 signals"),
    (["controller.rbf.centers={kind: blob}"], "controller.rbf.centers.kind: unknown kind 'blob' (allowed: grid, orbit, random)"),
    (["controller.rbf.centers={kind: grid, nodes: 3}"], "controller.rbf.centers.ranges: required field is missing"),
    (["controller.rbf.centers={kind: grid, nodes: 100, ranges: [[0, 1], [0, 1], [0, 1]]}"],
     "the grid has 1000000 nodes; at most 4096 are allowed"),
    (["controller.rbf.width={rule: spacing, factor: 0}"], "controller.rbf.width.factor: Input should be greater than 0"),
    (["controller.rbf.centers={kind: orbit, nodes: 1}", "controller.rbf.width={rule: spacing}"],
     "controller: rbf.width: rule spacing needs at least two nodes"),
])
def test_bad_layouts_are_one_line_errors(monkeypatch, capsys, overrides, expected):
    code, err = main_in_process(monkeypatch, capsys, "validate", FIG1, *overrides)
    assert code == 2
    assert expected in err and err.count("\n") == 1 and "Traceback" not in err


def test_logged_largest_activation_matches_the_geometry(tmp_path):
    """On the orbit layout the state is never farther than 2 sin(pi/32) from a node: h_max >= exp(-0.126) =
    0.881 (width = spacing); the printed layout never exceeds its closed-form 0.125 (a state within mrad of the
    reference cannot change either by more than ~1e-3)."""
    from tests.conftest import ROOT
    from tvblf_cli.logs import read_log
    from tvblf_cli.sim.driver import run

    designed = run(load_scenario(ROOT / "scenarios" / "learning" / "designed.yaml", ["duration=1"]), tmp_path)
    h = read_log(designed.path)["controller/h_max"]
    # the orbit point midway between two nodes (1/16 turn apart) is 2 sin(pi/32) from each; width 2 sin(pi/16)
    floor = np.exp(-(2 * np.sin(np.pi / 32)) ** 2 / (2 * (2 * np.sin(np.pi / 16)) ** 2))
    assert floor == pytest.approx(0.8814, abs=1e-4)
    assert h.min() >= floor - 1e-3 and h.max() <= 1.0
    printed = run(load_scenario(FIG1, ["duration=1"]), tmp_path)
    assert read_log(printed.path)["controller/h_max"].max() <= np.exp(-(2 / 3) / 0.32) + 1e-3


@pytest.mark.parametrize("layout, build", [
    ({"kind": "grid", "ranges": [[-1.0, 1.0], [0.0, 2.0]], "nodes": [3, 2]}, "grid_centers"),
    ({"kind": "random", "ranges": [[-1.0, 1.0], [0.0, 2.0]], "nodes": 6, "seed": 4}, "random_centers"),
], ids=["grid", "random"])
def test_a_network_spec_places_its_centres_by_its_layout(layout, build):
    """The `centers:` of a network spec, grid or random, become exactly that layout's centres."""
    from tvblf_cli.laws.rbf import RbfSpec

    spec = RbfSpec.model_validate({"centers": layout, "inputs": ["q", "dq"], "width": 0.5})
    model = L.GridLayout if layout["kind"] == "grid" else L.RandomLayout
    np.testing.assert_array_equal(spec.centers_matrix(), getattr(L, build)(model(**layout)))
