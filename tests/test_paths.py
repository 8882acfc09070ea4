"""The project's scenarios are found from the folder tvblf runs in, whether or not the package is installed there."""

from __future__ import annotations

import pytest

from tvblf_cli import paths
from tvblf_cli.errors import ScenarioError
from tests.conftest import ROOT


def test_found_from_the_repository_and_below(monkeypatch):
    monkeypatch.setattr(paths, "__file__", "/nonexistent/site-packages/tvblf_cli/paths.py")  # a plain install
    monkeypatch.chdir(ROOT / "scenarios" / "examples")
    assert paths.project_root() == ROOT
    assert paths.paper_dir("x") == ROOT / "scenarios" / "paper"


def test_elsewhere_a_plain_install_says_where_to_run(monkeypatch, tmp_path):
    monkeypatch.setattr(paths, "__file__", "/nonexistent/site-packages/tvblf_cli/paths.py")
    monkeypatch.chdir(tmp_path)
    assert paths.project_root() is None
    with pytest.raises(ScenarioError, match="run tvblf from the repository root .* or pass --claims FILE"):
        paths.paper_dir("pass --claims FILE")


def test_an_editable_install_falls_back_to_its_source_tree(monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    assert paths.project_root() == ROOT
