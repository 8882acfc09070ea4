"""What MuJoCo and the libraries under it print, caught so that it reaches the user inside tvblf's own one line.

Two channels (issue 28: "third-party messages folded into tvblf's one line"):

* MuJoCo's warnings (``mju_warning``: a NaN in an XML file, an unstable simulation) go to a user handler when one
  is installed (``mujoco.set_mju_user_warning``), else MuJoCo prints them and appends them to ``MUJOCO_LOG.TXT`` in
  the working folder. :class:`MujocoWarnings` installs one process-wide handler and collects the calling thread's
  messages (a run keeps them in its log; the arm reader puts them in its error or its notes).
* C++ libraries that print straight to file descriptor 2 (urdfdom, Pinocchio's URDF parser: "Error: Failed to find
  root link ... at line 274 in .../model.cpp"): :func:`c_stderr` redirects the descriptor into a temporary file for
  the duration of a call and returns the lines, and :func:`fold` makes them one clause.
"""

from __future__ import annotations

import os
import sys
import tempfile
import threading
from contextlib import contextmanager
from typing import Any, Iterator

MAX_KEPT_WARNINGS = 20
"""Warnings kept word for word per collector (a run logs these and counts the rest)."""

_warning_sink = threading.local()
_warning_lock = threading.Lock()


def _dispatch_mujoco_warning(message: str) -> None:
    """The process-wide MuJoCo warning handler: to the collector of the calling thread, else to stderr."""
    sink = getattr(_warning_sink, "current", None)
    if sink is not None:
        sink.add(message)
    else:
        sys.stderr.write(f"MuJoCo warning: {str(message).strip()}\n")


class MujocoWarnings:
    """Collect MuJoCo's warning messages instead of letting MuJoCo write MUJOCO_LOG.TXT into the current folder.

    MuJoCo's default handler appends every warning to ``MUJOCO_LOG.TXT`` in the working directory and prints it;
    with a user handler installed (``mujoco.set_mju_user_warning``) it calls the handler instead, in the thread
    that raised the warning. One process-wide handler is installed on first use and left in place (restoring it
    while another thread's run is going would lose that run's warnings); it hands each message to the collector
    of the calling thread. Collectors nest: the innermost one of a thread gets the messages.
    """

    def __init__(self) -> None:
        self.messages: list[str] = []
        self.count = 0
        self._outer: Any = None

    def add(self, message: str) -> None:
        self.count += 1
        if len(self.messages) < MAX_KEPT_WARNINGS:
            self.messages.append(str(message).strip())

    def __enter__(self) -> "MujocoWarnings":
        import mujoco

        with _warning_lock:
            if mujoco.get_mju_user_warning() is not _dispatch_mujoco_warning:
                mujoco.set_mju_user_warning(_dispatch_mujoco_warning)
        self._outer = getattr(_warning_sink, "current", None)
        _warning_sink.current = self
        return self

    def __exit__(self, *exc: Any) -> None:
        _warning_sink.current = self._outer


_fd_lock = threading.Lock()


@contextmanager
def c_stderr() -> Iterator[list[str]]:
    """Redirect file descriptor 2 for the block; the list it yields holds the lines written to it, after the block.

    The descriptor is the process's, so another thread's writes during the block are caught too: use it around
    short library calls only (parsing one file). Python's own ``sys.stderr`` is flushed first and is unaffected
    when it is not fd 2 (pytest's capture)."""
    lines: list[str] = []
    with _fd_lock:
        try:
            sys.stderr.flush()
        except (OSError, ValueError):
            pass
        saved = os.dup(2)
        with tempfile.TemporaryFile() as tmp:
            os.dup2(tmp.fileno(), 2)
            try:
                yield lines
            finally:
                os.dup2(saved, 2)
                os.close(saved)
                tmp.seek(0)
                lines.extend(tmp.read().decode("utf-8", "replace").splitlines())


def fold(lines: list[str]) -> str:
    """A C++ library's printed lines as one clause: blank lines and source locations ("at line 274 in
    /project/urdfdom/...cpp") dropped, "Error:" prefixes removed, the rest joined with '; '."""
    kept = []
    for line in lines:
        text = line.strip()
        if not text or (text.startswith("at line ") and " in " in text):
            continue
        for prefix in ("Error:", "ERROR:", "Warning:", "WARNING:"):
            if text.startswith(prefix):
                text = text[len(prefix):].strip()
        if text and text not in kept:
            kept.append(text)
    return "; ".join(kept)
