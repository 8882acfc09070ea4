"""SIGINT/SIGTERM during a run: the run stops within a bounded time whatever the law does (docs/errors.md).

Three paths, because the main thread can be in three places when the signal arrives:

* **Python code of the driver** (between chunks): the Python handler records the signal; the driver stops at once.
* **The compiled loop** (``nogil``, with a compiled law or between two calls of a Python law): CPython runs Python
  handlers only when the main thread returns to the interpreter, which a loop of millions of steps does not do.
  CPython's own C-level handler also writes the signal number to the *wakeup fd* (:func:`signal.set_wakeup_fd`); a
  watcher thread waiting on that pipe wakes up (the loop has released the GIL) and sets the flag the loop reads
  before every physics step (``work[W_FLAGS, 0]``, sim/loop.py): the loop returns within one physics step.
* **A plain-Python law inside control** (``while True: pass``, ``time.sleep``): the main thread runs Python
  bytecode, so the Python handler runs there; finding the law's C callback on the stack
  (:func:`tvblf_cli.laws.entry.inside_python_law`) it raises :class:`~tvblf_cli.laws.entry.LawInterrupted` in the
  law, which the callback turns into a stop status.

A compiled law stuck inside control never returns to the loop and cannot be interrupted from outside; neither can a
Python law that swallows BaseException. For those the watcher waits :data:`GRACE_S` after the signal and then calls
the run's ``emergency`` callback, which writes the log up to the last complete step and ends the process
(sim/driver.py).
"""

from __future__ import annotations

import os
import select
import signal
import threading
from typing import Any, Callable

import numpy as np

GRACE_S = 2.0
"""Seconds the watcher waits, after a signal, for the run to stop by itself before the emergency stop."""
_QUIT = b"\xff"  # not a signal number this module handles: tells the watcher to end


class RunStop:
    """SIGINT/SIGTERM handling for one run (a context manager; a no-op outside the main thread, where Python
    cannot install signal handlers: sweep worker threads are stopped by their parent)."""

    def __init__(self) -> None:
        self.signum: int | None = None
        self.flags: np.ndarray | None = None
        """The loop's flag row (set by :meth:`watch`): element 0 set to 1 stops the loop before its next step."""
        self.emergency_stop: Callable[[int, int, int], None] | None = None
        """``(signum, k_stuck, rows)``, called on the watcher thread when the run has not stopped :data:`GRACE_S`
        after a signal while the main thread is inside the compiled loop: step ``k_stuck``'s control update never
        returned, ``rows`` rows of the current chunk are complete. It writes the log and ends the process."""
        self._done = threading.Event()
        self._python = threading.Lock()
        """Held by the main thread while it runs the driver's Python code (the log writer is its alone then);
        released around each call into the compiled loop, where the emergency stop may take it."""
        self._held = False
        self._chunk: tuple[int, Any, int] = (0, None, 1)
        self._old: dict[int, Any] = {}
        self._old_fd: int | None = None
        self._pipe: tuple[int, int] | None = None
        self._thread: threading.Thread | None = None

    def watch(self, flags: np.ndarray) -> None:
        self.flags = flags
        if self.signum is not None:
            flags[0] = 1.0

    def entering(self, k0: int, LS: Any, log_every: int) -> None:
        """The main thread calls the compiled loop from step ``k0`` (``LS`` its disturbance state, whose L_NEXT
        is the step of the control update under way)."""
        self._chunk = (k0, LS, log_every)
        if self._held:
            self._held = False
            self._python.release()

    def returned(self) -> None:
        """Back from the compiled loop: blocks for good when the emergency stop took the log."""
        if self._pipe is not None:
            self._python.acquire()
            self._held = True

    def _emergency(self, signum: int) -> bool:
        """Take the log over if the main thread is inside the compiled loop; False: it is in Python code (it
        sees the signal itself unless it is stuck there, so try again later)."""
        from tvblf_cli.sim.disturbances import L_NEXT

        if self.emergency_stop is None or not self._python.acquire(timeout=0.5):
            return False
        k0, LS, le = self._chunk
        k_stuck = max(int(LS[L_NEXT]), k0) if LS is not None else k0
        rows = -(-k_stuck // le) - (-(-k0 // le))
        self.emergency_stop(signum, k_stuck, rows)
        return True

    def finished(self) -> None:
        """The run has stopped (for whatever reason): the emergency stop is no longer wanted."""
        self._done.set()

    def _trip(self, signum: int) -> None:
        if self.signum is None:
            self.signum = signum
        if self.flags is not None:
            self.flags[0] = 1.0

    def _handle(self, signum: int, frame: Any) -> None:
        from tvblf_cli.laws.entry import LawInterrupted, inside_python_law

        self._trip(signum)
        if inside_python_law(frame):
            raise LawInterrupted(signum)

    def _watch(self) -> None:
        assert self._pipe is not None
        r = self._pipe[0]
        deadline: float | None = None
        import time

        while True:
            timeout = None if deadline is None else max(deadline - time.monotonic(), 0.0)
            ready, _, _ = select.select([r], [], [], timeout)
            if ready:
                try:
                    data = os.read(r, 64)
                except BlockingIOError:
                    continue
                if _QUIT in data or not data:
                    return
                sigs = [b for b in data if b in (signal.SIGINT, signal.SIGTERM)]
                if not sigs:
                    continue
                self._trip(sigs[0])
                if deadline is None:
                    deadline = time.monotonic() + GRACE_S
            elif deadline is not None and time.monotonic() >= deadline:
                if self._done.is_set() or self.signum is None or self._emergency(self.signum):
                    return
                deadline = time.monotonic() + GRACE_S

    def __enter__(self) -> "RunStop":
        if threading.current_thread() is not threading.main_thread():
            return self
        for sig in (signal.SIGINT, signal.SIGTERM):
            self._old[sig] = signal.signal(sig, self._handle)
        r, w = os.pipe()
        os.set_blocking(r, False)
        os.set_blocking(w, False)
        self._pipe = (r, w)
        try:
            self._old_fd = signal.set_wakeup_fd(w, warn_on_full_buffer=False)
        except ValueError:  # pragma: no cover (not the main thread of the main interpreter)
            self._old_fd = None
        self._python.acquire()
        self._held = True
        self._thread = threading.Thread(target=self._watch, name="tvblf-signal-watch", daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc: Any) -> None:
        self._done.set()
        if self._pipe is not None:
            r, w = self._pipe
            signal.set_wakeup_fd(self._old_fd if self._old_fd is not None else -1)
            try:
                os.write(w, _QUIT)
            except OSError:  # pragma: no cover (a full pipe: the watcher is reading it)
                pass
            if self._thread is not None:
                self._thread.join(timeout=5.0)
            os.close(r)
            os.close(w)
            self._pipe = None
        for sig, old in self._old.items():
            signal.signal(sig, old)
        self._old.clear()
        if self._held:
            self._held = False
            self._python.release()
