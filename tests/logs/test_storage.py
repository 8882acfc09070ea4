"""How a log stores its values: chunks sized by the run, float32 and shuffle + deflate options. Content is checked
against the default float64 log of the same run (a second source), read with plain h5py."""

from __future__ import annotations

import shutil
import subprocess

import h5py
import numpy as np
import pytest

from tests.conftest import PAPER
from tvblf_cli.errors import ScenarioError
from tvblf_cli.logs import LogWriter, read_log
from tvblf_cli.logs.writer import chunk_rows_for
from tvblf_cli.scenario import load_scenario
from tvblf_cli.sim.driver import run


def _run(tmp_path, sub, *overrides):
    out = tmp_path / sub
    return run(load_scenario(PAPER / "fig1_tracking.yaml", ["duration=0.6", *overrides]), out).path


def _datasets(path):
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: out.__setitem__(name, obj[()]) if isinstance(obj, h5py.Dataset) else None)
    return out


@pytest.fixture(scope="module")
def plain(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("plain"), "plain")


def test_chunks_tile_the_expected_rows():
    assert chunk_rows_for(1) == 1 and chunk_rows_for(290) == 290 and chunk_rows_for(4096) == 4096
    assert chunk_rows_for(4097) == 2049  # two chunks, the second one row short, not 4095
    assert chunk_rows_for(20000) == 4000
    assert chunk_rows_for(None) == 4096


def test_a_short_log_is_as_long_as_its_content(tmp_path):
    """290 and 2000 rows: the difference in file size is the difference in data (1710 rows of every dataset), and
    what is left is a constant of metadata and attributes (scenario text, provenance), not pre-allocated chunks."""
    small = _run(tmp_path, "a", "duration=0.29")
    large = _run(tmp_path, "b", "duration=2.0")
    data = _datasets(small)
    row_bytes = sum(a.dtype.itemsize * (a.shape[1] if a.ndim == 2 else 1) for a in data.values())
    s_small, s_large = small.stat().st_size, large.stat().st_size
    assert s_large - s_small == pytest.approx(1710 * row_bytes, rel=0.01)
    overhead = s_small - 290 * row_bytes
    assert 0 < overhead < 150_000, overhead


def test_deflate_is_lossless_and_standard(tmp_path, plain):
    packed = _run(tmp_path, "deflate", "simulation.log_compression=deflate")
    want, got = _datasets(plain), _datasets(packed)
    assert sorted(got) == sorted(want)
    for name in want:
        assert got[name].dtype == want[name].dtype
        np.testing.assert_array_equal(got[name], want[name], err_msg=name)
    with h5py.File(packed, "r") as f:
        ds = f["state/q"]
        assert ds.compression == "gzip" and ds.shuffle
        plist = ds.id.get_create_plist()
        ids = [plist.get_filter(i)[0] for i in range(plist.get_nfilters())]
        assert ids == [h5py.h5z.FILTER_SHUFFLE, h5py.h5z.FILTER_DEFLATE]  # HDF5's built-in filters 2 and 1
    # The log less its task/ group (the flange's pose, computed after the run: smooth full-mantissa data that deflate
    # shrinks far less, held below to being compressed at all) is as much smaller as before the group existed
    def task_bytes(path):
        with h5py.File(path, "r") as f:
            return sum(f[n].id.get_storage_size() for n in _datasets(path) if n.startswith("task/"))

    assert packed.stat().st_size - task_bytes(packed) < 0.65 * (plain.stat().st_size - task_bytes(plain))
    assert task_bytes(packed) < 0.95 * task_bytes(plain)


def test_float32_all_halves_the_log_and_rounds_to_nearest(tmp_path, plain):
    single = _run(tmp_path, "f32", "simulation.log_float32=all")
    want, got = _datasets(plain), _datasets(single)
    assert got["time"].dtype == np.float64
    np.testing.assert_array_equal(got["time"], want["time"])
    for name in want:
        if name == "time":
            continue
        assert got[name].dtype == np.float32, name
        if name.startswith("task/"):  # computed after the run from the logged (here float32) joint positions
            scale = max(1.0, float(np.abs(want[name]).max()))
            np.testing.assert_allclose(got[name], want[name], rtol=0, atol=1e-5 * scale, err_msg=name)
            continue
        np.testing.assert_array_equal(got[name], want[name].astype(np.float32), err_msg=name)
    # half of every value's 8 bytes saved, time's excepted; the file's constant part (metadata, attributes) stays
    rows = len(want["time"])
    saved = sum(a.nbytes for name, a in want.items() if name != "time") / 2
    # (to within 1 % or a few of HDF5's 2 KiB metadata blocks, which land differently among datasets of other sizes)
    assert plain.stat().st_size - single.stat().st_size == pytest.approx(saved, rel=0.01, abs=8192)
    assert saved / (rows * sum(a.itemsize * a[0].size for a in want.values())) > 0.49
    log = read_log(single)  # tvblf's reader widens exactly
    assert log["state/q"].dtype == np.float64
    np.testing.assert_array_equal(log["state/q"], want["state/q"].astype(np.float32).astype(np.float64))


def test_float32_for_chosen_datasets_and_groups(tmp_path, plain):
    mixed = _run(tmp_path, "mixed", "simulation.log_float32=[controller, state/ddq]")
    with h5py.File(mixed, "r") as f:
        kinds = {}
        f.visititems(lambda name, obj: kinds.__setitem__(name, obj.dtype) if isinstance(obj, h5py.Dataset) else None)
    singles = sorted(name for name, dt in kinds.items() if dt == np.float32)
    assert singles == sorted(["state/ddq"] + [n for n in kinds if n.startswith("controller/")])
    assert len(singles) > 2


def test_storage_options_leave_the_printed_summary_unchanged(tmp_path):
    """The summary is computed from the rows in float64 as they stream, whatever the storage."""
    from tvblf_cli.analysis.streaming import SummaryWatch

    results = []
    for sub, extra in (("s64", []), ("s32", ["simulation.log_float32=all", "simulation.log_compression=deflate"])):
        watch = SummaryWatch()
        run(load_scenario(PAPER / "fig1_tracking.yaml", ["duration=1.5", *extra]), tmp_path / sub, watch=watch)
        results.append(watch.summary.result()[1])
    for key in results[0]:
        np.testing.assert_array_equal(results[0][key], results[1][key])


def test_a_misspelt_dataset_is_refused_before_running(tmp_path):
    loaded = load_scenario(PAPER / "fig1_tracking.yaml", ["duration=0.1", "simulation.log_float32=[state/qq]"])
    with pytest.raises(ScenarioError, match=r"simulation.log_float32: 'state/qq' is not a dataset.*state/ddq"):
        run(loaded, tmp_path)
    assert not list(tmp_path.glob("*.h5"))


def test_time_cannot_be_float32():
    with pytest.raises(ScenarioError, match="log_float32"):
        load_scenario(PAPER / "fig1_tracking.yaml", ["simulation.log_float32=[time]"])


def test_writer_pads_a_partial_last_chunk_of_a_compressed_log(tmp_path):
    """A run that stops early leaves its last chunk partly empty; the rows written are still the rows appended."""
    final = tmp_path / "x.h5"
    w = LogWriter(final, [("time", 0, "s"), ("a/b", 2, "m")], rows_hint=10, compression="deflate",
                  float32={"a/b"})
    block = np.arange(21, dtype=float).reshape(7, 3) / 3.0
    w.append(block)
    w.finish()
    with h5py.File(final) as f:
        np.testing.assert_array_equal(f["time"][()], block[:, 0])
        np.testing.assert_array_equal(f["a/b"][()], block[:, 1:].astype(np.float32))
        assert f["a/b"].chunks == (10, 2)


@pytest.mark.skipif(shutil.which("h5dump") is None, reason="h5dump (Debian's hdf5-tools) is not installed")
def test_another_hdf5_build_reads_the_small_logs_value_for_value(tmp_path, plain):
    """MATLAB's h5read wraps its own, older build of the HDF5 C library (1.8/1.10 series). h5dump of Debian's
    hdf5-tools (1.10.x here, not the 2.x that h5py bundles) is such a build: it must read a float32 + shuffle + deflate
    log, and its raw dump must be the bytes h5py reads. `.ci/run` does not install it; run locally."""
    packed = _run(tmp_path, "both", "simulation.log_float32=all", "simulation.log_compression=deflate")
    want = _datasets(packed)
    for name in ("time", "state/q", "control/tau", "estimate/n_hat"):
        raw = tmp_path / "dump.bin"
        res = subprocess.run(["h5dump", "-d", f"/{name}", "-b", "LE", "-o", str(raw), str(packed)],
                             capture_output=True, text=True)
        assert res.returncode == 0, res.stderr
        got = np.frombuffer(raw.read_bytes(), dtype=want[name].dtype.newbyteorder("<"))
        np.testing.assert_array_equal(got, want[name].reshape(-1), err_msg=name)


@pytest.mark.parametrize("compression,float32", [(None, False), ("deflate", True)])
def test_derived_datasets_are_computed_chunk_by_chunk_from_the_rows_as_stored(tmp_path, compression, float32):
    """LogWriter.derive (the task/ group's path): each chunk's derived rows come from its rows as stored (float32
    where so stored), a partial last chunk included, and are stored with the writer's filters: the file holds what
    the function gives on the whole dataset read back. Declaring after the first row is refused."""
    rows, cr = 10, 4
    path = tmp_path / "d.h5"
    writer = LogWriter(path, [("time", 0, "s"), ("a", 2, "m")], chunk_rows=cr, compression=compression,
                       float32=("a",) if float32 else ())
    calls = []

    def compute(block):
        calls.append(len(block["a"]))
        a = np.asarray(block["a"], dtype=np.float64)
        return [np.stack([a[:, 0] * 3.0, np.sin(a[:, 1]), block["time"]], axis=1), np.hypot(a[:, 0], a[:, 1])]

    writer.derive([("task/x", 3, "m"), ("task/r", 0, "m")], compute, ("time", "a"), float32=float32)
    values = np.random.default_rng(1).normal(size=(rows, 3))
    writer.append(values[:7])
    with pytest.raises(ValueError, match="before the first row"):
        writer.derive([("task/y", 0, "m")], compute, ("a",))
    writer.append(values[7:])
    writer.finish()
    assert calls == [4, 4, 2]
    with h5py.File(path) as f:
        want = compute({"time": f["time"][()], "a": f["a"][()]})
        for name, expect in zip(("task/x", "task/r"), want):
            got = f[name][()]
            assert got.dtype == (np.float32 if float32 else np.float64) and f[name].attrs["units"] == "m"
            assert f[name].compression == ("gzip" if compression else None)
            assert np.array_equal(got, expect.astype(got.dtype)), name
