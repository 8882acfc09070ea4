"""Property tests (hypothesis): the loader's error contract, and the analytic pieces of the law on random inputs.

Each property runs a modest number of examples (the suite must stay fast on 2 cores); hypothesis's example
database is off so that nothing is written into the work tree.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np
import yaml
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st

from tvblf_cli.laws.builtin.tvblf_nn import barrier_term
from tvblf_cli.tasks.envelope import AffineEnvelope, FunnelEnvelope
from tvblf_cli.tasks.envelope import sample as envelope_sample
from tvblf_cli.errors import TvblfError
from tvblf_cli.tasks.reference import SinusoidSpec
from tvblf_cli.tasks.reference import sample as reference_sample
from tvblf_cli.scenario import load_scenario, scenario_from_mapping
from tests.conftest import PAPER, ROOT

EPS = np.finfo(float).eps
TINY = np.finfo(float).smallest_subnormal
FAST = settings(max_examples=60, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])

# ------------------------------------------------------------------------------------------------------------------
# The loader raises nothing but TvblfError (a ScenarioError with one line) on any input

_WORDS = ["name", "duration", "controller", "kind", "tvblf_nn", "nn", "pd", "k1", "k2", "w_bar", "rbf", "centers",
          "inputs", "width", "envelope", "affine", "funnel", "lower", "upper", "below", "above", "initial", "final",
          "rate", "scale", "offset", "trajectory", "sinusoid", "amplitude", "robot", "armature", "torque_limits",
          "simulation", "timestep", "control_period", "log_every", "disturbances", "payload", "start", "seed", "q",
          "extends", "<<", "", "x" * 200]
_PATHS = ["", ".", "..", "/", "/dev/zero", "/dev/null", "/proc/self/mem", "/etc/hostname", "nonexistent.yaml",
          str(ROOT / "configs" / "article.yaml"), "a\x00b", "x" * 5000]
_scalars = (st.none() | st.booleans() | st.integers(min_value=-(2**70), max_value=2**70)
            | st.floats(allow_nan=True, allow_infinity=True) | st.text(max_size=20) | st.sampled_from(_WORDS)
            | st.sampled_from(_PATHS))
_values = st.recursive(_scalars, lambda kids: st.lists(kids, max_size=8)
                       | st.dictionaries(st.sampled_from(_WORDS) | st.text(max_size=8), kids, max_size=6),
                       max_leaves=40)


def _fresh_dir() -> Path:
    return Path(tempfile.mkdtemp(prefix="tvblf-prop-"))


def _load_text(raw: bytes | str, overrides: list[str] | None = None) -> None:
    folder = _fresh_dir()
    path = folder / "s.yaml"
    if isinstance(raw, bytes):
        path.write_bytes(raw)
    else:
        path.write_text(raw, encoding="utf-8", errors="surrogatepass")
    try:
        load_scenario(path, overrides or [])
    except TvblfError as exc:
        assert "\n" not in str(exc) and str(exc)
    finally:
        path.unlink()
        folder.rmdir()


@FAST
@given(st.text(max_size=400))
@example("a: &a [*a, *a]")
@example("[" * 2000)
@example("{a: 1, a: 2}")
@example("extends: /dev/zero\n")
@example("!!python/object/apply:os.system ['true']")
def test_loader_on_arbitrary_text(text):
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:  # lone surrogates: written as raw bytes instead
        _load_text(text.encode("utf-8", "surrogatepass"))
        return
    _load_text(text)


@FAST
@given(st.binary(max_size=200))
def test_loader_on_arbitrary_bytes(raw):
    _load_text(raw)


@FAST
@given(st.dictionaries(st.sampled_from(_WORDS) | st.text(max_size=8), _values, max_size=8))
def test_loader_on_arbitrary_mappings(mapping):
    _load_text(yaml.safe_dump(mapping, allow_unicode=True))


_BASE = yaml.safe_load(load_scenario(PAPER / "fig1_tracking.yaml").resolved_yaml())


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, (*prefix, i))


_BASE_PATHS = [p for p in _paths(_BASE) if p]


@FAST
@given(st.lists(st.tuples(st.sampled_from(_BASE_PATHS), _values), min_size=1, max_size=3))
def test_loader_on_mutated_valid_scenarios(edits):
    """Valid scenarios with a few values replaced by anything: validated, or refused with a TvblfError."""
    import copy

    data = copy.deepcopy(_BASE)
    for path, value in edits:
        node = data
        try:
            for part in path[:-1]:
                node = node[part]
            node[path[-1]] = value
        except (KeyError, IndexError, TypeError):
            continue
    try:
        scenario_from_mapping(data, "<mutated>")
    except TvblfError as exc:
        assert "\n" not in str(exc)


@settings(max_examples=40, deadline=None, database=None)
@given(st.lists(st.tuples(st.sampled_from([".".join(map(str, p)) for p in _BASE_PATHS] + ["x.y", "controller..k"]),
                          st.text(max_size=30)), max_size=3))
def test_overrides_on_arbitrary_text(items):
    _load_text(yaml.safe_dump(_BASE), [f"{k}={v}" for k, v in items])


# ------------------------------------------------------------------------------------------------------------------
# Reference derivatives match finite differences


def _fd_bound(h: float, scale_next2: float, value_scale: float, arg_scale: float) -> float:
    """Error bound of a central difference (f(t+h) - f(t-h)) / 2h against the exact derivative.

    truncation h^2/6 |f'''| (f''' is two derivatives beyond the compared one: amplitude * w^(j+2));
    rounding: each evaluation is off by ~eps * (|value| + |f'| * |argument|) (the phase w t + phi is rounded),
    or by the spacing of subnormal numbers when the values are that small, divided by 2h, twice. A factor 10
    covers the constants hidden in "~".
    """
    return 10.0 * (h * h / 6.0 * scale_next2 + 2.0 * (EPS * (value_scale + arg_scale) + 4 * TINY) / h)


@settings(max_examples=80, deadline=None, database=None)
@given(amp=st.floats(-5, 5), freq=st.floats(0, 10), phase=st.floats(-math.pi, math.pi), offset=st.floats(-3, 3),
       t=st.floats(0, 100))
def test_reference_derivatives_match_finite_differences(amp, freq, phase, offset, t):
    spec = SinusoidSpec(amplitude=amp, frequency=freq, phase=phase, offset=offset)
    h = 1e-4 / max(1.0, freq)
    times = np.array([t - h, t, t + h])
    derivs = reference_sample(spec, times, 1)  # q, dq, ddq, dddq at the three times, one joint
    a, w = abs(amp), freq
    arg = w * (t + h) + abs(phase)
    for j in (1, 2, 3):  # d/dt of derivative j-1 against derivative j
        fd = (derivs[j - 1][2, 0] - derivs[j - 1][0, 0]) / (2 * h)
        exact = derivs[j][1, 0]
        value_scale = a * w ** (j - 1) + (abs(offset) if j == 1 else 0.0)
        bound = _fd_bound(h, a * w ** (j + 2), value_scale, a * w ** j * arg)
        assert abs(fd - exact) <= bound, (j, fd, exact, bound)


# ------------------------------------------------------------------------------------------------------------------
# Envelopes: positive bands contain the reference; the rates the law uses match finite differences

_band = st.floats(1e-9, 5.0)
"""Bands >= 1 nrad: a band below the rounding of q_d itself (~1e-16 |q_d|) cannot separate the edge from q_d."""


@settings(max_examples=80, deadline=None, database=None)
@given(below=st.tuples(_band, _band, st.floats(0, 20)), above=st.tuples(_band, _band, st.floats(0, 20)),
       amp=st.floats(-3, 3), freq=st.floats(0, 5), t=st.lists(st.floats(0, 1000), min_size=1, max_size=20))
def test_funnel_with_positive_bands_contains_the_reference(below, above, amp, freq, t):
    env_spec = FunnelEnvelope(below={"initial": below[0], "final": below[1], "rate": below[2]},
                              above={"initial": above[0], "final": above[1], "rate": above[2]})
    times = np.array(sorted(t))
    qd, dqd, ddqd, _ = reference_sample(SinusoidSpec(amplitude=amp, frequency=freq), times, 1)
    lower, upper, env = envelope_sample(env_spec, qd, dqd, ddqd, times)
    assert np.all(lower < qd) and np.all(qd < upper)
    # The distances the law divides by stay between the band's initial and final values, up to the rounding of
    # (initial - final) e^(-rate t) + final: a few eps times (initial + final).
    for row, (i, f, _) in ((0, below), (3, above)):
        slack = 4 * EPS * (i + f)
        assert np.all(env[:, row] >= min(i, f) - slack) and np.all(env[:, row] <= max(i, f) + slack)


@settings(max_examples=80, deadline=None, database=None)
@given(al=st.floats(-2, 2), au=st.floats(-2, 2), lam=st.floats(-1, 1), bands=st.tuples(st.floats(1e-6, 3), st.floats(1e-6, 3)),
       amp=st.floats(-2, 2), offset=st.floats(-1, 1), t=st.lists(st.floats(0, 100), min_size=1, max_size=20))
def test_affine_with_positive_bands_contains_the_reference(al, au, lam, bands, amp, offset, t):
    """k_a = (1 - a_l) q_d - a_l lambda - o_l is affine in q_d, so its minimum over q_d's range [c - |A|, c + |A|]
    is at an end. Offsets are chosen so that the minimum band is bands[0] (bands[1] for k_b); the compiled envelope
    must then contain the reference at every time. Bands >= 1e-6 rad stay above the rounding (~eps x 20)."""
    lo, hi = offset - abs(amp), offset + abs(amp)
    ol = min((1 - al) * q for q in (lo, hi)) - al * lam - bands[0]
    ou = bands[1] - min((au - 1) * q for q in (lo, hi)) - au * lam
    env_spec = AffineEnvelope(lower={"scale": al, "offset": ol}, upper={"scale": au, "offset": ou}, lambda_d=lam)
    times = np.array(sorted(t))
    qd, dqd, ddqd, _ = reference_sample(SinusoidSpec(amplitude=amp, offset=offset), times, 1)
    lower, upper, env = envelope_sample(env_spec, qd, dqd, ddqd, times)
    assert np.all(lower < qd) and np.all(qd < upper)
    # k_a = q_d - (a_l (q_d + lambda) + o_l): each operation rounds by eps times the magnitude of its terms.
    qmax = max(abs(lo), abs(hi))
    slack_l = 8 * EPS * (qmax + abs(al) * (qmax + abs(lam)) + abs(ol))
    slack_u = 8 * EPS * (qmax + abs(au) * (qmax + abs(lam)) + abs(ou))
    assert np.all(env[:, 0] >= bands[0] - slack_l) and np.all(env[:, 3] >= bands[1] - slack_u)


@settings(max_examples=60, deadline=None, database=None)
@given(kind=st.sampled_from(["affine", "funnel"]), p=st.tuples(*[st.floats(0.1, 2.0)] * 6),
       amp=st.floats(-2, 2), freq=st.floats(0, 5), t=st.floats(0, 50))
def test_envelope_rates_match_finite_differences(kind, p, amp, freq, t):
    """Rows 1, 2 (4, 5) of the env block are the first and second time derivatives of k_a (k_b) along q_d."""
    if kind == "affine":
        spec = AffineEnvelope(lower={"scale": p[0] - 1.0, "offset": -3.0 - p[1]},
                              upper={"scale": p[2] + 0.5, "offset": 3.0 + p[3]}, lambda_d=p[4] - 1.0)
        second = abs(amp) * freq ** 4 * 3.0  # |d^4 k/dt^4| <= |1 - scale| A w^4, |1 - scale| <= 3
        value = 20.0
    else:
        spec = FunnelEnvelope(below={"initial": p[0], "final": p[1], "rate": p[2]},
                              above={"initial": p[3], "final": p[4], "rate": p[5]})
        second = 2.0 * max(p[2], p[5]) ** 4  # |d^4/dt^4 (i - f) e^{-r t}| <= |i - f| r^4, |i - f| < 2
        value = 5.0
    h = 1e-4 / max(1.0, freq, p[2], p[5])
    times = np.array([t - h, t, t + h])
    qd, dqd, ddqd, _ = reference_sample(SinusoidSpec(amplitude=amp, frequency=freq), times, 1)
    _, _, env = envelope_sample(spec, qd, dqd, ddqd, times)
    rate_scale = 3.0 * abs(amp) * freq + 2.0 * max(p[2], p[5]) + 1.0
    for base in (0, 3):
        for j in (1, 2):
            fd = (env[2, base + j - 1, 0] - env[0, base + j - 1, 0]) / (2 * h)
            exact = env[1, base + j, 0]
            bound = _fd_bound(h, second * max(1.0, freq, p[2], p[5]) ** (j - 1), value, rate_scale * (freq * t + 5))
            assert abs(fd - exact) <= bound, (kind, base, j, fd, exact, bound)


# ------------------------------------------------------------------------------------------------------------------
# The barrier term A = e1^(2p-1) / (k^2p - e1^2p): finite inside the envelope, odd, monotone in |e1|


@settings(max_examples=200, deadline=None, database=None)
@given(k=st.floats(1e-3, 10.0), u=st.floats(0.0, 1.0, exclude_max=True), v=st.floats(0.0, 1.0, exclude_max=True),
       p=st.integers(1, 8))
def test_barrier_is_finite_odd_and_monotone_inside(k, u, v, p):
    a, b = sorted((u * k, v * k))
    assume(b < k)
    A_a, A_b = barrier_term(a, k, p), barrier_term(b, k, p)
    assert math.isfinite(A_a) and math.isfinite(A_b)
    assert A_a >= 0.0 and A_b >= 0.0
    # Exactly monotone, no tolerance: for 0 <= a <= b the numerator a^(2p-1) <= b^(2p-1) and the denominator
    # k^2p - a^2p >= k^2p - b^2p in floating point too (products, differences and the guard's max are monotone
    # under correct rounding), so their quotient is ordered as well.
    assert A_a <= A_b
    assert barrier_term(-b, k, p) == -A_b  # odd: (-e)^(2p-1) = -(e^(2p-1)) exactly


@settings(max_examples=60, deadline=None, database=None)
@given(k=st.floats(1e-3, 10.0), over=st.floats(1.0, 1e3), p=st.integers(1, 8))
def test_barrier_stays_finite_at_and_beyond_the_edge(k, over, p):
    """At |e1| >= k the constraint is already violated; the guard keeps the denominator positive: no inf, no sign
    flip that would push the state further out."""
    for e1 in (k, k * over, -k * over):
        value = barrier_term(e1, k, p)
        assert math.isfinite(value) and math.copysign(1.0, value) == math.copysign(1.0, e1)


def test_hypothesis_profile_follows_ci():
    """CI (CI=true) runs the derandomized profile (reproducible), a local run the randomized one (tests/conftest.py).
    Checked in a fresh process for each setting, since the profile is loaded once per process."""
    import os
    import subprocess
    import sys

    code = ("from hypothesis import settings; import tests.conftest; "
            "d = settings.default; print(tests.conftest.HYPOTHESIS_PROFILE, d.derandomize)")
    for ci, want in (("true", "ci True"), ("", "dev False")):
        env = {**os.environ, "CI": ci}
        env.pop("HYPOTHESIS_PROFILE", None)
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=ROOT,
                             timeout=60)
        assert out.returncode == 0, out.stderr
        assert out.stdout.split() == want.split(), (ci, out.stdout)
