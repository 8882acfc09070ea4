"""Starting points for a new arm (``tvblf model ARM --along SCENARIO``): the diagonal of the joint-space inertia
M(q) along a scenario's reference, which the article's W̄ estimates (its law is W̄ times an acceleration), a
suggested W̄ and, from it, search ranges for the built-in laws' gains in the tune file's grammar.

M comes from MuJoCo's plant (armature included, as the law sees it) and is checked against Pinocchio's own reading
of the arm file at the same states."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

ARTICLE_VELOCITY_PER_WBAR = 4.0 + float(np.sqrt(0.5)) + 30.0
"""d(tau)/d(dq) of the article's law near the reference, per unit of W̄: W̄ (k1 + s + k2) with k1 = 4, k2 = 30 and
s = sqrt(beta) = sqrt(0.5) where the envelope is constant. The hand-matched rivals of scenarios/constrained/ use
this velocity gain (docs/rivals.md); the suggestions scale it by the suggested W̄."""


@dataclass
class InertiaAlong:
    joints: list[str]
    times: np.ndarray
    diag: np.ndarray
    """(T, n): M(q_d(t))_ii, kg m^2 (or kg for a slide joint)."""
    pinocchio_error: float | None
    """Largest relative difference of the diagonal between MuJoCo and Pinocchio (None: Pinocchio could not read it)."""

    @property
    def suggested_w_bar(self) -> list[float]:
        """The mean of each joint's diagonal along the reference, to two significant digits."""
        return [float(f"{x:.2g}") for x in self.diag.mean(axis=0)]


def inertia_along(loaded: Any, samples: int = 200) -> InertiaAlong:
    """M(q)'s diagonal at ``samples`` times evenly spread over the scenario's duration, on its reference."""
    import mujoco

    from tvblf_cli.robots import build_mujoco
    from tvblf_cli.tasks import reference

    scenario, arm = loaded.scenario, loaded.arm
    m, d = build_mujoco(scenario.robot, scenario.simulation, arm=arm)
    n = m.nu
    t = np.linspace(0.0, scenario.duration, samples)
    qd, _, _, _ = reference.sample(scenario.trajectory, t, n)
    M = np.zeros((m.nv, m.nv))
    diag = np.zeros((samples, n))
    for i in range(samples):
        d.qpos[:n] = qd[i]
        d.qvel[:] = 0.0
        mujoco.mj_forward(m, d)
        mujoco.mj_fullM(m, d, M)
        diag[i] = np.diag(M)[:n]
    return InertiaAlong(list(arm.joints[:n]), t, diag, _pinocchio_check(scenario, arm, qd, diag, m))


def _pinocchio_check(scenario: Any, arm: Any, qd: np.ndarray, diag: np.ndarray, m: Any) -> float | None:
    try:
        import pinocchio as pin

        from tvblf_cli.robots import build_pinocchio
        from tvblf_cli.robots.check import pinocchio_configuration, pinocchio_indices

        pm, pd = build_pinocchio(scenario.robot, arm, gravity=m.opt.gravity)
        vi = pinocchio_indices(pm, arm)
    except Exception:  # Pinocchio cannot read the file: say so instead of a number
        return None
    n = diag.shape[1]
    err = 0.0
    step = max(1, len(qd) // 20)  # 20 states are plenty for a check
    for i in range(0, len(qd), step):
        q = np.zeros(arm.n)
        q[:n] = qd[i]
        Mp = pin.crba(pm, pd, pinocchio_configuration(pm, arm, q))
        dp = np.diag(Mp)[vi][:n]
        err = max(err, float(np.max(np.abs(dp - diag[i]) / np.maximum(np.abs(dp), 1e-300))))
    return err


def _vector(values: list[float]) -> str:
    return "[" + ", ".join(f"{v:.4g}" for v in values) + "]"


def suggestions(w_bar: list[float]) -> list[tuple[str, list[tuple[str, str]]]]:
    """Search ranges per built-in law, two decades around a gain matched to the article's law at this W̄ (the
    scaling of scenarios/constrained/: the rivals' velocity gain equals the article's law's)."""
    vel = [ARTICLE_VELOCITY_PER_WBAR * w for w in w_bar]
    return [
        ("tvblf_nn", [("controller.w_bar", f'"loguniform(0.1, 10) * {_vector(w_bar)}"'),
                      ("controller.k1", "loguniform(0.4, 40)"), ("controller.k2", "loguniform(3, 300)")]),
        ("nn", [("controller.w_bar", f'"loguniform(0.1, 10) * {_vector(w_bar)}"'),
                ("controller.k1", "loguniform(0.47, 47)"), ("controller.k2", "loguniform(3, 300)")]),
        ("ppc", [("controller.k1", "loguniform(0.025, 2.5)"),
                 ("controller.k2", f'"loguniform(0.1, 10) * {_vector([v / 4 for v in vel])}"')]),
        ("funnel", [("controller.lambda0", "loguniform(4, 400)"),
                    ("controller.gain", f'"loguniform(0.1, 10) * {_vector(vel)}"')]),
        # a PD as M times an error dynamics of 20 rad/s, critically damped: kp = W̄ 400, kd = W̄ 40
        ("pd", [("controller.kp", f'"loguniform(0.1, 10) * {_vector([400 * w for w in w_bar])}"'),
                ("controller.kd", f'"loguniform(0.1, 10) * {_vector([40 * w for w in w_bar])}"')]),
        # model-based: the error dynamics directly (1/s^2, 1/s), whatever the arm
        ("computed_torque", [("controller.kp", "loguniform(25, 2500)"), ("controller.kd", "loguniform(5, 200)")]),
    ]


def report(found: InertiaAlong, where: str) -> str:
    rows = [("#", "joint", "min", "mean", "max", "suggested W̄")]
    w = found.suggested_w_bar
    for i, name in enumerate(found.joints):
        col = found.diag[:, i]
        rows.append((str(i + 1), name, f"{col.min():.4g}", f"{col.mean():.4g}", f"{col.max():.4g}", f"{w[i]:g}"))
    widths = [max(len(r[c]) for r in rows) for c in range(len(rows[0]))]
    lines = [f"M(q) diagonal along the reference of {where} ({len(found.times)} states over "
             f"t = 0..{found.times[-1]:g} s; kg m^2, armature included):"]
    lines += ["  " + "  ".join(cell.rjust(wd) if c > 1 else cell.ljust(wd) for c, (cell, wd) in
                               enumerate(zip(r, widths))).rstrip() for r in rows]
    check = ("Pinocchio could not read the arm: not cross-checked" if found.pinocchio_error is None else
             f"MuJoCo and Pinocchio agree on the diagonal to {found.pinocchio_error:.1e} (relative)")
    lines.append(check)
    lines.append(f"suggested W̄ (the mean, 2 digits): controller.w_bar: {_vector(w)}")
    lines.append("search ranges for a tune file's space (two decades around gains matched to the article's law at "
                 "this W̄; docs/tuning.md):")
    for law, entries in suggestions(w):
        lines.append(f"  {law}:")
        lines += [f"    {k}: {v}" for k, v in entries]
    return "\n".join(lines)
