"""The log writer's second thread: full chunks go to disk there while the compiled loop (which releases the GIL)
fills the next ones, and the kernel is asked to start writing them out as they come.

Writing a chunk (HDF5's call overhead, the copy into the page cache) cost 0.3-0.7 us per logged row on the loop's
thread, a tenth to a fifth of a bare ``mj_step``. On a second core it overlaps the loop. docs/performance.md,
section 7, "The chunks are written on a second thread", has the measurements.
"""

from __future__ import annotations

import ctypes
import os
import stat
import sys
import threading
from pathlib import Path
from typing import Callable

_SYNC_FILE_RANGE_WRITE = 2  # <linux/fs.h>: start writeback of the range's dirty pages, do not wait for it


def _sync_file_range() -> Callable[[int], bool] | None:
    if not sys.platform.startswith("linux"):
        return None
    try:
        fn = ctypes.CDLL(None).sync_file_range  # libc's, in the process's own symbols
    except (OSError, AttributeError):
        return None
    fn.argtypes = (ctypes.c_int, ctypes.c_int64, ctypes.c_int64, ctypes.c_uint)
    fn.restype = ctypes.c_int

    def start(fd: int) -> bool:
        # offset 0, nbytes 0: the whole file. A failure only means the data is written out later, at the rename.
        return fn(fd, 0, 0, _SYNC_FILE_RANGE_WRITE) == 0

    return start


start_writeback = _sync_file_range()
"""``start_writeback(fd) -> bool``: ask the kernel to begin writing the file's dirty pages out now, without waiting
(Linux's ``sync_file_range``; None elsewhere); False if the kernel refused (e.g. not a regular file). Not for
durability: so that the rename over a previous log, which on ext4 flushes the new file first, finds it written
(about half of the 90-110 ms such a rename took for a 236 MB log; the other half is :func:`close_later`'s), and so
that an hour's log does not pile up gigabytes of dirty pages."""


def hold_previous(path: Path) -> int | None:
    """A read-only descriptor of the regular file at ``path`` (None if there is none, or it cannot be opened), so
    that renaming a new file over it does not also free it: see :func:`close_later`. POSIX only (Windows does not
    rename over an open file)."""
    if os.name != "posix":
        return None
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_CLOEXEC)  # a symlink is replaced, not its target
    except OSError:
        return None
    if stat.S_ISREG(os.fstat(fd).st_mode):
        return fd
    os.close(fd)
    return None


def close_later(fd: int) -> None:
    """Close ``fd`` on a short-lived daemon thread. When it is the last reference to a log that a rename has just
    replaced, the close frees that file (its blocks and page cache: about 40 ms for a 236 MB log here, 0.2 us for
    each step of a 200 s run); done aside, it overlaps what the process does next. A daemon, so that a close that
    blocks (a network file system) cannot hold the process's exit; the kernel closes the file then."""
    threading.Thread(target=os.close, args=(fd,), name="tvblf-free-previous-log", daemon=True).start()


class Background:
    """One worker thread running one job at a time. A job's exception is raised by the next :meth:`wait` (or
    :meth:`close`), in the caller's thread."""

    def __init__(self, name: str = "tvblf-log-writer") -> None:
        self._job: Callable[[], None] | None = None
        self._error: BaseException | None = None
        self._closed = False
        self._cond = threading.Condition()
        # A daemon thread, so that an interpreter exit in the middle of a run does not hang on it.
        self._thread = threading.Thread(target=self._serve, name=name, daemon=True)
        self._thread.start()

    def _serve(self) -> None:
        while True:
            with self._cond:
                while self._job is None and not self._closed:
                    self._cond.wait()
                if self._job is None:
                    return
                job = self._job
            error: BaseException | None = None
            try:
                job()
            except BaseException as exc:
                error = exc
            with self._cond:
                self._error = error
                self._job = None
                self._cond.notify_all()

    @property
    def busy(self) -> bool:
        with self._cond:
            return self._job is not None

    def submit(self, job: Callable[[], None]) -> None:
        """Run ``job`` on the thread; the previous job must have been waited for."""
        with self._cond:
            if self._closed or self._job is not None or self._error is not None:
                raise RuntimeError("Background.submit: closed, busy, or an earlier job's error not yet raised")
            self._job = job
            self._cond.notify_all()

    def wait(self) -> None:
        """Return when no job is running; raise the finished job's exception, once."""
        with self._cond:
            while self._job is not None:
                self._cond.wait()
            error, self._error = self._error, None
        if error is not None:
            raise error

    def close(self) -> None:
        """Wait for the running job (raising its error), then end the thread."""
        try:
            self.wait()
        finally:
            with self._cond:
                self._closed = True
                self._cond.notify_all()
            self._thread.join()
