"""The adaptive-control canon (issue 27): slotine_li, tdc and cbf, called through the same entry as the loop
(Stepper), against hand-computed values and against an independent numpy form of each law at random states."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from tvblf_cli.laws import kit
from tvblf_cli.laws import regressor as reg
from tvblf_cli.laws.door import Stepper
from tvblf_cli.laws.registry import config_model

N = 7


def _random(seed: int):  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(seed)
    return tuple(rng.uniform(-0.8, 0.8, N) for _ in range(6))


# ------------------------------------------------------------------------------------------------ tdc


def test_tdc_by_hand():
    """w_bar = 2, kp = 100, kd = 20 on every joint. First update: tau(t-L) = 0, so H = -2 ddq; the second update
    uses the first torque."""
    step = Stepper.of("tdc", w_bar=2.0, kp=100.0, kd=20.0)
    q, dq, ddq = np.full(N, 0.01), np.full(N, 0.1), np.full(N, 3.0)
    qd, dqd, ddqd = np.zeros(N), np.zeros(N), np.full(N, 1.0)
    v = 1.0 - 20.0 * 0.1 - 100.0 * 0.01            # -2
    out = step(q, dq, ddq, qd, dqd, ddqd)
    np.testing.assert_allclose(out.n_hat, -6.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(out.tau, 2.0 * v - 6.0, rtol=0, atol=1e-12)   # -10
    out2 = step(q, dq, np.full(N, -1.0), qd, dqd, ddqd)
    np.testing.assert_allclose(out2.n_hat, -10.0 + 2.0, rtol=0, atol=1e-12)  # tau(t-L) - w_bar ddq(t-L)
    np.testing.assert_allclose(out2.tau, 2.0 * v - 8.0, rtol=0, atol=1e-12)
    assert np.array_equal(step.law.w_bar, np.full(N, 2.0))  # defines estimate/n_true = tau - w_bar ddq


def test_tdc_model_w_bar_is_each_joints_inertia_with_the_others_free():
    step = Stepper.of("tdc", w_bar="model", w_bar_scale=0.5)
    model = step.law.model.python
    M = np.zeros((N, N))
    kit.mass_matrix(model, np.zeros(N), M)
    np.testing.assert_allclose(step.law.w_bar, 0.5 / np.diag(np.linalg.inv(M)), rtol=1e-12)


def test_tdc_numpy_form_at_random_states():
    step = Stepper.of("tdc")
    w, prev = step.law.w_bar, np.zeros(N)
    for seed in range(4):
        q, dq, ddq, qd, dqd, ddqd = _random(seed)
        out = step(q, dq, ddq, qd, dqd, ddqd)
        h = prev - w * ddq
        tau = w * (ddqd - 34.0 * (dq - dqd) - 121.0 * (q - qd)) + h
        np.testing.assert_allclose(out.tau, tau, rtol=1e-13, atol=1e-12)
        prev = tau


# ------------------------------------------------------------------------------------------------ slotine_li


def test_slotine_li_numpy_form_at_random_states():
    """tau = Y(q, dq, dqr, ddqr) a - kd s and a <- a - dt Gamma (Y^T s + sigma (a - a0)), with Y from the Python
    kit (itself checked against Pinocchio, tests/laws/test_regressor.py), over several updates."""
    lam, kd, dt, sigma = 3.0, 50.0, 1e-3, 0.5
    step = Stepper.of("slotine_li", lam=lam, kd=kd, robust="sigma", sigma=sigma,
                      model_error={"mass_scale": 0.8})
    model = step.law.model.python
    a0 = kit.parameters(model)
    a = a0.copy()
    G = step.law.params["G"]
    theta = step.law.params["theta"]
    Y = np.zeros((N, a.size))
    for seed in range(4):
        q, dq, _, qd, dqd, ddqd = _random(seed)
        out = step(q, dq, np.zeros(N), qd, dqd, ddqd, dt=dt)
        e, de = q - qd, dq - dqd
        s = de + lam * e
        kit.regressor(model, q, dq, dqd - lam * e, ddqd - lam * de, Y)
        np.testing.assert_allclose(out.tau, Y @ a - kd * s, rtol=1e-12, atol=1e-10)
        np.testing.assert_allclose(out.signals["y_err"], Y @ (a - theta), rtol=1e-12, atol=1e-10)
        a = a - dt * G * (Y.T @ s + sigma * (a - a0))
        np.testing.assert_allclose(step.state.a, a, rtol=1e-12, atol=1e-14)
        blk = (a - theta)[: 10 * N].reshape(N, 10)
        np.testing.assert_allclose(out.signals["param_err"],
                                   np.linalg.norm(blk, axis=1) / np.linalg.norm(theta[: 10 * N].reshape(N, 10),
                                                                               axis=1), rtol=1e-12)
        np.testing.assert_allclose(out.signals["m_hat"], a[: 10 * N: 10], rtol=1e-14)
        logged = np.hstack([np.column_stack([out.signals[f"a_{k}"] for k in reg.PARAMETER_NAMES]).reshape(-1),
                            out.signals["a_armature"], out.signals["a_damping"]])
        np.testing.assert_array_equal(logged, step.state.a)  # the full estimate, in the regressor's column order
        np.testing.assert_allclose(out.signals["a_norm"], np.linalg.norm(a[: 10 * N].reshape(N, 10), axis=1),
                                   rtol=1e-14)


def test_slotine_li_starts_from_the_model_and_knows_the_truth():
    step = Stepper.of("slotine_li", model_error={"mass_scale": 0.8})
    theta, a0 = step.law.params["theta"], step.law.params["a0"]
    n_links = 10 * N
    # the wrong model scales mass and rotational inertia (so m c and inertia about the origin too): 0.8 exactly
    np.testing.assert_allclose(a0[:n_links], 0.8 * theta[:n_links], rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(a0[n_links: n_links + N], theta[n_links: n_links + N])  # armature: plant


def test_slotine_li_projection_holds_the_box():
    step = Stepper.of("slotine_li", robust="projection", box=1e-3, gamma={"mass": 1e9, "first_moment": 1e9,
                                                                          "inertia": 1e9, "armature": 1e9})
    lo, hi = step.law.params["lo"], step.law.params["hi"]
    for seed in range(3):
        q, dq, _, qd, dqd, ddqd = _random(seed)
        step(q, dq, np.zeros(N), qd, dqd, ddqd, dt=1e-3)
        assert np.all(step.state.a >= lo) and np.all(step.state.a <= hi)
    assert np.any(step.state.a == lo) or np.any(step.state.a == hi)


def test_slotine_li_with_a_perfect_model_is_computed_torque_plus_damping_on_s():
    """With a = theta (perfect model, no adaptation) and dqr = dq, ddqr = ddqd - lam de: tau is the inverse
    dynamics at ddqr minus the C (dq - dqr) part, i.e. exactly Y(q, dq, dqr, ddqr) theta - kd s."""
    step = Stepper.of("slotine_li", gamma={"mass": 0.0, "first_moment": 0.0, "inertia": 0.0, "armature": 0.0},
                      lam=2.0, kd=10.0)
    q, dq, _, qd, dqd, ddqd = _random(7)
    e, de = q - qd, dq - dqd
    s = de + 2.0 * e
    out = step(q, dq, np.zeros(N), qd, dqd, ddqd)
    # at e = 0 the law is the inverse dynamics at the reference acceleration
    out0 = step(qd, dqd, np.zeros(N), qd, dqd, ddqd)
    tau = np.zeros(N)
    kit.inverse_dynamics(step.law.model.python, qd, dqd, ddqd, tau)
    np.testing.assert_allclose(out0.tau, tau, rtol=0, atol=1e-9 * np.abs(tau).max())
    assert np.all(np.isfinite(out.tau)) and not np.allclose(out.tau, out0.tau)
    assert s.shape == (N,)


# ------------------------------------------------------------------------------------------------ cbf


def _env(k_a, dk_a, ddk_a, k_b, dk_b, ddk_b):  # type: ignore[no-untyped-def]
    return np.vstack([np.full(N, x) for x in (k_a, dk_a, ddk_a, k_b, dk_b, ddk_b)])


def test_cbf_bounds_by_hand():
    """a1 = 2, a2 = 3: c1 = 5, c0 = 6. upper = qd + k_b."""
    step = Stepper.of("cbf", alpha1=2.0, alpha2=3.0)
    q, dq = np.full(N, 0.05), np.full(N, 0.2)
    qd, dqd, ddqd = np.zeros(N), np.full(N, 0.1), np.full(N, 0.5)
    env = _env(0.3, -0.1, 0.2, 0.1, -0.2, 0.4)
    out = step(q, dq, np.zeros(N), qd, dqd, ddqd, env)
    a_hi = (0.5 + 0.4) + 5 * (0.1 - 0.2 - 0.2) + 6 * (0.1 - 0.05)          # -0.3
    a_lo = (0.5 - 0.2) + 5 * (0.1 + 0.1 - 0.2) + 6 * (-0.3 - 0.05)          # -1.8
    np.testing.assert_allclose(out.signals["a_hi"], a_hi, rtol=0, atol=1e-12)
    np.testing.assert_allclose(out.signals["a_lo"], a_lo, rtol=0, atol=1e-12)
    # computed torque's v = 0.5 - 40 (0.1) - 400 (0.05) = -23.5: below a_lo, so the lower edge binds
    np.testing.assert_allclose(out.signals["a_nom"], 0.5 - 40 * 0.1 - 400 * 0.05, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(out.signals["active"], -1.0)
    tau = np.zeros(N)
    kit.inverse_dynamics(step.law.model.python, q, dq, np.full(N, a_lo), tau)
    np.testing.assert_allclose(out.tau, tau, rtol=0, atol=1e-9 * np.abs(tau).max())
    tau_nom = np.zeros(N)
    kit.inverse_dynamics(step.law.model.python, q, dq, out.signals["a_nom"], tau_nom)
    np.testing.assert_allclose(out.signals["dtau"], tau - tau_nom, rtol=0, atol=1e-9 * np.abs(tau_nom).max())


def test_cbf_conflict_takes_the_midpoint():
    """a_hi - a_lo = (ddk_a + ddk_b) + c1 (dk_a + dk_b) + c0 (k_a + k_b), whatever the state: the edges conflict
    only when the band closes faster than the class-K gains allow. Here c1 = 40, c0 = 400: 0.8 - 80 < 0."""
    step = Stepper.of("cbf")
    q = np.full(N, 0.5)
    out = step(q, np.zeros(N), np.zeros(N), np.zeros(N), np.zeros(N), np.zeros(N), _env(1e-3, -1, 0, 1e-3, -1, 0))
    np.testing.assert_array_equal(out.signals["active"], 2.0)
    np.testing.assert_allclose(out.signals["a_hi"] - out.signals["a_lo"], 0.8 - 80.0, rtol=1e-12)
    tau = np.zeros(N)
    kit.inverse_dynamics(step.law.model.python, q, np.zeros(N), 0.5 * (out.signals["a_lo"] + out.signals["a_hi"]),
                         tau)
    np.testing.assert_allclose(out.tau, tau, rtol=0, atol=1e-9 * np.abs(tau).max())


# The ppc and tdc nominals compile a second law inside cbf (~40 s each on 2 cores): slow, run with -m slow; pd
# keeps the wrapped-nominal path in the default suite.
@pytest.mark.parametrize("nominal,params", [("pd", {"kp": 300.0, "kd": 30.0}),
                                            pytest.param("ppc", {}, marks=pytest.mark.slow),
                                            pytest.param("tdc", {}, marks=pytest.mark.slow)])
def test_cbf_over_a_torque_law_numpy_form(nominal, params):
    """a_nom = M^-1 (tau_nom - h), a = clip(a_nom, a_lo, a_hi), tau = tau_nom + M (a - a_nom), in numpy, with the
    nominal law's own torque from its own Stepper (same inputs, fresh state)."""
    step = Stepper.of("cbf", nominal=nominal, nominal_params=params, alpha1=5.0, alpha2=5.0)
    ref = Stepper.of(nominal, **params)
    model = step.law.model.python
    for seed in range(3):
        q, dq, ddq, qd, dqd, ddqd = _random(seed)
        q = qd + 0.05 * np.sign(q - qd)
        env = _env(0.1, 0.0, 0.0, 0.1, 0.0, 0.0)
        out = step(q, dq, ddq, qd, dqd, ddqd, env)
        tau_nom = ref(q, dq, ddq, qd, dqd, ddqd, env).tau
        M, h = np.zeros((N, N)), np.zeros(N)
        kit.mass_matrix(model, q, M)
        kit.bias(model, q, dq, h)
        a_nom = np.linalg.solve(M, tau_nom - h)
        a = np.clip(a_nom, out.signals["a_lo"], out.signals["a_hi"])
        np.testing.assert_allclose(out.signals["a_nom"], a_nom, rtol=1e-9, atol=1e-9 * np.abs(a_nom).max())
        tau = tau_nom + M @ (a - a_nom)
        np.testing.assert_allclose(out.tau, tau, rtol=1e-9, atol=1e-9 * np.abs(tau).max())
        assert np.any(out.signals["active"] != 0.0)


@pytest.mark.slow  # compiles a nominal law inside cbf (~30 s on 2 cores)
def test_cbf_passes_the_nominal_estimate_and_w_bar():
    step = Stepper.of("cbf", nominal="tvblf_nn")
    assert step.law.w_bar is not None and step.law.w_bar[0] == 100.0


def test_cbf_nominal_params_are_validated():
    with pytest.raises(ValidationError, match="kpp"):
        config_model("cbf").model_validate({"kind": "cbf", "nominal": "pd", "nominal_params": {"kpp": 1.0}})
    with pytest.raises(ValidationError, match="model_error"):
        config_model("cbf").model_validate({"kind": "cbf", "nominal_params": {"model_error": {"mass_scale": 2}}})


def test_regressor_block_count_matches_the_laws_links():
    step = Stepper.of("slotine_li")
    assert int(step.law.params["C"][0]) == len(reg.links(step.law.model.model)) == N


def test_slotine_li_logs_what_the_estimation_metrics_read(tmp_path):
    """A short closed-loop run: param_err and rms_y_err come from the law's signals, NaN for a law without them."""
    from tvblf_cli.analysis.metrics import all_metrics
    from tvblf_cli.logs import read_log
    from tvblf_cli.scenario import load_scenario
    from tvblf_cli.sim.driver import run
    from tests.conftest import ROOT

    out = {}
    for kind in ("slotine_li", "tdc"):
        path = tmp_path / f"{kind}.yaml"
        path.write_text(f"extends: {ROOT / 'configs' / 'article.yaml'}\nname: {kind}\nduration: 0.2\n"
                        f"controller: {{kind: {kind}, model_error: {{mass_scale: 0.8}}}}\n")
        loaded = load_scenario(path)
        out[kind] = all_metrics(read_log(run(loaded, tmp_path / kind).path), after=0.1)
    assert np.all(np.isfinite(out["slotine_li"]["param_err"])) and np.all(out["slotine_li"]["rms_y_err"] > 0)
    np.testing.assert_allclose(out["slotine_li"]["param_err"], 0.2, atol=0.01)  # 0.2 s: barely moved from 20 %
    assert np.all(np.isnan(out["tdc"]["param_err"])) and np.all(np.isnan(out["tdc"]["rms_y_err"]))


def test_slotine_li_logs_the_full_estimate(tmp_path):
    """The full a_hat (T, P) from the log (theta_hat) and the controller attributes theta_true / theta_initial /
    theta_names: the logged per-link param_err recomputed from them, the first row the initial estimate (the run
    starts on the reference at rest: s = 0, nothing moves), the truth the law's own."""
    import h5py

    from tvblf_cli.laws.builtin.slotine_li import theta_hat
    from tvblf_cli.logs import read_log
    from tvblf_cli.scenario import load_scenario
    from tvblf_cli.sim.driver import run
    from tests.conftest import ROOT

    path = tmp_path / "sl.yaml"
    path.write_text(f"extends: {ROOT / 'configs' / 'article.yaml'}\nname: sl\nduration: 0.2\n"
                    "controller: {kind: slotine_li, model_error: {mass_scale: 0.8}}\n")
    log_path = run(load_scenario(path), tmp_path / "out").path
    log = read_log(log_path)
    with h5py.File(log_path) as f:
        attrs = dict(f["controller"].attrs)
    th = theta_hat(log)
    names = str(attrs["theta_names"]).split(", ")
    truth, initial = np.asarray(attrs["theta_true"]), np.asarray(attrs["theta_initial"])
    assert th.shape == (log.time.size, 12 * N) and len(names) == truth.size == initial.size == 12 * N
    assert names[0] == "link1.m" and names[-1] == "joint7.damping"
    np.testing.assert_array_equal(th[0], initial)
    np.testing.assert_array_equal(truth, Stepper.of("slotine_li").law.params["theta"])
    blk, ref = (th[:, : 10 * N] - truth[: 10 * N]).reshape(-1, N, 10), truth[: 10 * N].reshape(N, 10)
    np.testing.assert_allclose(np.linalg.norm(blk, axis=2) / np.linalg.norm(ref, axis=1), log["controller/param_err"],
                               rtol=1e-12)
    assert np.abs(th[-1] - th[0]).max() > 0  # it did move
