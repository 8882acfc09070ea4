"""Writing a run log: streamed while the run goes, atomically renamed over the target when it ends, so an
interrupted or killed run never leaves a partial file under the final name and never damages a previous log there.

Rows arrive in float64 and wait in one chunk per dataset; a full chunk goes to disk as is (``write_direct_chunk``), on
a second thread (:mod:`tvblf_cli.logs.background`) while the next rows fill a second set of chunks.
Rows come either as row-major blocks (:meth:`LogWriter.append`) or are written in place into the chunks by the
compiled loop (:meth:`LogWriter.staging`, then :meth:`LogWriter.commit`).
Chunks are sized from the run's expected rows, so a short run's file is as long as its content; storage options
(float32 for chosen datasets, shuffle + deflate) change only how values are stored. Sinks see every row in float64
as it is staged (the run summary is computed there, not by reading the file back).
"""

from __future__ import annotations

import json
import os
import time
import zlib
from functools import partial
from pathlib import Path
from typing import Any, Callable, Collection, NamedTuple, Sequence

import numpy as np

from tvblf_cli.logs.background import Background, close_later, hold_previous, start_writeback
from tvblf_cli.logs.targets import temporary_path

MAX_CHUNK_ROWS = 4096
"""Rows per chunk at most: 4096 rows of 7 float64 are 229 KB per dataset, one write per dataset per 4096 rows."""
DEFLATE_LEVEL = 1
"""gzip level of the ``deflate`` storage: level 4-6 saves < 1 % more on these data at 1.3-2.6x the time."""


class Staging(NamedTuple):
    """Where the next rows go, for a writer that fills them in place: dataset d's chunk is
    ``flat[offsets[d] : offsets[d] + chunk_rows * spans[d]]``, row-major (chunk_rows, spans[d]); a (T,) dataset has
    a span of 1. The datasets are the writer's columns, in order."""

    flat: np.ndarray
    offsets: np.ndarray
    spans: np.ndarray


Derive = Callable[[dict[str, np.ndarray]], Sequence[np.ndarray]]
"""``compute(rows) -> blocks``: see :meth:`LogWriter.derive`."""

RowSink = Callable[[dict[str, np.ndarray], int, int], None]
"""``sink(views, r0, r1)``: rows r0..r1-1 of every dataset's staged chunk (``views[name]``, float64) are new."""


def chunk_rows_for(rows_hint: int | None, max_rows: int = MAX_CHUNK_ROWS) -> int:
    """Rows per chunk for a log expected to hold ``rows_hint`` rows: the fewest chunks of at most ``max_rows`` that
    hold them, of equal size, so that the last chunk is (nearly) full and the file follows its content."""
    if rows_hint is None or rows_hint <= 0:
        return max_rows
    chunks = -(-rows_hint // max_rows)
    return -(-rows_hint // chunks)


class LogWriter:
    """Streams time-major blocks into a temporary HDF5 file; :meth:`finish` renames it to its final path.

    ``rows_hint``: the rows the run will log if it completes (chunks are sized from it; a run that stops early
    leaves its last chunk partly empty). ``float32``: names of datasets stored as float32 (rounded to nearest;
    ``time`` always stays float64). ``compression``: ``"deflate"`` stores every chunk through HDF5's standard
    shuffle and deflate filters (lossless). ``sinks``: see :data:`RowSink`.
    """

    def __init__(self, final_path: Path, columns: list[tuple[str, int, str]], chunk_rows: int | None = None,
                 rows_hint: int | None = None, float32: Collection[str] = (), compression: str | None = None,
                 sinks: Sequence[RowSink] = ()) -> None:
        import h5py

        if compression not in (None, "none", "deflate"):
            raise ValueError(f"LogWriter: compression {compression!r}; allowed: none, deflate")
        self.final_path = final_path
        self.tmp_path = temporary_path(final_path)
        self._file = h5py.File(self.tmp_path, "w")
        self._columns = columns
        self._datasets = []
        self.chunk_rows = cr = chunk_rows or chunk_rows_for(rows_hint)
        self._deflate = compression == "deflate"
        self._sinks = list(sinks)
        self._written = 0
        self._staged = 0
        # Every dataset's next chunk, side by side in one flat buffer (rows not yet on disk wait here). Two such
        # buffers: while a full one goes to disk on the writer's thread, the loop fills the other.
        spans = [max(width, 1) for _, width, _ in columns]
        self._spans = np.array(spans, dtype=np.int64)
        self._col0 = np.concatenate([[0], np.cumsum(spans)[:-1]]).astype(np.int64)
        self._offsets = self._col0 * cr
        for name, width, units in columns:
            shape = (0,) if width == 0 else (0, width)
            maxshape = (None,) if width == 0 else (None, width)
            chunks = (cr,) if width == 0 else (cr, width)
            single = name in float32 and name != "time"
            filters = {"shuffle": True, "compression": "gzip", "compression_opts": DEFLATE_LEVEL} if self._deflate else {}
            ds = self._file.create_dataset(name, shape=shape, maxshape=maxshape, chunks=chunks,
                                           dtype="f4" if single else "f8", **filters)
            ds.attrs["units"] = units
            self._datasets.append(ds)
        self._buffers = [_Chunks(columns, self._offsets, spans, cr, float32) for _ in range(2)]
        self._buf = self._buffers[0]
        self._thread: Background | None = None
        self._derived: list[_Derived] = []
        self._derived_seconds = 0.0

    @property
    def rows(self) -> int:
        """Rows appended so far (written or staged)."""
        return self._written + self._staged

    @property
    def staged(self) -> int:
        """Rows waiting in the current chunk: the next row goes to row ``staged`` of every dataset's chunk."""
        return self._staged

    @property
    def room(self) -> int:
        """Rows the current chunk still takes (at least 1: a full chunk is written as soon as it fills)."""
        return self.chunk_rows - self._staged

    @property
    def columns(self) -> list[tuple[str, int, str]]:
        return list(self._columns)

    @property
    def staging(self) -> Staging:
        """The chunk buffer, for writing rows in place; :meth:`commit` them after. A commit that fills the chunk
        hands it to the writer's thread and switches to the other buffer: take ``staging`` again after each commit."""
        return Staging(self._buf.flat, self._offsets, self._spans)

    @property
    def file(self) -> Any:
        """The open HDF5 file, once every chunk handed to the writer's thread is on disk."""
        self._drain()
        return self._file

    def add_sink(self, sink: RowSink) -> None:
        self._sinks.append(sink)

    def append(self, block: np.ndarray) -> None:
        """Append rows of a (rows, total width) block; columns are taken in the order given at construction.

        Rows are scattered into every dataset's next chunk in one compiled pass (:mod:`tvblf_cli.logs.stream`), and a
        full chunk goes to disk as is with ``write_direct_chunk``: HDF5's general write path (selections, chunk
        cache, a second copy) cost about twice as much per byte (docs/performance.md). Memory stays at two chunks
        of every dataset whatever the run's length; rows short of a chunk are written by :meth:`finish`.
        """
        from tvblf_cli.logs.stream import split_rows

        block = np.ascontiguousarray(block, dtype=np.float64)
        rows = block.shape[0]
        if rows and (block.ndim != 2 or block.shape[1] != int(self._spans.sum())):
            raise ValueError(f"LogWriter.append: expected (rows, {int(self._spans.sum())}), got {block.shape}")
        pos = 0
        while pos < rows:
            take = min(self.room, rows - pos)
            split_rows(block, pos, take, self._staged, self._col0, self._spans, self._offsets, self._buf.flat)
            self.commit(take)
            pos += take

    def commit(self, rows: int) -> None:
        """Rows ``staged .. staged + rows - 1`` of every dataset's chunk now hold data (written in place through
        :attr:`staging`, or by :meth:`append`): the sinks see them, and a chunk they fill goes to disk."""
        if getattr(self, "_ended", False) and rows:
            raise ValueError("LogWriter.commit: rows after end_rows()")
        if not 0 <= rows <= self.room:
            raise ValueError(f"LogWriter.commit: {rows} rows; the chunk has room for 0..{self.room}")
        if rows == 0:
            return
        buf = self._buf
        for sink in self._sinks:
            sink(buf.views, self._staged, self._staged + rows)
        self._staged += rows
        if self._staged == self.chunk_rows:
            # The full chunk goes to disk on the writer's thread while the loop fills the other buffer (the compiled
            # loop releases the GIL). The other buffer's own write, one chunk earlier, must be done first.
            if self._thread is None:
                self._thread = Background()
            self._thread.wait()
            self._thread.submit(partial(self._write_out, buf, self._written, self.chunk_rows))
            self._written += self.chunk_rows
            self._buf = self._buffers[1] if buf is self._buffers[0] else self._buffers[0]
            self._staged = 0

    def _write_out(self, buf: "_Chunks", start: int, valid: int) -> None:
        """The writer thread's job: one full chunk of every dataset, then the kernel is asked to start writing the
        file out (see :data:`tvblf_cli.logs.background.start_writeback`)."""
        self._write_chunk(buf, start, valid)
        if start_writeback is not None:
            start_writeback(self._file.id.get_vfd_handle())

    def _drain(self) -> None:
        """Wait until every chunk handed to the writer's thread is on disk; its error, if any, is raised here."""
        if self._thread is not None:
            self._thread.wait()

    def _write_chunk(self, buf: "_Chunks", start: int, valid: int) -> None:
        """Write the first ``valid`` rows of ``buf`` as rows ``start ..`` of every dataset (valid < chunk_rows: the
        last chunk)."""
        end = start + valid
        for ds, (_, width, _), chunk, single in zip(self._datasets, self._columns, buf.chunks, buf.single):
            dsid = ds.id  # the low-level calls: h5py's Dataset.resize costs ~10 us of Python per call
            dsid.set_extent((end,) if width == 0 else (end, width))
            if valid < len(chunk):
                chunk[valid:] = 0.0  # beyond the dataset's extent: never read, zero so files are reproducible
            data: Any = chunk
            if single is not None:
                np.copyto(single, chunk, casting="same_kind")  # IEEE round to nearest
                data = single
            if self._deflate:
                data = _shuffle_deflate(data)
            dsid.write_direct_chunk((start,) if width == 0 else (start, 0), data)
        if self._derived:
            self._write_derived(buf, start, valid)

    def _flush_rows(self) -> None:
        """Write the staged rows as a last, partial chunk (only :meth:`finish` calls this: nothing may follow)."""
        self._drain()
        if self._staged:
            self._write_chunk(self._buf, self._written, self._staged)
            self._written += self._staged
            self._staged = 0

    def end_rows(self) -> None:
        """No more rows: the staged ones (and their derived rows, :meth:`derive`) go to disk now, so that the file
        can be read back from :attr:`file` before :meth:`finish`."""
        self._flush_rows()
        self._ended = True

    def derive(self, columns: Sequence[tuple[str, int, str]], compute: "Derive", inputs: Sequence[str],
               float32: bool = False) -> None:
        """Datasets computed from the logged rows, chunk by chunk as each chunk goes to disk (on the writer's
        thread while the loop fills the next chunk, so that the run's wall time does not pay for them).

        ``compute(rows)`` gets ``rows[name]`` for each name in ``inputs``: the chunk's valid rows of that streamed
        dataset *as stored* (float32 where so stored: what a read-back of the file gives) and returns one array per
        column, in order, of as many rows. Rows are independent of the chunking (a row's values from its own input
        row only), so the result is what the same function gives on the whole log read back. The datasets get the
        streamed ones' chunk rows and filters; declare them before the first row."""
        if self.rows:
            raise ValueError("LogWriter.derive: declare derived datasets before the first row")
        names = [name for name, _, _ in self._columns]
        index = [names.index(name) for name in inputs]  # ValueError for an unknown input: a caller's bug
        cr = self.chunk_rows
        datasets, pads = [], []
        for name, width, units in columns:
            filters = {"shuffle": True, "compression": "gzip", "compression_opts": DEFLATE_LEVEL} if self._deflate else {}
            dtype = "f4" if float32 else "f8"
            ds = self._file.create_dataset(name, shape=(0,) if width == 0 else (0, width),
                                           maxshape=(None,) if width == 0 else (None, width),
                                           chunks=(cr,) if width == 0 else (cr, width), dtype=dtype, **filters)
            ds.attrs["units"] = units
            datasets.append((ds, width))
            pads.append(np.zeros((cr,) if width == 0 else (cr, width), dtype=dtype))
        self._derived.append(_Derived(compute, list(zip(inputs, index)), datasets, pads))

    @property
    def derived_seconds(self) -> float:
        """Seconds spent computing the derived datasets so far (most of them on the writer's thread)."""
        return self._derived_seconds

    def _write_derived(self, buf: "_Chunks", start: int, valid: int) -> None:
        """Every derived dataset's rows ``start .. start + valid - 1`` from ``buf``'s rows, as whole chunks written
        directly like the streamed ones (not ``ds[a:b] = v``: that goes through HDF5's chunk cache, which h5py 3.16
        sizes at 8 MiB per dataset and which fills to it, ~50 MB for the six task/ datasets of a long run;
        docs/tasks.md, "Memory")."""
        started = time.perf_counter()
        end = start + valid
        for derived in self._derived:
            rows = {}
            for name, i in derived.inputs:
                single = buf.single[i]
                rows[name] = (single if single is not None else buf.chunks[i])[:valid]
            blocks = derived.compute(rows)
            for (ds, width), pad, values in zip(derived.datasets, derived.pads, blocks):
                pad[:valid] = values  # to f4 if stored so: round to nearest, as HDF5 would
                pad[valid:] = 0.0  # beyond the dataset's extent: never read, zero so files are reproducible
                data: Any = _shuffle_deflate(pad) if self._deflate else pad
                ds.id.set_extent((end,) if width == 0 else (end, width))
                ds.id.write_direct_chunk((start,) if width == 0 else (start, 0), data)
        self._derived_seconds += time.perf_counter() - started

    def set_attrs(self, attrs: dict[str, Any], where: str = "/") -> None:
        self._drain()  # metadata after the chunks, in the same order as without the thread (reproducible files)
        target = self._file[where] if where != "/" else self._file
        for key, value in attrs.items():
            target.attrs[key] = _attr_value(value)

    def finish(self) -> Path:
        self._flush_rows()
        self._stop_thread()
        self._file.flush()
        self._file.close()
        # os.replace, not a cheaper rename-aside: over an existing log, ext4 (auto_da_alloc) writes the new file's
        # blocks out before the rename is committed, so a power cut leaves the old log or the complete new one. The
        # writer thread's start_writeback has written most of it by now. The previous log is held open across the
        # rename, so that freeing it happens on another thread (docs/performance.md, section 7).
        previous = hold_previous(self.final_path)
        try:
            os.replace(self.tmp_path, self.final_path)
        finally:
            if previous is not None:
                close_later(previous)
        return self.final_path

    def _stop_thread(self) -> None:
        """End the writer's thread (after its last job; that job's error is raised here)."""
        if self._thread is not None:
            thread, self._thread = self._thread, None
            thread.close()

    def abort(self) -> None:
        """Close and delete the temporary file. A write error still pending on the writer's thread is dropped: the
        run is abandoned (its caller reports why)."""
        try:
            try:
                self._stop_thread()
            except Exception:
                pass
            self._file.close()
        finally:
            self.tmp_path.unlink(missing_ok=True)


class _Derived(NamedTuple):
    """Datasets computed from the streamed rows (:meth:`LogWriter.derive`): the function, its inputs (name, column
    index), the datasets (with their widths) and one zero-padded chunk of each, reused."""

    compute: Derive
    inputs: list[tuple[str, int]]
    datasets: list[tuple[Any, int]]
    pads: list[np.ndarray]


class _Chunks:
    """One chunk of every dataset, side by side in one flat float64 buffer (see :class:`Staging`)."""

    def __init__(self, columns: list[tuple[str, int, str]], offsets: np.ndarray, spans: list[int], rows: int,
                 float32: Collection[str]) -> None:
        self.flat = np.zeros(sum(spans) * rows)
        self.chunks: list[np.ndarray] = []
        self.single: list[np.ndarray | None] = []
        self.views: dict[str, np.ndarray] = {}
        for (name, width, _), off, span in zip(columns, offsets, spans):
            shape = (rows,) if width == 0 else (rows, width)
            chunk = self.flat[off:off + rows * span].reshape(shape)
            self.chunks.append(chunk)
            self.single.append(np.zeros(shape, dtype=np.float32) if name in float32 and name != "time" else None)
            self.views[name] = chunk


def _shuffle_deflate(chunk: np.ndarray) -> bytes:
    """A chunk as HDF5's shuffle filter then its deflate filter store it: byte k of every element together
    (H5Z_FILTER_SHUFFLE), then a zlib stream (H5Z_FILTER_DEFLATE). Done here so that full chunks still bypass HDF5's
    chunk cache; any HDF5 reader (h5py, MATLAB's h5read) undoes both filters."""
    size = chunk.dtype.itemsize
    shuffled = np.ascontiguousarray(chunk.reshape(-1).view(np.uint8).reshape(-1, size).T)
    return zlib.compress(shuffled, DEFLATE_LEVEL)  # type: ignore[arg-type]  # an ndarray is a buffer


def _attr_value(value: Any) -> Any:
    if value is None:
        return ""
    if isinstance(value, np.ndarray) and value.dtype.kind == "U":  # HDF5 has no fixed-width UCS-4: UTF-8 strings
        import h5py

        return value.astype(h5py.string_dtype())
    if isinstance(value, (dict, list, tuple)) and not (
        isinstance(value, (list, tuple)) and value and all(isinstance(v, (int, float)) for v in value)
    ):
        return json.dumps(value)
    return value
