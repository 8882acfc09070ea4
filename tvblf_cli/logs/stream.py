"""Compiled helper of :meth:`tvblf_cli.logs.LogWriter.append`: rows of a row-major block into per-dataset chunks.

A block holds one row per logged step (time, then every dataset's columns side by side); HDF5 stores each dataset in
its own chunks. (The closed loop no longer needs this: it writes its rows into the chunks itself,
:attr:`LogWriter.staging`.) Copying a dataset's columns out of a multi-megabyte row-major buffer one dataset at a time
reads the buffer once per dataset with a stride of a whole row, which the CPU's prefetchers handle badly: that copy
cost more than the whole simulated step. One compiled pass over the rows, scattering each row into every dataset's
chunk, reads the buffer once and in order (docs/performance.md). Imported lazily so that reading logs needs no numba.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True)
def split_rows(block, src0, count, dst0, col0, widths, offsets, flat):  # type: ignore[no-untyped-def]
    """Rows src0..src0+count of ``block`` into rows dst0.. of every dataset's chunk.

    Dataset d's chunk is ``flat[offsets[d] : offsets[d] + chunk_rows * widths[d]]``, row-major (rows, widths[d]);
    its columns in ``block`` start at ``col0[d]``.
    """
    for r in range(count):
        s = src0 + r
        t = dst0 + r
        for d in range(widths.shape[0]):
            w = widths[d]
            c = col0[d]
            base = offsets[d] + t * w
            for j in range(w):
                flat[base + j] = block[s, c + j]
