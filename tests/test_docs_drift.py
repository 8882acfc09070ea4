"""Statements of README.md and docs/ that a code change could silently falsify (issue 29's docs audit): each is
read from the document and checked against what the code does now."""

from __future__ import annotations

import re

import h5py
import numpy as np
import pytest

from tests.conftest import PAPER, ROOT, cli_in_process

DOCS = ROOT / "docs"


def _text(name: str) -> str:
    return (ROOT / name).read_text(encoding="utf-8")


def test_readme_armature_none_diverges_when_it_says(tmp_path, monkeypatch, capsys):
    """README: `robot.armature=none` with the article's gains diverges at t = X s and exits 3 (it said 0.29 s)."""
    said = re.search(r"`robot\.armature=none`.*?diverges at t = ([0-9.]+) s and exits 3", _text("README.md"), re.S)
    assert said, "README no longer states the divergence time"
    t_said = float(said.group(1))
    code, _, err = cli_in_process(monkeypatch, capsys, "run", PAPER / "fig1_tracking.yaml", "robot.armature=none",
                                  f"duration={t_said + 0.2:g}", "--out", tmp_path, "--quiet")
    assert code == 3, err
    with h5py.File(tmp_path / "fig1_tracking.h5") as f:
        assert f.attrs["status"] == "diverged"
        assert float(f.attrs["status_time"]) == pytest.approx(t_said, abs=1e-3)


def test_errors_md_unknown_kind_lists_what_the_message_lists(monkeypatch, capsys):
    row = next(line for line in _text("docs/errors.md").splitlines() if line.startswith("| unknown kind |"))
    documented = re.search(r"\(allowed: ([^)]*)\)", row).group(1)
    code, _, err = cli_in_process(monkeypatch, capsys, "validate", PAPER / "fig1_tracking.yaml",
                                  "controller.kind=tvblf_n")
    assert code == 2
    assert f"(allowed: {documented})" in err, err


def test_log_format_statuses_and_signals_are_the_codes():
    from tvblf_cli.laws import registry
    from tvblf_cli.logs.format import STATUSES

    text = _text("docs/log-format.md")
    statuses = re.search(r"`status` \(([^;)]*)", text).group(1)
    assert re.findall(r"`(\w+)`", statuses) == list(STATUSES)
    row = next(line for line in text.splitlines() if line.startswith("| `controller/<signal>`"))
    for law in ("tvblf_nn", "nn", "pd", "computed_torque", "smc", "ppc", "funnel", "slotine_li", "tdc", "cbf"):
        part = re.search(rf"[(;] ?{law}: ([^;]*)", row)
        assert part, f"log-format.md's controller/<signal> row does not list {law}"
        listed = set(re.findall(r"\w+", part.group(1)))
        signals = registry.load(law).module.SIGNALS
        assert set(signals) <= listed, (law, set(signals) - listed)


def test_studies_md_names_every_key_of_a_claims_file_and_every_ci_study():
    from tvblf_cli.analysis import claims

    text = _text("docs/studies.md")
    for model in (claims.RunSpec, claims.Condition, claims.Claim, claims.SummarySpec, claims.ClaimsFile,
                  claims.FigureSet):
        for key in model.model_fields:
            assert f"`{key}`" in text or f"{key}:" in text, (model.__name__, key)
    for verdict in ("reproduced", "not_reproduced"):
        assert verdict in text
    ci = _text(".ci/run")
    studies = {"scenarios/paper/"} | {m + "/" for m in re.findall(r"(scenarios/\w+)/claims\.yaml", ci)}
    words = {1: "one", 2: "two", 3: "three", 4: "four", 5: "five"}
    said = re.search(r"CI, `\.ci/run`, runs (\w+)", text).group(1)
    assert said == words[len(studies)], (said, studies)
    for study in studies:
        assert f"`{study}`" in text, study


def test_arms_md_says_which_panda_ranges_exclude_zero():
    from tvblf_cli.robots.arm import read_arm

    arm = read_arm("panda")
    excluding = [i + 1 for i, (lo, hi) in enumerate(arm.ranges) if not lo < 0.0 < hi]
    assert excluding == [4]
    assert "joint 4's range excludes 0" in _text("docs/arms.md")
    lo6, hi6 = arm.ranges[5]
    assert f"[−{abs(lo6):g}, {hi6:g}] rad" in _text("docs/arms.md")
    assert np.isclose(-lo6, 0.0175)
