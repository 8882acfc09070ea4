"""The log writer's second thread: one job at a time, its error raised in the caller's thread, once."""

from __future__ import annotations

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
