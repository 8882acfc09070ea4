"""The one atomic-write helper every writer of figures, exports, summaries and tune files goes through."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from tvblf_cli.errors import OutputError
from tvblf_cli.logs.targets import atomic_target, check_file_target, write_text_atomic


def _hidden(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def test_success_renames_the_temporary_into_place(tmp_path: Path) -> None:
    final = tmp_path / "a.txt"
    final.write_text("old")
    with atomic_target(final) as tmp:
        assert tmp.parent == tmp_path and tmp.name == f".a.txt.tmp-{os.getpid()}"
        tmp.write_text("new")
        assert final.read_text() == "old"  # nothing visible under the final name until the block ends
    assert final.read_text() == "new"
    assert _hidden(tmp_path) == []


@pytest.mark.parametrize("exc", [RuntimeError("bug"), KeyboardInterrupt()])
def test_any_failure_leaves_the_old_file_and_no_temporary(tmp_path: Path, exc: BaseException) -> None:
    final = tmp_path / "a.txt"
    final.write_text("old")
    with pytest.raises(type(exc)):
        with atomic_target(final) as tmp:
            tmp.write_text("half")
            raise exc
    assert final.read_text() == "old"
    assert _hidden(tmp_path) == []


def test_an_os_error_is_one_line_naming_the_file_and_what_failed(tmp_path: Path) -> None:
    final = tmp_path / "fig.png"
    with pytest.raises(OutputError) as info:
        with atomic_target(final, "write figure") as tmp:
            tmp.write_text("x")
            raise PermissionError(13, "Permission denied")
    assert str(info.value) == f"{final}: cannot write figure (Permission denied)"
    assert not final.exists() and _hidden(tmp_path) == []


def test_suffix_keeps_the_extension_a_writer_needs(tmp_path: Path) -> None:
    with atomic_target(tmp_path / "v.mp4", suffix=".mp4") as tmp:
        assert tmp.name.endswith(".mp4") and tmp.name.startswith(".v.mp4.tmp-")
        tmp.write_bytes(b"")
    assert (tmp_path / "v.mp4").exists()


def test_write_text_atomic_refuses_a_missing_folder_in_one_line(tmp_path: Path) -> None:
    with pytest.raises(OutputError, match="folder .* does not exist"):
        write_text_atomic(tmp_path / "nope" / "s.json", "{}")
    write_text_atomic(tmp_path / "s.json", "{}\n")
    assert (tmp_path / "s.json").read_text() == "{}\n"


def test_check_file_target_names_the_option(tmp_path: Path) -> None:
    with pytest.raises(OutputError, match=r"^--csv .*: is a directory"):
        check_file_target(tmp_path, "--csv")
    with pytest.raises(OutputError, match=r"^export: .*: folder .* does not exist"):
        check_file_target(tmp_path / "x" / "y.csv", "export:")
    check_file_target(tmp_path / "y.csv", "--csv")  # a writable folder and a new name: accepted
