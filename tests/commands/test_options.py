"""The executor options shared by `tvblf sweep` and `tvblf tune` (commands/options.py): one spelling, one check."""

from __future__ import annotations

import pytest

from tests.conftest import main_in_process


@pytest.mark.parametrize("command, what", [("sweep", "sweep"), ("tune", "trials")])
def test_jobs_beside_a_scheduler_is_one_line_exit_2(monkeypatch, capsys, tmp_path, command, what):
    target = tmp_path / "missing.yaml"  # refused before the file is read: the options alone are contradictory
    code, err = main_in_process(monkeypatch, capsys, command, target, "--jobs", "2", "--scheduler", "tcp://h:8786")
    assert code == 2
    assert err.strip().splitlines() == [
        f"tvblf: error: --jobs sets the local worker count; with --scheduler the cluster's workers run the {what}"]


@pytest.mark.parametrize("command", ["sweep", "tune"])
def test_jobs_below_one_is_refused_by_the_option(monkeypatch, capsys, tmp_path, command):
    code, err = main_in_process(monkeypatch, capsys, command, tmp_path / "x.yaml", "--jobs", "0")
    assert code == 2 and "--jobs" in err
