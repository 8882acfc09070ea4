"""Interruptions with real signals to a real `tvblf run` process.

SIGINT and SIGTERM end the run at the next chunk boundary with the log written (status 'interrupted') and exit
128 + signal; SIGKILL cannot be handled, so the atomic rename is what protects the target: the previous file there
is untouched and nothing partial appears under the final name. Every wait is bounded.
"""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from tvblf_cli.logs import read_log
from tests.conftest import PAPER

SCENARIO = PAPER / "fig1_tracking.yaml"
# An hour of simulated time: 3.6 M steps, ~16 s of wall time here at ~4.5 us a step (600 s were ~3 s, only ~5x the
# half second the test waits before its signal), so the signal lands mid-run on any machine within ~30x of this one;
# the run is interrupted, so the test pays only for what it waits. log_every keeps the file small.
LONG = ("duration=3600", "simulation.log_every=10")
START_TIMEOUT = 240.0
"""Seconds for the process to build the plant and open its temporary log (a cold numba cache compiles first)."""
EXIT_TIMEOUT = 120.0
"""Seconds for the process to reach the next chunk boundary, write the log and exit (the first chunk may still
include compiling the loop)."""


def _start(out: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "tvblf_cli", "run", str(SCENARIO), *LONG, *extra, "--out", str(out),
                             "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=out.parent)


def _wait_for_temporary(proc: subprocess.Popen, out: Path) -> Path:
    """Poll for the hidden temporary log `.fig1_tracking.h5.tmp-PID`: once it exists the run is in its loop."""
    tmp = out / f".fig1_tracking.h5.tmp-{proc.pid}"
    deadline = time.monotonic() + START_TIMEOUT
    while not tmp.exists():
        if proc.poll() is not None:
            raise AssertionError(f"process ended early ({proc.returncode}): {proc.stderr.read()}")
        if time.monotonic() > deadline:
            proc.kill()
            proc.wait(timeout=30)
            raise AssertionError(f"no temporary log after {START_TIMEOUT} s")
        time.sleep(0.05)
    time.sleep(0.5)  # a few chunks in (or still compiling the loop: the flag waits for the first chunk boundary)
    return tmp


def _finish(proc: subprocess.Popen) -> tuple[int, str, str]:
    try:
        out, err = proc.communicate(timeout=EXIT_TIMEOUT)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate(timeout=30)
        raise AssertionError(f"process did not exit within {EXIT_TIMEOUT} s of the signal") from None
    return proc.returncode, out, err


def _run_over_previous_log(tmp_path):  # type: ignore[no-untyped-def]
    """Start a long run whose target already holds a previous log; return once it is inside its loop."""
    out = tmp_path / "out"
    out.mkdir()
    final = out / "fig1_tracking.h5"
    final.write_bytes(b"the previous log")
    proc = _start(out)
    return out, final, proc, _wait_for_temporary(proc, out)


@pytest.mark.parametrize("signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)], ids=["SIGINT", "SIGTERM"])
def test_signal_writes_interrupted_log(tmp_path, signum, code):
    out, final, proc, tmp = _run_over_previous_log(tmp_path)
    assert final.read_bytes() == b"the previous log"  # untouched while the run goes
    proc.send_signal(signum)
    rc, stdout, stderr = _finish(proc)
    assert rc == code, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "interrupted by" in lines[0] and signum.name in lines[0], stderr
    assert "Traceback" not in stderr
    assert stdout.strip() == str(final)
    assert not tmp.exists()
    assert sorted(p.name for p in out.iterdir()) == ["fig1_tracking.h5"]
    log = read_log(final)
    assert log.status == "interrupted"
    assert log.attrs["status_reason"].startswith(f"{signum.name} at t = ")
    steps = log.attrs["steps"]
    # stopped before the end (at step 0 when the signal came while the loop was still being compiled: the loop reads
    # the stop flag before its first step)
    assert 0 <= steps < 3_600_000
    # The log ends where the run stopped: the last row is the last logged step before `steps`.
    assert log.attrs["status_time"] == pytest.approx(steps * 0.001, abs=1e-9)
    assert len(log.time) == -(-steps // 10)
    if len(log.time):
        assert log.time[-1] == pytest.approx((len(log.time) - 1) * 0.01, abs=1e-9)
    for name, arr in log.data.items():
        assert len(arr) == len(log.time), name
        assert np.all(np.isfinite(arr)), name


def test_sigkill_leaves_previous_file_untouched(tmp_path):
    out, final, proc, tmp = _run_over_previous_log(tmp_path)
    proc.send_signal(signal.SIGKILL)
    rc, _, _ = _finish(proc)
    assert rc == -signal.SIGKILL
    assert final.read_bytes() == b"the previous log"
    # The only other trace is the hidden temporary file of the killed process (never under the final name).
    assert sorted(p.name for p in out.iterdir()) == sorted(["fig1_tracking.h5", tmp.name])

