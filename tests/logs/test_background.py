"""The log writer's second thread: one job at a time, its error raised in the caller's thread, once."""

from __future__ import annotations

import os
import sys
import threading
import time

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


def test_start_writeback_is_there_on_linux_and_refuses_what_is_not_a_file(tmp_path):
    if not sys.platform.startswith("linux"):
        assert start_writeback is None
        return
    assert start_writeback is not None
    p = tmp_path / "x.bin"
    with open(p, "wb") as f:
        f.write(b"abc" * 1000)
        f.flush()
        assert start_writeback(f.fileno()) is True
    assert p.read_bytes() == b"abc" * 1000
    r, w = os.pipe()
    try:
        assert start_writeback(r) is False  # ESPIPE
    finally:
        os.close(r)
        os.close(w)


def _dirty_kb() -> int:
    with open("/proc/meminfo") as f:
        for line in f:
            if line.startswith("Dirty:"):
                return int(line.split()[1])
    raise AssertionError("no Dirty: line in /proc/meminfo")


@pytest.mark.skipif(start_writeback is None or not os.path.exists("/proc/meminfo"), reason="Linux's writeback")
def test_start_writeback_sends_the_dirty_pages_to_the_disk_at_once(tmp_path):
    """Without it, 64 MB stay dirty for the kernel's 30 s expiry (dirty_background well above 64 MB here); with it
    they are written out within moments."""
    p = tmp_path / "x.bin"
    block = os.urandom(1 << 20)
    with open(p, "wb") as f:
        base = _dirty_kb()
        for _ in range(64):
            f.write(block)
        f.flush()
        if _dirty_kb() - base < 32 * 1024:
            pytest.skip("writes to this folder do not show as dirty pages (tmpfs?), or something else wrote out")
        start_writeback(f.fileno())
        deadline = time.monotonic() + 5
        while _dirty_kb() - base > 16 * 1024 and time.monotonic() < deadline:
            time.sleep(0.01)
        assert _dirty_kb() - base <= 16 * 1024


def test_without_sync_file_range_there_is_no_writeback(monkeypatch):
    from tvblf_cli.logs import background

    class NoSymbol:
        pass

    monkeypatch.setattr(background.ctypes, "CDLL", lambda name: NoSymbol())
    assert background._sync_file_range() is None

    def refuse(name):
        raise OSError("no libc")

    monkeypatch.setattr(background.ctypes, "CDLL", refuse)
    assert background._sync_file_range() is None
    monkeypatch.setattr(background.sys, "platform", "darwin")
    assert background._sync_file_range() is None


def test_the_threads_do_not_hold_the_process_at_exit():
    """A job that never ends, and a close that never returns (a hung network file system): the interpreter still
    exits (both threads are daemons)."""
    import subprocess

    script = (
        "import threading, types\n"
        "import tvblf_cli.logs.background as b\n"
        "b.Background().submit(threading.Event().wait)\n"
        "b.os = types.SimpleNamespace(close=lambda fd: threading.Event().wait())\n"
        "b.close_later(123)\n"
        "print('done')\n"
    )
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0 and out.stdout.strip() == "done", out.stderr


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
