"""Putting a finished file in place: over a previous one without losing it on the way."""

from __future__ import annotations

import os

import pytest

from tvblf_cli.logs.targets import move_into_place


def test_into_a_free_name(tmp_path):
    tmp, final = tmp_path / ".x.tmp", tmp_path / "x.h5"
    tmp.write_bytes(b"new")
    move_into_place(tmp, final)
    assert final.read_bytes() == b"new" and sorted(p.name for p in tmp_path.iterdir()) == ["x.h5"]


def test_over_a_previous_file_leaves_only_the_new_one(tmp_path):
    tmp, final = tmp_path / ".x.tmp", tmp_path / "x.h5"
    final.write_bytes(b"previous")
    tmp.write_bytes(b"new")
    old_inode = final.stat().st_ino
    move_into_place(tmp, final)
    assert final.read_bytes() == b"new" and final.stat().st_ino != old_inode
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.h5"]  # the previous file renamed aside is removed


def test_a_failed_move_puts_the_previous_file_back(tmp_path, monkeypatch):
    tmp, final = tmp_path / ".x.tmp", tmp_path / "x.h5"
    final.write_bytes(b"previous")
    tmp.write_bytes(b"new")
    real = os.replace
    calls = []

    def failing_second(src, dst):
        calls.append((src, dst))
        if len(calls) == 2:  # the new file into place
            raise OSError(5, "Input/output error")
        return real(src, dst)

    monkeypatch.setattr(os, "replace", failing_second)
    with pytest.raises(OSError, match="Input/output"):
        move_into_place(tmp, final)
    assert final.read_bytes() == b"previous" and tmp.read_bytes() == b"new"
    assert sorted(p.name for p in tmp_path.iterdir()) == [".x.tmp", "x.h5"]
