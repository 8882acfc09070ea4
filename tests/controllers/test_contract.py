"""Every registered law honours the controller interface on the article's Fig. 1 reference at 1 ms."""

from __future__ import annotations

import numpy as np
import pytest

from tvblf_cli.controllers import REGISTRY, pack_controller
from tvblf_cli.logio import read_log
from tvblf_cli.scenario import load_scenario
from tvblf_cli.simulate import run

KINDS = sorted(REGISTRY)


def test_kind_ids_are_unique_and_configs_name_their_kind():
    ids = [entry.kind_id for entry in REGISTRY.values()]
    assert len(set(ids)) == len(ids)
    for kind, entry in REGISTRY.items():
        assert entry.config().kind == kind  # the defaults alone are a valid config


@pytest.mark.parametrize("kind", KINDS)
def test_pack_gives_the_loops_array_types(kind):
    packed = pack_controller(REGISTRY[kind].config(), n=7)
    assert packed.kind_id == REGISTRY[kind].kind_id
    assert packed.params.dtype == np.float64 and packed.params.ndim == 2 and packed.params.shape[1] == 7
    assert packed.matrix.dtype == np.float64 and packed.matrix.ndim == 2
    assert packed.iparams.dtype == np.int64 and packed.iparams.ndim == 1
    assert packed.state0.dtype == np.float64 and packed.state0.ndim == 2
    assert len(packed.aux_names) == len(packed.aux_units)
    assert packed.needs_model == ("model" in packed.attrs)


@pytest.mark.parametrize("kind", KINDS)
def test_runs_the_fig1_reference_to_completion_bit_identically(kind, tmp_path, write_scenario):
    """20 s of sin t on every joint at 1 ms, twice: finite (T, 7) torques, a real law (not the dispatcher's
    zero fallback), tracking within 0.05 rad after 1 s, and the same log bit for bit."""
    path = write_scenario({"duration": 20.0, "controller": {"kind": kind}}, name=f"contract_{kind}.yaml")
    logs = []
    for i in range(2):
        out = tmp_path / f"r{i}"
        logs.append(read_log(run(load_scenario(path), out).path))
    a, b = logs
    assert a.status == "completed" and a.controller == kind
    tau = a["control/tau"]
    assert tau.shape == (20000, 7) and np.all(np.isfinite(tau))
    assert np.abs(tau).max() > 0.1
    late = a.time >= 1.0
    # every law here tracks sin t to a few mrad or better; 0.05 rad would already be a broken law
    assert np.abs(a["state/q"] - a["reference/q"])[late].max() < 0.05
    nhat = a["estimate/n_hat"]
    assert np.all(np.isfinite(nhat)) or np.all(np.isnan(nhat))
    packed = pack_controller(REGISTRY[kind].config(), n=7)
    for name in packed.aux_names:
        assert a[f"controller/{name}"].shape == (20000, 7)
    for name in a.data:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)
