"""simulation.stop_outside_envelope: the row sink that sees a joint leave the envelope (known answers on synthetic
rows), and a real run that ends early with status 'stopped', its log kept, against the same run without it."""

from __future__ import annotations

import numpy as np
import pytest

from tests.conftest import PAPER
from tvblf_cli.sim.early_stop import EnvelopeExit


def _views(q, lower, upper, t0=0.0, dt=0.001):
    q = np.asarray(q, dtype=float)
    return {"state/q": q, "envelope/lower": np.full_like(q, lower), "envelope/upper": np.full_like(q, upper),
            "time": t0 + dt * np.arange(len(q))}


def test_an_exit_is_found_at_its_row_and_joint():
    sink = EnvelopeExit(2)
    v = _views([[0.0, 0.0], [0.0, 0.5], [0.0, 2.0], [3.0, 3.0]], -1.0, 1.0)
    sink(v, 0, 4)
    assert sink.exit == (1, pytest.approx(0.002))
    assert "joint 2 left the envelope at t = 0.002 s" in sink.reason()


def test_a_joint_that_starts_outside_is_watched_from_when_it_enters_even_across_chunks():
    sink = EnvelopeExit(1)
    sink(_views([[5.0], [4.0], [0.5]], -1.0, 1.0), 0, 3)  # starts outside, enters at row 2
    assert sink.reason() is None
    sink(_views([[0.2], [1.5]], -1.0, 1.0, t0=0.003), 0, 2)  # leaves in the next chunk, at its second row
    assert sink.exit == (0, pytest.approx(0.004))


def test_a_joint_never_inside_never_stops_the_run():
    sink = EnvelopeExit(1)
    sink(_views([[5.0], [4.0], [3.0]], -1.0, 1.0), 0, 3)
    assert sink.reason() is None


def test_on_the_edge_is_inside():
    sink = EnvelopeExit(1)
    sink(_views([[0.0], [1.0], [-1.0]], -1.0, 1.0), 0, 3)
    assert sink.reason() is None


def test_a_run_that_leaves_the_envelope_stops_early_and_keeps_its_log(tmp_path):
    """The unconstrained law in the binding funnel (scenarios/paper/tight_envelope_nn.yaml) leaves it; with the
    option the run ends at the next chunk boundary, status 'stopped', and its rows equal the full run's rows."""
    from tvblf_cli.logs import read_log
    from tvblf_cli.scenario import load_scenario
    from tvblf_cli.sim.driver import CHUNK_STEPS, run

    base = ["duration=6"]
    full = run(load_scenario(PAPER / "tight_envelope_nn.yaml", base), tmp_path / "full")
    stopped = run(load_scenario(PAPER / "tight_envelope_nn.yaml", [*base, "simulation.stop_outside_envelope=true"]),
                  tmp_path / "stop")
    a, b = read_log(full.path, warn=False), read_log(stopped.path, warn=False)
    margin = np.min(np.minimum(a["state/q"] - a["envelope/lower"], a["envelope/upper"] - a["state/q"]), axis=1)
    first_out = int(np.argmax(margin < 0))
    assert margin[first_out] < 0, "the case must leave the envelope"
    assert stopped.status == "stopped" and b.status == "stopped"
    assert "left the envelope" in b.attrs["status_reason"]
    rows = len(b.time)
    assert first_out < rows <= first_out + CHUNK_STEPS + 1  # ends at the chunk boundary after the exit
    for name in ("state/q", "control/tau"):
        np.testing.assert_array_equal(b[name], a[name][:rows])
