"""Run logs: atomic writes, faithful reads, clear refusals."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest

from tvblf_cli.errors import LogFormatError
from tvblf_cli.logs import LogWriter, read_log, temporary_path
from tvblf_cli.scenario import load_scenario
from tvblf_cli.sim.driver import run


@pytest.fixture(scope="module")
def small_log(tmp_path_factory):
    from tests.conftest import PAPER

    out = tmp_path_factory.mktemp("small")
    return run(load_scenario(PAPER / "fig1_tracking.yaml", ["duration=0.2"]), out).path


def test_writer_streams_blocks_and_renames_at_the_end(tmp_path):
    final = tmp_path / "x.h5"
    w = LogWriter(final, [("time", 0, "s"), ("a/b", 2, "m")], chunk_rows=4)
    for k in range(3):
        block = np.arange(15, dtype=float).reshape(5, 3) + 100 * k
        w.append(block)
        assert not final.exists() and temporary_path(final).exists()
    w.set_attrs({"schema_version": 1})
    w.finish()
    assert final.exists() and not temporary_path(final).exists()
    with h5py.File(final) as f:
        expected = np.vstack([np.arange(15, dtype=float).reshape(5, 3) + 100 * k for k in range(3)])
        np.testing.assert_array_equal(f["time"][()], expected[:, 0])
        np.testing.assert_array_equal(f["a/b"][()], expected[:, 1:])
        assert f["a/b"].attrs["units"] == "m"


def test_writer_counts_rows_and_zeroes_the_last_chunk_beyond_the_data(tmp_path):
    """10 rows in chunks of 4: two full chunks and one of 2 rows. `rows` counts every appended row, staged or
    written, also after finish; the last chunk's 2 unused rows are zero on disk (the staging buffer still holds rows
    of the previous chunk there: a log must not carry stale rows beyond its extent, and equal content must give equal
    files whatever came before)."""
    final = tmp_path / "x.h5"
    w = LogWriter(final, [("time", 0, "s"), ("a/b", 2, "m")], chunk_rows=4)
    counts = []
    for rows in (3, 3, 4):
        start = w.rows
        w.append(np.arange(start, start + rows, dtype=float)[:, None] * np.ones(3) + 1.0)
        counts.append(w.rows)
    assert counts == [3, 6, 10]
    w.set_attrs({"schema_version": 1})
    w.finish()
    assert w.rows == 10
    with h5py.File(final) as f:
        np.testing.assert_array_equal(f["time"][()], np.arange(10.0) + 1.0)
        np.testing.assert_array_equal(f["a/b"][()], (np.arange(10.0) + 1.0)[:, None] * np.ones(2))
        _, raw = f["a/b"].id.read_direct_chunk((8, 0))
        last = np.frombuffer(raw, dtype="<f8").reshape(4, 2)
        np.testing.assert_array_equal(last, [[9.0, 9.0], [10.0, 10.0], [0.0, 0.0], [0.0, 0.0]])


def test_sinks_see_every_row_once_in_order_as_staged(tmp_path):
    """What the streamed summary and the sweep's kept rows rely on: each staged row reaches every sink exactly once,
    in order, in float64, across chunk boundaries and blocks of any size."""
    seen: list[list[float]] = []
    spans: list[tuple[int, int]] = []

    def sink(views, r0, r1):
        spans.append((r0, r1))
        seen.extend(views["a/b"][r0:r1, 0].tolist())
        assert views["time"].dtype == np.float64

    w = LogWriter(tmp_path / "x.h5", [("time", 0, "s"), ("a/b", 2, "m")], chunk_rows=4, float32=("a/b",))
    other: list[int] = []
    w.add_sink(lambda views, r0, r1: other.append(r1 - r0))
    w.add_sink(sink)
    values = np.arange(11, dtype=float) + 0.1  # float32 storage must not reach the sinks: 0.1 is not a float32
    for block in (values[:3], values[3:9], values[9:]):
        w.append(block[:, None] * np.ones(3))
    w.finish()
    assert seen == values.tolist()
    assert sum(other) == 11 and all(0 <= a < b <= 4 for a, b in spans)


def test_abort_leaves_the_previous_file_untouched(tmp_path):
    final = tmp_path / "x.h5"
    final.write_bytes(b"previous")
    w = LogWriter(final, [("time", 0, "s")])
    w.append(np.zeros((3, 1)))
    w.abort()
    assert final.read_bytes() == b"previous"
    assert not temporary_path(final).exists()


def test_read_roundtrip(small_log):
    log = read_log(small_log)
    assert log.status == "completed" and len(log.time) == 200
    assert log.dataset_attrs["control/tau"]["units"] == "N m"


def test_optional_datasets_are_read_when_present(small_log):
    log = read_log(small_log, datasets=("time", "state/q"), optional=("controller/e2", "controller/no_such_signal"))
    assert set(log.data) == {"time", "state/q", "controller/e2"}
    assert log["controller/e2"].shape == log["state/q"].shape


def test_refuses_missing_file(tmp_path):
    with pytest.raises(LogFormatError, match="no such file"):
        read_log(tmp_path / "nope.h5")


def test_refuses_non_hdf5(tmp_path):
    p = tmp_path / "text.h5"
    p.write_text("hello")
    with pytest.raises(LogFormatError, match="not an HDF5 file"):
        read_log(p)


def test_refuses_foreign_hdf5(tmp_path):
    p = tmp_path / "foreign.h5"
    with h5py.File(p, "w") as f:
        f["x"] = np.zeros(3)
    with pytest.raises(LogFormatError, match="not a tvblf run log"):
        read_log(p)


def test_refuses_other_schema_version(tmp_path, small_log):
    p = tmp_path / "v9.h5"
    p.write_bytes(Path(small_log).read_bytes())
    with h5py.File(p, "a") as f:
        f.attrs["schema_version"] = 9
    with pytest.raises(LogFormatError, match="schema_version 9"):
        read_log(p)


def test_refuses_truncated_file(tmp_path, small_log):
    p = tmp_path / "trunc.h5"
    data = Path(small_log).read_bytes()
    p.write_bytes(data[: len(data) // 2])
    with pytest.raises(LogFormatError):
        read_log(p)


def test_refuses_missing_dataset(tmp_path, small_log):
    p = tmp_path / "missing.h5"
    p.write_bytes(Path(small_log).read_bytes())
    with h5py.File(p, "a") as f:
        del f["control/tau"]
    with pytest.raises(LogFormatError, match="control/tau"):
        read_log(p)


def test_rows_written_in_place_then_committed_are_the_rows_appended(tmp_path):
    """The compiled loop writes rows straight into the chunk buffer (staging) and commits them: the file and what
    the sinks see must be those of the same rows appended as a block, across chunk boundaries (chunks of 4)."""
    cols = [("time", 0, "s"), ("a/b", 2, "m"), ("c", 3, "1")]
    rows = np.arange(11 * 6, dtype=float).reshape(11, 6) + 0.5
    seen = {"append": [], "staging": []}
    a = LogWriter(tmp_path / "a.h5", cols, chunk_rows=4, sinks=[lambda v, r0, r1: seen["append"].append(
        v["c"][r0:r1].copy())])
    a.append(rows[:5])
    a.append(rows[5:])
    b = LogWriter(tmp_path / "b.h5", cols, chunk_rows=4, sinks=[lambda v, r0, r1: seen["staging"].append(
        v["c"][r0:r1].copy())])
    assert list(b.staging.spans) == [1, 2, 3]
    done = 0
    for take in (3, 1, 2, 2, 3):  # 3 + 1 fills the first chunk, 2 + 2 the second, 3 the last (partial)
        assert take <= b.room and b.staged == done % 4
        flat, offsets, _ = b.staging  # a full chunk switches buffers: taken again after each commit
        for r in range(take):
            row = rows[done + r]
            flat[offsets[0] + b.staged + r] = row[0]
            flat[offsets[1] + (b.staged + r) * 2: offsets[1] + (b.staged + r) * 2 + 2] = row[1:3]
            flat[offsets[2] + (b.staged + r) * 3: offsets[2] + (b.staged + r) * 3 + 3] = row[3:]
        b.commit(take)
        done += take
    assert a.rows == b.rows == 11
    for w in (a, b):
        w.finish()
    with h5py.File(tmp_path / "a.h5") as fa, h5py.File(tmp_path / "b.h5") as fb:
        for name in ("time", "a/b", "c"):
            np.testing.assert_array_equal(fa[name][()], fb[name][()])
    np.testing.assert_array_equal(np.vstack(seen["append"]), rows[:, 3:])
    np.testing.assert_array_equal(np.vstack(seen["staging"]), rows[:, 3:])


def test_commit_refuses_more_rows_than_the_chunk_has_room_for(tmp_path):
    w = LogWriter(tmp_path / "x.h5", [("time", 0, "s")], chunk_rows=4)
    calls = []
    w.add_sink(lambda v, r0, r1: calls.append((r0, r1)))
    w.commit(0)
    w.commit(3)
    assert w.room == 1 and calls == [(0, 3)]
    with pytest.raises(ValueError, match="room for 0..1"):
        w.commit(2)
    with pytest.raises(ValueError):
        w.commit(-1)
    w.commit(1)  # fills the chunk: written, the next chunk starts empty
    assert w.room == 4 and w.staged == 0 and w.rows == 4
    w.abort()


@pytest.mark.parametrize("block", [np.zeros((3, 2)), np.zeros((3, 4)), np.zeros(3), np.zeros((3, 3, 1))])
def test_append_refuses_a_block_of_another_width_or_shape(tmp_path, block):
    """Rows are scattered by compiled code without bounds checks: a block that is not (rows, total width) must be
    refused before it is read (here the total width is 1 + 2)."""
    w = LogWriter(tmp_path / "x.h5", [("time", 0, "s"), ("a/b", 2, "m")], chunk_rows=4)
    with pytest.raises(ValueError, match=r"expected \(rows, 3\)"):
        w.append(block)
    assert w.rows == 0
    w.abort()


def _slow_writes(monkeypatch, seconds):
    """Patch the chunk write to take ``seconds`` and to check that its buffer did not change while it ran."""
    import time

    real = LogWriter._write_chunk
    log = []

    def write_chunk(self, buf, start, valid):
        before = buf.flat.copy()
        time.sleep(seconds)
        log.append((start, valid, np.array_equal(before, buf.flat), threading.current_thread().name))
        real(self, buf, start, valid)

    import threading

    monkeypatch.setattr(LogWriter, "_write_chunk", write_chunk)
    return log


def test_a_full_chunk_is_written_on_the_writer_thread_while_the_next_fills_the_other_buffer(tmp_path, monkeypatch):
    """Rows staged while a full chunk is still being written go to the other buffer, and the chunk being written
    is not touched: the file holds every row as staged, in order."""
    log = _slow_writes(monkeypatch, 0.05)
    cols = [("time", 0, "s"), ("a/b", 2, "m")]
    w = LogWriter(tmp_path / "x.h5", cols, chunk_rows=3)
    rows = np.arange(10 * 3, dtype=float).reshape(10, 3)
    buffers = set()
    for r in range(10):
        flat, offsets, _ = w.staging
        buffers.add(flat.ctypes.data)
        flat[offsets[0] + w.staged] = rows[r, 0]
        flat[offsets[1] + 2 * w.staged: offsets[1] + 2 * w.staged + 2] = rows[r, 1:]
        w.commit(1)
    w.finish()
    assert len(buffers) == 2
    assert [entry[:3] for entry in log] == [(0, 3, True), (3, 3, True), (6, 3, True), (9, 1, True)]
    assert [entry[3] for entry in log[:3]] == ["tvblf-log-writer"] * 3  # the last, partial chunk: finish's thread
    with h5py.File(tmp_path / "x.h5") as f:
        np.testing.assert_array_equal(f["time"][()], rows[:, 0])
        np.testing.assert_array_equal(f["a/b"][()], rows[:, 1:])


def test_a_write_error_on_the_writer_thread_reaches_the_caller_and_abort_leaves_no_file(tmp_path, monkeypatch):
    import errno

    def write_chunk(self, buf, start, valid):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(LogWriter, "_write_chunk", write_chunk)
    w = LogWriter(tmp_path / "x.h5", [("time", 0, "s")], chunk_rows=2)
    w.append(np.zeros((2, 1)))  # the first chunk is handed to the thread: its error comes at the next wait
    with pytest.raises(OSError, match="No space"):
        w.append(np.zeros((2, 1)))
    w.abort()
    assert list(tmp_path.iterdir()) == []
    w2 = LogWriter(tmp_path / "y.h5", [("time", 0, "s")], chunk_rows=2)
    w2.append(np.zeros((2, 1)))
    with pytest.raises(OSError, match="No space"):
        w2.finish()  # or at finish, when no chunk follows
    w2.abort()
    assert list(tmp_path.iterdir()) == []


def test_attributes_wait_for_the_chunks_so_files_are_byte_for_byte_reproducible(tmp_path, monkeypatch):
    """Metadata written while a chunk is still on the writer's thread would land in the file in another order;
    set_attrs waits, so a slow writer thread gives the bytes of writes done in line (no thread)."""
    from tvblf_cli.logs import background

    def write(path):
        w = LogWriter(path, [("time", 0, "s"), ("a", 2, "m")], chunk_rows=4)
        w.append(np.arange(18, dtype=float).reshape(6, 3))  # the first chunk goes to the thread, 2 rows wait
        w.set_attrs({"status": "completed", "notes": "x" * 100_000})  # dense storage: file space of its own
        w.file.require_group("controller")
        w.set_attrs({"kind": "tvblf"}, where="controller")
        w.finish()
        return path.read_bytes()

    with monkeypatch.context() as m:
        m.setattr(background.Background, "submit", lambda self, job: job())  # every write done in line
        inline = write(tmp_path / "inline.h5")
    _slow_writes(monkeypatch, 0.05)
    assert write(tmp_path / "slow.h5") == inline


def test_every_full_chunk_is_followed_by_a_writeback_request_for_the_file(tmp_path, monkeypatch):
    """The writer thread asks the kernel to start writing the file out after each full chunk (Linux), so that the
    rename over a previous log finds it written; the last, partial chunk is left to the rename."""
    from tvblf_cli.logs import writer as writer_module

    calls = []
    monkeypatch.setattr(writer_module, "start_writeback", lambda fd: calls.append(fd) or True)
    w = LogWriter(tmp_path / "x.h5", [("time", 0, "s")], chunk_rows=4)
    fd = w._file.id.get_vfd_handle()
    w.append(np.arange(10.0).reshape(10, 1))  # two full chunks, two rows left
    w.finish()
    assert calls == [fd, fd]


def test_abort_drops_a_write_error_still_waiting_on_the_writer_thread(tmp_path, monkeypatch):
    """The run is being abandoned (its caller reports why): abort must not raise the thread's error, and must
    still delete the temporary file."""
    import errno

    def write_chunk(self, buf, start, valid):
        raise OSError(errno.EIO, "Input/output error")

    monkeypatch.setattr(LogWriter, "_write_chunk", write_chunk)
    w = LogWriter(tmp_path / "x.h5", [("time", 0, "s")], chunk_rows=2)
    w.append(np.zeros((2, 1)))  # handed to the thread, which fails; nobody has waited for it yet
    w.abort()
    assert list(tmp_path.iterdir()) == []
