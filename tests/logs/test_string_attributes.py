"""A law's describe() may return a list of strings (docs/laws.md): the log stores it as HDF5 UTF-8 strings."""

from __future__ import annotations

import h5py

from tests.conftest import cli_in_process
from tests.laws.test_door_faults import write_case

LAW = """
def control(t, q, dq, qd, dqd, params):
    return 400.0 * (qd - q) + 40.0 * (dqd - dq)

def describe(params):
    return {"names": ["m", "mc_x", "I_xx"], "joint_names": ("a", "b")}
"""


def test_describe_returning_strings_runs_and_reads_back(monkeypatch, capsys, tmp_path):
    scenario = write_case(tmp_path, LAW, name="strings")
    out = tmp_path / "out"
    code, _, err = cli_in_process(monkeypatch, capsys, "run", scenario, "--out", out)
    assert code == 0, err
    with h5py.File(out / "strings.h5") as f:
        assert list(f["controller"].attrs["names"]) == ["m", "mc_x", "I_xx"]
        assert list(f["controller"].attrs["joint_names"]) == ["a", "b"]
    code, _, err = cli_in_process(monkeypatch, capsys, "compare", out / "strings.h5", out / "strings.h5", "--after", "0")
    assert code == 0, err  # the readers take the string array too
