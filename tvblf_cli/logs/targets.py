"""Output files: the hidden temporary name beside a target, and the checks made before anything is written
(the folder is writable, the target is not a folder, there is room on the disk). Used by every command that writes."""

from __future__ import annotations

import os
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from tvblf_cli.errors import OutputError


def temporary_path(final: Path, suffix: str = "") -> Path:
    """The hidden temporary beside ``final`` (``.<name>.tmp-<pid><suffix>``): the pid lets a later run tell a dead
    writer's leftover from a live one's; ``suffix`` is for writers that pick a format from the extension (ffmpeg)."""
    return final.with_name(f".{final.name}.tmp-{os.getpid()}{suffix}")


@contextmanager
def atomic_target(final: Path, what: str = "write", suffix: str = "") -> Iterator[Path]:
    """Yield a temporary path to write ``final`` through; renamed into place only when the block ends normally.

    Whatever stops the block (an OS error, a bug, Ctrl-C) removes the temporary, so no half-written output is ever
    left under the final name or beside it. An OS error becomes one line: ``<final>: cannot <what> (<reason>)``."""
    final = Path(final)
    tmp = temporary_path(final, suffix)
    try:
        yield tmp
        os.replace(tmp, final)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise OutputError(f"{final}: cannot {what} ({exc.strerror or exc})") from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_text_atomic(final: Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``final`` through :func:`atomic_target`; a missing folder is one line too."""
    final = Path(final)
    if not final.parent.is_dir():
        raise OutputError(f"{final}: folder {final.parent} does not exist")
    with atomic_target(final) as tmp:
        tmp.write_text(text, encoding="utf-8")


def check_file_target(final: Path, label: str) -> None:
    """Refuse, before any work, a file name that cannot be written: a folder, a missing or read-only folder.
    ``label`` starts the message (the option or command that named the file)."""
    final = Path(final)
    if final.is_dir():
        raise OutputError(f"{label} {final}: is a directory, expected a file name")
    if not final.parent.is_dir():
        raise OutputError(f"{label} {final}: folder {final.parent} does not exist")
    if not os.access(final.parent, os.W_OK):
        raise OutputError(f"{label} {final}: folder {final.parent} is not writable")


def remove_stale_temporaries(final: Path) -> list[Path]:
    """Delete the hidden temporary logs ``.<name>.h5.tmp-<pid>`` beside ``final`` whose process no longer exists
    (killed, or ended by ``os._exit`` inside a law): they can never become a log. Returns what was removed."""
    removed: list[Path] = []
    prefix = f".{final.name}.tmp-"
    try:
        candidates = [p for p in final.parent.iterdir() if p.name.startswith(prefix)]
    except OSError:
        return removed
    for path in candidates:
        pid = path.name[len(prefix):]
        if not pid.isdigit() or int(pid) == os.getpid():
            continue
        try:
            os.kill(int(pid), 0)
            continue  # that process is alive (maybe writing this log right now)
        except (ProcessLookupError, OverflowError):  # no such process (or no such pid at all)
            pass
        except PermissionError:  # another user's live process
            continue
        try:
            path.unlink()
            removed.append(path)
        except OSError:
            pass
    return removed


def check_output_target(final: Path) -> None:
    """Refuse, before any simulation starts, a target that cannot become a log file."""
    for parent in (final.parent, *final.parent.parents):
        if parent.exists():
            if not parent.is_dir():
                raise OutputError(f"{parent}: is a file, not a folder; give --out a folder (it is created if "
                                  "missing)")
            break
    if final.is_dir():
        raise OutputError(f"{final}: is a folder; the log {final.name} cannot be written over it")


def check_disk_space(folder: Path, needed_bytes: int) -> None:
    """Refuse a run whose log (``needed_bytes``, uncompressed) would not fit in the free space of ``folder``."""
    import shutil

    try:
        free = shutil.disk_usage(folder).free
    except OSError:
        return  # cannot be known here; a write failure later is still reported cleanly
    if needed_bytes > free:
        raise OutputError(
            f"{folder}: the log needs about {needed_bytes / 1e6:.4g} MB but only {free / 1e6:.4g} MB are free; "
            "free space, choose another --out, or log less (simulation.log_every, duration)"
        )


def check_writable(folder: Path) -> None:
    """Create ``folder`` if needed and prove a file can be written there, before any simulation starts."""
    if folder.exists() and not folder.is_dir():
        raise OutputError(f"{folder}: is a file, not a folder; give --out a folder (it is created if missing)")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        # pid and thread: runs in threads of one process (a Dask worker) must not remove each other's probe
        probe = folder / f".tvblf-write-test-{os.getpid()}-{threading.get_ident()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise OutputError(f"{folder}: output folder is not writable ({exc.strerror or exc})") from None
