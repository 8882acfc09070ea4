"""`tvblf compare` on constructed logs (no simulation): the option checks, the common span, every note it prints, the
joint names, and the table, JSON and CSV formats. The logs are tests/analysis/test_metrics_closed_form.py's
construction, cut, subsampled or relabelled so that each note is due (or not) by construction."""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path


import pytest

from tests.analysis.test_metrics_closed_form import LIM, UNITS, build
from tvblf_cli.analysis import compare as cmp
from tvblf_cli.analysis import metrics
from tvblf_cli.errors import LogFormatError, TvblfError

SIN = {"kind": "sinusoid", "amplitude": 1.0, "frequency": 1.0, "phase": 0.0, "offset": 0.0}


def write(path: Path, rows=slice(None), trajectory=None, status="completed", reason="", joints=True) -> Path:
    import h5py
    import yaml

    from tvblf_cli import SCHEMA_VERSION

    log = build()
    with h5py.File(path, "w") as f:
        for name, arr in log.data.items():
            f.create_dataset(name, data=arr[rows]).attrs["units"] = UNITS[name]
        f.attrs.update(schema_version=SCHEMA_VERSION, scenario_name=path.stem, status=status, controller="tvblf_nn",
                       scenario_yaml=yaml.safe_dump({"name": path.stem, "trajectory": trajectory or SIN}),
                       torque_limits=LIM)
        if reason:
            f.attrs["status_reason"] = reason
        if joints:
            f.attrs["joint_names"] = json.dumps([f"{path.stem}{i + 1}" for i in range(7)])
    return path


@pytest.fixture
def base(tmp_path) -> Path:
    return write(tmp_path / "a.h5")


def _notes(base: Path, *others: Path, **kw) -> list[str]:
    return cmp.compare(base, list(others), **kw).notes


@pytest.mark.parametrize("after, cutoff, words", [
    (-1.0, 10.0, "--after: must be a finite number of seconds >= 0, got -1"),
    (-0.5, 10.0, "--after: must be a finite number of seconds >= 0, got -0.5"),
    (math.inf, 10.0, "--after: must be a finite number of seconds >= 0, got inf"),
    (1.0, 0.0, "--cutoff-hz: must be a positive frequency in Hz, got 0"),
    (1.0, math.nan, "--cutoff-hz: must be a positive frequency in Hz, got nan"),
])
def test_options_are_checked_first(base, after, cutoff, words):
    with pytest.raises(TvblfError) as info:
        cmp.compare(base, [base], after=after, cutoff_hz=cutoff)
    assert str(info.value) == words


def test_rows_and_common_span(base, tmp_path):
    one = write(tmp_path / "one.h5", rows=slice(0, 1))
    with pytest.raises(LogFormatError, match="the log has 1 rows; at least 2 are needed for metrics"):
        cmp.compare(base, [one])
    two = write(tmp_path / "two.h5", rows=slice(0, 2))
    assert cmp.compare(two, [two], after=0.0).span == (0.0, 0.001)  # two rows are enough
    assert cmp.compare(base, [base], after=3.0).span == (0.0, 3.0)  # a window of one row at t = after = 3 s
    with pytest.raises(TvblfError) as info:
        cmp.compare(base, [base], after=3.5)
    assert str(info.value) == ("--after 3.5 s: past the end of every log (the longest ends at t = 3 s); pass a "
                                "smaller --after")


def test_notes_say_what_differs_and_only_that(base, tmp_path):
    same = _notes(base, base)
    assert same == ["constraint metrics cover t in [0, 3] s; all others t in [1, 3] s"]
    assert _notes(base, base, after=0.0) == ["every metric covers t in [0, 3] s"]
    shorter = write(tmp_path / "short.h5", rows=slice(0, 2001))
    assert ("the logs cover different time spans; every metric is computed on their common span t in [0, 2] s"
            in _notes(base, shorter))
    later = write(tmp_path / "late.h5", rows=slice(500, None))  # same end, later start
    assert any(n.startswith("the logs cover different time spans") for n in _notes(base, later))
    coarse = write(tmp_path / "coarse.h5", rows=slice(None, None, 2))
    notes = _notes(base, coarse)
    assert "the logs have different time grids (row spacing 0.001 s, 0.002 s); each log's metrics use its own " \
        "samples" in notes
    assert not any("different time spans" in n for n in notes)  # both end at 3 s
    nyquist = [n for n in _notes(base, base, cutoff_hz=500.0) if "Nyquist" in n]
    assert nyquist == ["the cut-off 500 Hz is at or above the Nyquist frequency 500 Hz of the coarsest log: its "
                       "high-frequency powers are 0 by construction"]
    assert not [n for n in _notes(base, base, cutoff_hz=499.0) if "Nyquist" in n]
    assert not [n for n in _notes(base, coarse, cutoff_hz=249.0) if "Nyquist" in n]
    assert [n for n in _notes(base, coarse, cutoff_hz=250.0) if "Nyquist" in n]


def test_notes_on_trajectories_and_statuses(base, tmp_path):
    other = {**SIN, "amplitude": 0.5}
    b = write(tmp_path / "b.h5", trajectory=other)
    c = write(tmp_path / "c.h5", trajectory=other)
    notes = _notes(base, b, c)
    assert f"different reference trajectories than the baseline in {b}, {c}: the ratios compare different tasks" \
        in notes
    assert not any("different reference trajectories" in n for n in _notes(base, write(tmp_path / "d.h5")))
    div = write(tmp_path / "div.h5", status="diverged", reason="non-finite joint position at t = 2 s")
    bare = write(tmp_path / "bare.h5", status="interrupted")
    notes = _notes(base, div, bare)
    assert f"{div} ended 'diverged' (non-finite joint position at t = 2 s)" in notes
    assert f"{bare} ended 'interrupted'" in notes
    assert not any("ended" in n for n in _notes(base, base))


def test_joint_names_come_from_the_baseline(base, tmp_path):
    b = write(tmp_path / "b.h5")
    assert cmp.compare(base, [b]).joints == [f"a{i}" for i in range(1, 8)]
    nameless = write(tmp_path / "n.h5", joints=False)
    assert cmp.compare(nameless, [b]).joints == [f"joint{i}" for i in range(1, 8)]


def test_formats_of_numbers_and_ratios():
    assert [cmp._fmt(v) for v in (0.0, 1e-3, 0.0123456, 12.3456, 9999.0, 12345.0, -0.5, math.nan, math.inf,
                                  -math.inf)] == ["0", "1.000e-03", "0.01235", "12.35", "9999", "1.234e+04",
                                                  "-0.5", "nan", "inf", "-inf"]
    assert [cmp._fmt_ratio(v) for v in (1.5, math.nan, math.inf, -math.inf)] == ["x1.5", "-", "x inf", "x -inf"]
    assert cmp._csv_num(0.25) == "0.25" and cmp._csv_num(math.nan) == "" and cmp._csv_num(math.inf) == ""


def test_table_json_and_csv(base, tmp_path):
    b = write(tmp_path / "b.h5")
    result = cmp.compare(base, [b])
    text = cmp.format_table(result)
    assert text.startswith(f"baseline: {base}\nrun:      {b}\nwindow: after = 1 s, cut-off = 10 Hz\n")
    assert "a [tvblf_nn] (baseline)" in text and "ratio to baseline" in text and "== tracking ==" in text
    rows = list(csv.reader(io.StringIO(result.to_csv())))
    assert rows[0] == ["file", "scenario", "controller", "metric", "unit", "joint", "value", "ratio_to_baseline"]
    # two runs, every metric, seven joints; and the flange's metrics, one row each (joint column "flange")
    assert len(rows) == 1 + 2 * len(metrics.METRICS) * 7 + 2 * len(metrics.TASK_METRICS)
    first = rows[1]
    assert first[:6] == [str(base), "a", "tvblf_nn", "rms_e1", "rad", "a1"] and float(first[7]) == 1.0
    assert float(first[6]) == pytest.approx(0.01, rel=1e-12)  # the construction's E1 of joint 1
    doc = result.to_json()
    assert doc["units"]["peak_tau"] == "N m" and [r["file"] for r in doc["runs"]] == [str(base), str(b)]
    assert doc["span"] == [0.0, 3.0] and doc["baseline"] == str(base)


def test_trajectory_text_of_odd_scenarios():
    from tvblf_cli.logs import RunLog

    for text in ("- a\n- b\n", "a: [unclosed\n", ""):
        assert cmp._trajectory_text(RunLog(Path("x"), {"scenario_yaml": text}, {})) == ""
    log = RunLog(Path("x"), {"scenario_yaml": "trajectory: {kind: sinusoid}\n"}, {})
    assert json.loads(cmp._trajectory_text(log)) == {"kind": "sinusoid"}



def _table_lines(text: str, name_w: int) -> list[str]:
    return [ln for ln in text.splitlines() if ln.startswith(" " * name_w) or ln.startswith("  a")
            or ln.startswith("  b") or ln.startswith("    ratio")]


def test_the_table_has_a_name_column_and_fixed_right_aligned_columns(base, tmp_path):
    """The layout people cut and awk: the name column two wider than the longest run label (at least 24), then one
    right-aligned column per joint, 11 characters (every number fits), on every header, value and ratio line."""
    long = write(tmp_path / "a_rather_long_scenario_name.h5", joints=False)  # joints joint1..joint7
    # the per-joint sections (the flange's section after them has one value per run, not a column per joint)
    text = cmp.format_table(cmp.compare(base, [long])).split("\n== task")[0]
    name_w = len("a_rather_long_scenario_name [tvblf_nn]") + 2
    assert name_w > 24
    table = _table_lines(text, name_w)
    per_metric = 5  # the header, the baseline's values, the run's own joint names, its values, its ratios
    assert len(table) == per_metric * len(metrics.METRICS)
    for ln in table:
        assert len(ln) == name_w + 11 * 7, ln
        assert ln[name_w + 10] != " " and ln[name_w + 21] != " ", ln  # right-aligned in their columns
    short = cmp.format_table(cmp.compare(base, [base])).split("\n== task")[0]  # "a [tvblf_nn] (baseline)" + 2 = 25
    assert {len(ln) for ln in _table_lines(short, 25)} == {25 + 11 * 7}
    import h5py

    pd = write(tmp_path / "b.h5")
    with h5py.File(pd, "r+") as f:
        f.attrs["controller"] = "pd"
    minimum = cmp.format_table(cmp.compare(pd, [pd])).split("\n== task")[0]  # "b [pd] (baseline)" + 2 = 19 < 24
    assert {len(ln) for ln in _table_lines(minimum, 24)} == {24 + 11 * 7}


def test_long_joint_names_widen_the_columns_instead_of_running_together(base, tmp_path):
    """URDF arms name their joints e.g. panda_joint1 (12 characters): every column becomes 2 wider than the longest
    name, so each name and value stays a separate word."""
    import h5py

    panda = write(tmp_path / "b.h5")
    with h5py.File(panda, "r+") as f:
        f.attrs["joint_names"] = json.dumps([f"panda_joint{i}" for i in range(1, 8)])
    text = cmp.format_table(cmp.compare(base, [panda]))
    own = [ln for ln in text.splitlines() if ln.split() == [f"panda_joint{i}" for i in range(1, 8)]]
    assert len(own) == len(metrics.METRICS) and all(len(ln) == 25 + 14 * 7 for ln in own)


def test_a_run_of_another_arm_prints_its_own_joint_names_above_its_values(base, tmp_path):
    b = write(tmp_path / "b.h5")  # joint names b1..b7, none shared with the baseline's a1..a7
    lines = cmp.format_table(cmp.compare(base, [b])).splitlines()
    own = [i for i, ln in enumerate(lines) if ln.split() == [f"b{j}" for j in range(1, 8)]]
    assert len(own) == len(metrics.METRICS)
    assert all(lines[i + 1].lstrip().startswith("b [tvblf_nn]") for i in own)
    same = cmp.format_table(cmp.compare(base, [base])).splitlines()
    headers = [ln for ln in same if ln.split() == [f"a{j}" for j in range(1, 8)]]
    assert len(headers) == len(metrics.METRICS)  # one per metric: the run's joints are the baseline's


def test_a_joint_the_baseline_lacks_has_no_ratio(base, tmp_path):
    import h5py

    odd = write(tmp_path / "odd.h5")
    with h5py.File(odd, "r+") as f:
        f.attrs["joint_names"] = json.dumps([f"a{i}" for i in range(1, 7)] + ["extra"])
    run = cmp.compare(base, [odd]).runs[1]
    ratio = run.ratio["rms_e1"]
    assert math.isnan(ratio[6])
    assert all(r == pytest.approx(1.0, rel=1e-12) for r in ratio[:6])


def test_a_common_span_that_ends_exactly_at_after_is_not_early(base, tmp_path):
    """The window t >= after then holds one row: metrics come from it, and no 'stopped early' note."""
    until_one = write(tmp_path / "one_second.h5", rows=slice(0, 1001))  # t = 0 .. 1.000 s
    result = cmp.compare(base, [until_one], after=1.0)
    assert result.span == (0.0, 1.0)
    assert not any("before --after" in n for n in result.notes)
    assert math.isfinite(result.runs[1].metrics["rms_e1"][0])
    early = cmp.compare(base, [write(tmp_path / "short.h5", rows=slice(0, 1000))], after=1.0)
    assert any("before --after 1 s" in n for n in early.notes)


def test_spans_that_differ_by_a_few_nanoseconds_are_reported(base, tmp_path):
    """Starts compared to 1 ns: 3 ns apart is a different span (the note), 0.3 ns is the same."""
    import h5py

    for shift, noted in ((3e-9, True), (3e-10, False)):
        late = write(tmp_path / f"late{shift:g}.h5")
        with h5py.File(late, "r+") as f:
            f["time"][0] = shift
        notes = cmp.compare(base, [late]).notes
        assert any("different time spans" in n for n in notes) is noted, (shift, notes)


def test_numbers_switch_to_scientific_at_ten_thousand():
    assert [cmp._fmt(v) for v in (1e-2, 9999.4, 1e4, -1e4)] == ["0.01", "9999", "1.000e+04", "-1.000e+04"]
