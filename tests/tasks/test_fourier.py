"""Swevers' finite Fourier series: the closed form, exact derivatives, the shapes it accepts."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from tvblf_cli.tasks.fourier import FourierSpec
from tvblf_cli.tasks.reference import FOURIER, pack, period, sample

SPEC = FourierSpec(base_frequency=0.7, a=[[0.3, -0.1, 0.05], [0.0, 0.2, 0.0]], b=[[0.1, 0.0, -0.2], [0.4, 0.0, 0.1]],
                   offset=[0.2, -0.5])


def test_against_the_closed_form():
    t = np.linspace(0.0, 12.0, 97)
    q, dq, _, _ = sample(SPEC, t, n=2)
    a, b, w = np.array(SPEC.a), np.array(SPEC.b), SPEC.base_frequency
    expect = np.array(SPEC.offset) + sum(a[:, l] / (w * (l + 1)) * np.sin(w * (l + 1) * t)[:, None]
                                         - b[:, l] / (w * (l + 1)) * np.cos(w * (l + 1) * t)[:, None] for l in range(3))
    np.testing.assert_allclose(q, expect, rtol=0, atol=1e-14)
    np.testing.assert_allclose(dq, sum(a[:, l] * np.cos(w * (l + 1) * t)[:, None]
                                       + b[:, l] * np.sin(w * (l + 1) * t)[:, None] for l in range(3)), atol=1e-14)


def test_derivatives_match_central_differences():
    h = 1e-5
    t = np.linspace(0.1, 9.0, 41)
    x, xp, xm = sample(SPEC, t, n=2), sample(SPEC, t + h, n=2), sample(SPEC, t - h, n=2)
    for d in range(3):
        np.testing.assert_allclose((xp[d] - xm[d]) / (2 * h), x[d + 1], rtol=0, atol=1e-8)


def test_one_row_for_every_joint_and_the_period():
    kind, P = pack(FourierSpec(base_frequency=2.0, a=[[0.1, 0.2]]), 4)
    assert kind == FOURIER and P.shape == (8, 4)  # offset, w_f, a (H rows), b (H), 1 / (w_f l) (H)
    assert period(SPEC, 2) == pytest.approx(2 * np.pi / 0.7)


@pytest.mark.parametrize("kw, words", [
    (dict(base_frequency=1.0, a=[[0.1, 0.2], [0.3]]), "same number"),
    (dict(base_frequency=1.0, a=[[0.1]], b=[[0.1, 0.2]]), "shape of a"),
    (dict(base_frequency=0.0, a=[[0.1]]), "greater than 0"),
    (dict(base_frequency=1.0, a=[[float("nan")]]), "finite number"),
])
def test_bad_shapes_are_refused(kw, words):
    with pytest.raises(ValidationError, match=words.replace("[", r"\[").replace("]", r"\]")):
        FourierSpec(**kw)
