"""The log writer's second thread: one job at a time, its error raised in the caller's thread, once."""

from __future__ import annotations

import os
import threading

import pytest

from tvblf_cli.logs.background import Background, start_writeback


def test_a_job_runs_on_another_thread_and_wait_returns_after_it():
    bg = Background()
    seen = []
    release = threading.Event()

    def job():
        release.wait(5)
        seen.append(threading.current_thread().name)

    bg.submit(job)
    assert bg.busy
    release.set()
    bg.wait()
    assert seen == ["tvblf-log-writer"] and not bg.busy
    bg.close()


def test_a_jobs_error_is_raised_by_the_next_wait_once():
    bg = Background()

    def fail():
        raise OSError(28, "No space left on device")

    bg.submit(fail)
    with pytest.raises(OSError, match="No space"):
        bg.wait()
    bg.wait()  # raised once: the thread serves the next job
    bg.submit(lambda: None)
    bg.close()


def test_submit_refuses_while_a_job_runs_or_its_error_is_unread():
    bg = Background()
    release = threading.Event()
    bg.submit(lambda: release.wait(5))
    with pytest.raises(RuntimeError, match="busy"):
        bg.submit(lambda: None)
    release.set()
    bg.wait()
    bg.submit(lambda: 1 / 0)
    while bg.busy:
        pass
    with pytest.raises(RuntimeError):
        bg.submit(lambda: None)  # the division's error has not been raised to anyone yet
    with pytest.raises(ZeroDivisionError):
        bg.close()


def test_close_ends_the_thread_after_its_last_job():
    bg = Background()
    done = []
    bg.submit(lambda: done.append(1))
    bg.close()
    assert done == [1] and not bg._thread.is_alive()
    with pytest.raises(RuntimeError, match="closed"):
        bg.submit(lambda: None)


@pytest.mark.skipif(start_writeback is None, reason="sync_file_range is Linux's")
def test_start_writeback_leaves_the_file_as_it_was(tmp_path):
    p = tmp_path / "x.bin"
    with open(p, "wb") as f:
        f.write(b"abc" * 1000)
        f.flush()
        start_writeback(f.fileno())
    assert p.read_bytes() == b"abc" * 1000


def test_hold_previous_opens_only_a_regular_file(tmp_path):
    from tvblf_cli.logs.background import hold_previous

    f = tmp_path / "old.h5"
    f.write_bytes(b"old")
    (tmp_path / "link.h5").symlink_to(f)
    (tmp_path / "dir.h5").mkdir()
    assert hold_previous(tmp_path / "missing.h5") is None
    assert hold_previous(tmp_path / "link.h5") is None  # os.replace would replace the link, not its target
    assert hold_previous(tmp_path / "dir.h5") is None
    fd = hold_previous(f)
    assert fd is not None
    try:
        assert os.read(fd, 10) == b"old"
    finally:
        os.close(fd)


def _open_fds() -> set[str]:
    return set(os.listdir("/proc/self/fd"))


@pytest.mark.skipif(not os.path.isdir("/proc/self/fd"), reason="needs /proc")
def test_a_log_written_over_another_replaces_it_and_the_old_file_is_closed_soon_after(tmp_path):
    """finish holds the previous log open across the rename and closes it on another thread: the new content is
    in place at once, and no descriptor is left behind."""
    import time

    import h5py
    import numpy as np

    from tvblf_cli.logs import LogWriter

    final = tmp_path / "x.h5"
    final.write_bytes(b"previous")
    before = _open_fds()
    w = LogWriter(final, [("time", 0, "s")], chunk_rows=4)
    w.append(np.arange(10.0).reshape(10, 1))
    w.finish()
    with h5py.File(final) as f:
        np.testing.assert_array_equal(f["time"][()], np.arange(10.0))
    deadline = time.monotonic() + 5
    while _open_fds() - before and time.monotonic() < deadline:
        time.sleep(0.01)
    assert not (_open_fds() - before)
