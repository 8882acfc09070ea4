"""Trips a newcomer met writing a law file (issue 29), each through the CLI: parameters read as a mapping, the
compiled form's one line about it, and the estimate of a law that has none."""

from __future__ import annotations

import textwrap
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml

from tests.conftest import ROOT, cli_in_process
from tvblf_cli.laws import params as params_

ARTICLE = ROOT / "configs" / "article.yaml"

MAPPING_LAW = """
import numpy as np

PARAMS = {"kp": 400.0, "kd": 40.0}

def describe(params):
    return {"gains": f"kp={params.kp:g} kd={params['kd']:g}"}

def control(q, dq, qd, dqd, params):
    kd = params.get("kd", 0.0)
    return params["kp"] * (qd - q) + kd * (dqd - dq)
"""

COMPILED_MAPPING_LAW = """
import numba

PARAMS = {"kp": 400.0, "kd": 40.0}

@numba.njit
def control(q, dq, qd, dqd, params, tau):
    for i in range(q.shape[0]):
        tau[i] = params["kp"] * (qd[i] - q[i])
"""

ATTRIBUTE_LAW = """
def control(q, dq, qd, dqd, params):
    return params.kp * (qd - q) + params.kd * (dqd - dq)
"""


def _case(tmp_path: Path, law: str, name: str = "case") -> Path:
    (tmp_path / "law.py").write_text(textwrap.dedent(law))
    body = {"extends": str(ARTICLE), "name": name, "duration": 0.05,
            "controller": {"kind": "plugin", "path": "law.py", "params": {"kp": 400.0, "kd": 40.0}}}
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(body, sort_keys=False))
    return path


def test_a_plain_python_law_reads_params_as_a_mapping_and_describe_as_attributes(tmp_path, monkeypatch, capsys):
    """params["kp"], params.get("kd") in control; params.kp and params["kd"] in describe: the same log as .kp."""
    code, _, err = cli_in_process(monkeypatch, capsys, "run", _case(tmp_path, MAPPING_LAW), "--out",
                                  tmp_path / "a", "--quiet")
    assert code == 0, err
    code, _, err = cli_in_process(monkeypatch, capsys, "run", _case(tmp_path, ATTRIBUTE_LAW), "--out",
                                  tmp_path / "b", "--quiet")
    assert code == 0, err
    with h5py.File(tmp_path / "a" / "case.h5") as a, h5py.File(tmp_path / "b" / "case.h5") as b:
        assert a["controller"].attrs["gains"] == "kp=400 kd=40"
        np.testing.assert_array_equal(a["control/tau"][()], b["control/tau"][()])


def test_a_compiled_law_reading_params_by_key_gets_one_line(tmp_path, monkeypatch, capsys):
    out = tmp_path / "out"
    code, _, err = cli_in_process(monkeypatch, capsys, "run", _case(tmp_path, COMPILED_MAPPING_LAW), "--out", out)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "params is a named tuple in a compiled law: write params.kp, not params['kp']" in lines[0]
    assert not out.exists() or not any(out.iterdir())


def test_a_law_without_n_hat_logs_nan(tmp_path, monkeypatch, capsys):
    """docs/log-format.md: estimate/n_hat is NaN for laws without one (not an estimate of 0)."""
    code, _, err = cli_in_process(monkeypatch, capsys, "run", _case(tmp_path, ATTRIBUTE_LAW), "--out",
                                  tmp_path / "out", "--quiet")
    assert code == 0, err
    with h5py.File(tmp_path / "out" / "case.h5") as f:
        assert np.isnan(f["estimate/n_hat"][()]).all()


def test_the_named_tuple_reads_by_key_and_keeps_tuple_behaviour():
    p = params_.as_tuple("Params", {"k1": 2.0, "mode": "fast"})
    assert p["k1"] == p.k1 == p[0] == 2.0
    assert p.get("k2", 7) == 7 and "k1" in p and "k2" not in p
    assert dict(p) == {"k1": 2.0, "mode": "fast"} and list(p) == [2.0, "fast"]
    with pytest.raises(KeyError, match="there is: k1, mode"):
        p["k2"]
