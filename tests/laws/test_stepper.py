"""Stepper (docs/python-api.md, "Probing a law outside the loop"): its joint count comes from the arm, and an input
of another length is refused instead of broadcast to every joint (issue 29)."""

from __future__ import annotations

import numpy as np
import pytest

from tvblf_cli.laws.door import Stepper
from tvblf_cli.laws.source import LawError
from tvblf_cli.robots.model import RobotOptions


def _call(step, n, q=None):
    z = np.zeros(n)
    return step(z if q is None else q, z, z, z, z, z)


def test_the_joint_count_comes_from_the_arm():
    assert Stepper.of("pd", kp=10.0, kd=1.0).law.n == 7
    step = Stepper.of("pd", kp=10.0, kd=1.0, robot=RobotOptions(model="planar2"))
    assert step.law.n == 2 and _call(step, 2).tau.shape == (2,)


def test_an_input_of_another_length_is_refused_not_broadcast():
    step = Stepper.of("funnel", n=3, gain=1.0)
    with pytest.raises(LawError, match=r"q has shape \(1,\); this Stepper's arm has 3 joints"):
        _call(step, 3, q=np.zeros(1))
    with pytest.raises(LawError, match=r"q has shape \(\); this Stepper's arm has 3 joints"):
        _call(step, 3, q=0.0)


def test_n_that_contradicts_the_arm_is_refused():
    with pytest.raises(LawError, match="planar2 has 2 joints; leave n out"):
        Stepper.of("pd", n=7, kp=10.0, kd=1.0, robot=RobotOptions(model="planar2"))
