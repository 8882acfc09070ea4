"""`tvblf bench --quick --json` produces complete, self-consistent output. Timing itself is not tested (flaky)."""

from __future__ import annotations

import json
import math
import statistics

import numpy as np
import pytest

from tvblf_cli.laws import registry
from tests.conftest import EXAMPLES, ROOT


@pytest.mark.slow  # every row of the bench, ~80 s on 2 cores: run with -m slow (docs/testing.md)
def test_quick_bench_writes_wellformed_json(tmp_path, run_cli):
    out = tmp_path / "bench.json"
    # from the repository root, as a user runs it: the default scenario is scenarios/paper/fig1_tracking.yaml there
    proc = run_cli("bench", "--quick", "--json", str(out), cwd=ROOT, timeout=400)
    assert proc.returncode == 0, proc.stderr
    assert "bare mj_step" in proc.stdout and "targets" in proc.stdout
    res = json.loads(out.read_text())
    for key in ("machine", "load_average_before", "load_average_after", "bare_step_us", "controllers", "process",
                "startup", "memory", "targets", "scenario_simulated_s"):
        assert key in res, key
    assert res["quick"] is True
    bare = res["bare_step_us"]
    assert math.isfinite(bare) and bare > 0
    # Every registered law and every example law file is benchmarked (found by the registry and by the files,
    # not from a list in bench.py).
    laws = set(registry.kinds()) | {p.stem for p in EXAMPLES.glob("plugin_*.yaml")}
    assert set(res["controllers"]) == laws
    for kind, row in res["controllers"].items():
        for tag in ("log", "nolog"):
            us = row[f"{tag}_step_us"]
            assert math.isfinite(us) and us > 0, (kind, tag)
            # The ratio is defined as loop cost / bare cost; 1e-9 relative covers float formatting only.
            assert math.isclose(row[f"{tag}_ratio"], us / bare, rel_tol=1e-9), (kind, tag)
            assert math.isclose(row[f"{tag}_steps_per_s"], 1e6 / us, rel_tol=1e-9), (kind, tag)
            assert row[f"{tag}_status"] in ("completed", "diverged")
    mem = res["memory"]
    assert mem["long_exit_code"] == 0 and mem["long_peak_rss_mb"] > 0 and mem["long_log_mb"] > 0
    assert res["process"]["process_s"] > 0
    # issue 18: the whole process's marginal step, per log_every, as a ratio to the bare step of the same repeat
    marginal = res["marginal"]["by_log_every"]
    assert set(marginal) == {"1", "10"}
    for row in marginal.values():
        for rep in row["repeats"]:
            assert math.isclose(rep["ratio"], rep["marginal_us"] / rep["bare_us"], rel_tol=1e-9)
        extra = res["marginal"]["extra_steps"]
        for rep in row["repeats"]:
            assert math.isclose(rep["marginal_us"], (rep["long_s"] - rep["short_s"]) / extra * 1e6, rel_tol=1e-9)
        assert row["ratio"] == statistics.median(rep["ratio"] for rep in row["repeats"])
        assert all(rep["bare_drift"] >= 0 for rep in row["repeats"])  # |before - after| / min: bracketed
        assert row["bare_drift"] == statistics.median(rep["bare_drift"] for rep in row["repeats"])
    main = res["controllers"][res["scenario_controller"]]
    assert 0 < main["log_summary_share"] < 1 and main["log_summary_us"] > 0
    assert all(set(t) == {"target", "value", "limit", "met"} for t in res["targets"])
    # One "any kind within 2x" target per compiled law, plus the main law's two ratio targets, the plugin-vs-built-in
    # target and the plain-Python law's target.
    from tvblf_cli.experiments.bench import PYTHON_LAWS

    n_python = len(set(PYTHON_LAWS) & laws)
    assert sum("with logging" in t["target"] for t in res["targets"]) == len(laws) - n_python + 1 + 1 + n_python
    assert sum("marginal step" in t["target"] for t in res["targets"]) == 2
    assert any("streamed run summary" in t["target"] for t in res["targets"])
    # issue 25: a row per reference kind, the Cartesian one included, each with its target beside the sinusoid
    refs = res["references"]
    assert set(refs) == {"sinusoid", "waypoints", "fourier", "file", "cartesian"}
    assert all(row["status"] == "completed" and row["table_bytes"] > 0 for row in refs.values())
    assert sum(t["target"].startswith("trajectory ") for t in res["targets"]) == len(refs) - 1
    assert "reference kinds (issue 25)" in proc.stdout and "cartesian" in proc.stdout


# ---------------------------------------------------------------------------------------------------------------
# The properties the bench's memory numbers rest on: streaming in chunks changes nothing, and memory stays flat.


def _datasets(path):
    from tvblf_cli.logs import read_log

    log = read_log(path)
    return log.data


def test_log_streamed_in_chunks_reads_back_identical_to_one_written_at_once(tmp_path, write_scenario, monkeypatch):
    """Compiled loop restarted every 300 steps, HDF5 chunks of 128 rows straddling those appends, versus one call
    of the loop for the whole run and one (partial) chunk: every dataset bit-identical."""
    from tvblf_cli import logs as logio
    from tvblf_cli.sim import driver as simulate
    from tvblf_cli.scenario import load_scenario

    path = write_scenario({"duration": 1.0}, name="stream.yaml")

    class SmallChunks(logio.LogWriter):
        def __init__(self, final_path, columns, **kwargs):  # 128-row chunks whatever the run's length
            kwargs.pop("rows_hint", None)
            super().__init__(final_path, columns, chunk_rows=128, **kwargs)

    monkeypatch.setattr(simulate, "CHUNK_STEPS", 10**6)
    whole = _datasets(simulate.run(load_scenario(path), tmp_path / "whole").path)
    monkeypatch.setattr(simulate, "CHUNK_STEPS", 300)
    monkeypatch.setattr(simulate, "LogWriter", SmallChunks)
    streamed = _datasets(simulate.run(load_scenario(path), tmp_path / "streamed").path)
    assert len(whole["time"]) == 1000
    assert whole.keys() == streamed.keys()
    for name in whole:
        assert np.array_equal(whole[name], streamed[name]), name


def _peak_rss_mb(args, cwd) -> float:
    from tvblf_cli.experiments.bench import tvblf_peak_rss

    code, _, rss, err = tvblf_peak_rss(["run", *map(str, args)], cwd=cwd)
    assert code == 0, err
    return rss


def test_child_peak_rss_is_the_childs_own():
    """wait4's ru_maxrss of a child counts what the parent had resident when it forked; the VmHWM the child reports
    does not: with 400 MB more resident here, a 0.1 s run still reports what it reports from a small parent."""
    import numpy as np

    from tests.conftest import PAPER
    from tvblf_cli.experiments.bench import tvblf_peak_rss

    args = ["run", str(PAPER / "fig1_tracking.yaml"), "duration=0.1", "--quiet", "--out"]
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        tvblf_peak_rss(args + [tmp])  # warm: a first run may still compile (LLVM's memory) or fill caches
        before = tvblf_peak_rss(args + [tmp])[2]
        ballast = np.ones(400 * 2**20 // 8)  # touched: resident in this process
        after = tvblf_peak_rss(args + [tmp])[2]
        del ballast
    assert 20 < before < 1000 and abs(after - before) < 25, (before, after)


def test_memory_does_not_grow_with_duration(tmp_path, write_scenario):
    """A 60 s run logs 60 000 rows (~60 MB of datasets). Streamed, its peak RSS equals a 3 s run's within 25 MB
    (allocator noise is a few MB); had the log been kept in memory it would be >= 60 MB higher.

    Why the margin holds on a loaded 2-core machine: peak RSS is the child's own (wait4), a count of pages it
    touched, not a time: other processes' load slows the run but adds nothing to it. What varies between runs is
    the allocator's and the import's few MB, well inside 25 MB, and 25 MB is well short of the 60 MB failure."""
    short = write_scenario({"duration": 3.0}, name="short.yaml")
    long = write_scenario({"duration": 60.0}, name="long.yaml")
    rss_short = _peak_rss_mb([short, "--out", tmp_path / "o", "--quiet"], tmp_path)
    rss_long = _peak_rss_mb([long, "--out", tmp_path / "o", "--quiet"], tmp_path)
    assert (tmp_path / "o" / "long.h5").stat().st_size > 55e6
    assert rss_long - rss_short < 25.0, (rss_short, rss_long)
