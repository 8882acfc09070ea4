"""`tvblf run`'s printed summary (commands/run.py: _print_summary, _print_disturbance_windows) on rows constructed
here, so that every printed number has a known answer and every fallback (no rows, no joint names, a run shorter
than the settling second, a reason, an open or unrecovered disturbance window) is reached without a simulation."""

from __future__ import annotations

import json
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from tvblf_cli.analysis.streaming import StreamingSummary
from tvblf_cli.commands.run import _print_disturbance_windows, _print_summary
from tvblf_cli.sim.disturbances.windows import WindowSummary


def _rows(t, q, qd, lower, upper, tau):
    return {"time": np.asarray(t, float), "state/q": np.asarray(q, float), "reference/q": np.asarray(qd, float),
            "envelope/lower": np.asarray(lower, float), "envelope/upper": np.asarray(upper, float),
            "control/tau": np.asarray(tau, float)}


def _watch(views, attrs=None, status="completed", reason="", wall=1.234, path="out/case.h5"):
    n = views["state/q"].shape[1]
    summary = StreamingSummary(n, (), settle=1.0)
    rows = len(views["time"])
    if rows:
        summary(views, 0, rows)
    result = SimpleNamespace(attrs=dict(attrs or {}), path=Path(path), status=status, reason=reason,
                             wall_time_s=wall)
    return SimpleNamespace(result=result, summary=summary)


def _table(out: str) -> dict[str, list[str]]:
    """The joint rows of the printed table: joint name -> its four cells as printed."""
    rows = {}
    for line in out.splitlines():
        cells = [c.strip() for c in line.split("│") if c.strip()]
        if len(cells) == 5 and not cells[0].startswith("joint "):
            rows[cells[0]] = cells[1:]
    return rows


def _two_joint_run(t_end: float = 2.0, dt: float = 0.5):
    """e1 = +0.1 on joint 1 and -0.2 on joint 2 before t = 1 s, then +0.01 and -0.03 and -0.04 alternately:
    every summary value follows by hand."""
    t = np.arange(0.0, t_end + 1e-9, dt)
    e = np.where(t[:, None] < 1.0, [0.1, -0.2], [0.01, -0.03])
    e[t >= 1.0 + dt, 1] = -0.04  # joint 2: -0.03 at t = 1, -0.04 later
    qd = np.tile([0.5, -0.5], (len(t), 1))
    q = qd + e
    lower, upper = qd - 0.3, qd + 0.6  # margin = min(e1 + 0.3, 0.6 - e1)
    tau = np.tile([3.0, -7.0], (len(t), 1))
    tau[1, 0] = -12.34  # the largest |tau| on joint 1 is in the first second: max |tau| covers the whole run
    return t, _rows(t, q, qd, lower, upper, tau)


def test_the_numbers_are_the_rows_after_the_first_second_and_the_whole_run_for_margin_and_torque(capsys):
    t, views = _two_joint_run()
    _print_summary(_watch(views, {"scenario_name": "demo", "controller": "pd",
                                  "joint_names": json.dumps(["shoulder", "elbow"])}))
    out = capsys.readouterr().out
    assert "demo  [pd]  status: completed" in out
    assert "RMS |e1| (t>=1 s) [rad]" in out and "max |e1| (t>=1 s) [rad]" in out
    rows = _table(out)
    assert list(rows) == ["shoulder", "elbow"]
    # joint 1: e1 = 0.01 at t = 1, 1.5, 2; joint 2: -0.03, -0.04, -0.04
    assert rows["shoulder"][:2] == [f"{0.01:.3e}", f"{0.01:.3e}"]
    assert rows["elbow"][0] == f"{math.sqrt((0.03**2 + 2 * 0.04**2) / 3):.3e}"
    assert rows["elbow"][1] == f"{0.04:.3e}"
    # margin over the whole run: joint 1 at e1 = +0.1 -> min(0.4, 0.5) = 0.4 ... min over rows = 0.31 (e1 = 0.01)
    assert rows["shoulder"][2] == "0.31"  # four significant digits
    assert rows["elbow"][2] == "0.1"  # e1 = -0.2 in the first second: 0.1 from the lower edge
    assert rows["shoulder"][3] == "12.3" and rows["elbow"][3] == "7.0"
    assert f"log: {Path('out/case.h5')}  (5 rows, t = 0..2 s, wall 1.23 s)" in out
    assert "reason:" not in out


def test_without_joint_names_the_joints_are_numbered_from_one(capsys):
    _, views = _two_joint_run()
    _print_summary(_watch(views, {"scenario_name": "demo"}))
    assert list(_table(capsys.readouterr().out)) == ["joint1", "joint2"]


def test_joint_names_as_a_list_attribute_are_used_as_given(capsys):
    _, views = _two_joint_run()
    _print_summary(_watch(views, {"joint_names": ["a1", "a2"]}))
    assert list(_table(capsys.readouterr().out)) == ["a1", "a2"]


def test_the_title_falls_back_to_the_file_name(capsys):
    _, views = _two_joint_run()
    _print_summary(_watch(views, {}, path="somewhere/myrun.h5", status="diverged"))
    assert "myrun  []  status: diverged" in capsys.readouterr().out


def test_a_run_shorter_than_the_settling_second_is_summarised_from_t_0(capsys):
    """Ended (diverged, say) by t = 0.5 s: the window is every row, and the header says t>=0 s."""
    t, views = _two_joint_run(t_end=0.5, dt=0.25)
    _print_summary(_watch(views, {}, status="diverged", reason="non-finite state at t = 0.5 s"))
    out = capsys.readouterr().out
    assert "RMS |e1| (t>=0 s) [rad]" in out
    rows = _table(out)
    assert rows["joint1"][:2] == [f"{0.1:.3e}", f"{0.1:.3e}"] and rows["joint2"][1] == f"{0.2:.3e}"
    assert "(3 rows, t = 0..0.5 s" in out
    assert out.rstrip().splitlines()[-1] == "reason: non-finite state at t = 0.5 s"


def test_a_log_with_no_rows_prints_its_title_path_and_reason_only(capsys):
    views = _rows(np.zeros(0), np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2)),
                  np.zeros((0, 2)))
    _print_summary(_watch(views, {"scenario_name": "demo", "controller": "x"}, status="diverged",
                          reason="non-finite torque at t = 0 s"))
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines == ["demo  [x]  status: diverged", f"log: {Path('out/case.h5')}  (0 rows)",
                     "reason: non-finite torque at t = 0 s"]


def test_a_log_with_no_rows_and_no_reason_prints_two_lines(capsys):
    views = _rows(np.zeros(0), np.zeros((0, 1)), np.zeros((0, 1)), np.zeros((0, 1)), np.zeros((0, 1)),
                  np.zeros((0, 1)))
    _print_summary(_watch(views, {"scenario_name": "demo"}, status="failed"))
    assert len(capsys.readouterr().out.strip().splitlines()) == 2


def test_a_margin_of_a_mrad_funnel_keeps_its_digits(capsys):
    """Issue 29: with 3 decimals a funnel of 1 mrad read 0.000 inside and -0.000 outside."""
    views = _rows([0.0, 0.5], [[0.3, -0.2]] * 2, [[0.3, -0.2]] * 2, [[0.3 - 0.001, -0.2 - 0.001]] * 2,
                  [[0.3 + 0.0004, -0.2 - 0.00015]] * 2, [[1.0, 1.0]] * 2)
    _print_summary(_watch(views, {}))
    rows = _table(capsys.readouterr().out)
    # joint 1: 0.4 mrad from the upper edge; joint 2: 0.15 mrad beyond the upper edge
    assert rows["joint1"][2] == "0.0004" and rows["joint2"][2] == "-0.00015"


def test_a_one_row_log_is_summarised(capsys):
    views = _rows([0.0], [[0.3]], [[0.1]], [[-1.0]], [[1.0]], [[-4.0]])
    _print_summary(_watch(views, {}))
    out = capsys.readouterr().out
    assert _table(out)["joint1"] == [f"{0.2:.3e}", f"{0.2:.3e}", "0.7", "4.0"]
    assert "(1 rows, t = 0..0 s" in out


def test_a_long_path_and_a_reason_with_brackets_print_as_one_line_each_verbatim(capsys):
    _, views = _two_joint_run()
    path = "out/" + "a_very_long_folder_name/" * 6 + "run[1].h5"
    _print_summary(_watch(views, {}, path=path, status="failed", reason="IndexError: index [/7] is out of bounds"))
    lines = capsys.readouterr().out.splitlines()
    assert f"log: {Path(path)}  (5 rows, t = 0..2 s, wall 1.23 s)" in lines
    assert lines[-1] == "reason: IndexError: index [/7] is out of bounds"


def test_on_a_colour_terminal_the_log_line_stays_plain_text(capsys, monkeypatch):
    """rich colours numbers and paths it recognises when it writes to a terminal (FORCE_COLOR makes it think so): the
    log and reason lines are printed without that, so a path pasted from the terminal is exactly the file's."""
    monkeypatch.setenv("FORCE_COLOR", "1")
    _, views = _two_joint_run()
    _print_summary(_watch(views, {}, path="out/run 7.h5", reason="stopped at t = 2 s"))
    out = capsys.readouterr().out
    assert "\x1b[" in out  # the tables are styled: the terminal is believed
    lines = [ln for ln in out.splitlines() if ln.startswith(("log: ", "reason: "))]
    assert len(lines) == 2 and not any("\x1b[" in ln for ln in lines), lines


def test_the_tables_fit_the_110_columns_they_are_drawn_in(capsys):
    """The console is 110 wide: the run table (5 columns) and the disturbance tables must fit, so no cell wraps."""
    t, views = _two_joint_run()
    _print_summary(_watch(views, {"scenario_name": "demo", "controller": "tvblf_nn",
                                  "joint_names": json.dumps(["a_long_joint_name_1", "a_long_joint_name_2"])}))
    table = [ln for ln in capsys.readouterr().out.splitlines() if "│" in ln or "━" in ln or "─" in ln]
    assert table and max(len(ln) for ln in table) <= 110
    assert sum("a_long_joint_name_" in ln for ln in table) == 2  # each on one line, not wrapped


def test_a_table_wider_than_110_columns_is_drawn_at_exactly_110(capsys):
    """The summary is drawn at 110 columns whatever the terminal (the same text in a terminal, a pipe and CI logs):
    a table too wide for that (40-character joint names) is squeezed to exactly 110."""
    _, views = _two_joint_run()
    names = ["x" * 38 + "_1", "x" * 38 + "_2"]
    _print_summary(_watch(views, {"joint_names": json.dumps(names)}))
    table = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith(("┏", "┃", "│", "└"))]
    assert {len(ln) for ln in table} == {110}


def test_window_table_joints_left_values_right():
    c = _Console()
    _print_disturbance_windows(c, [_window(4.5, [0.25, 0.5])], ["j1", "j2"], 1.0)
    row = next(ln for ln in c.text().splitlines() if ln.startswith("│ j1"))
    cells = row.split("│")[1:-1]
    assert cells[0].startswith(" j1 ") and cells[0].rstrip() == " j1"  # left-justified
    assert all(cell.endswith(" ") and cell[-2] != " " for cell in cells[1:]), cells  # right-justified
    assert cells[1].startswith("   ") and cells[4].startswith("   ")  # (where the header is wider than the value)


class _Console:
    def __init__(self):
        from rich.console import Console
        self.console = Console(width=110, record=True)

    def print(self, *a, **k):
        self.console.print(*a, **k)

    def text(self) -> str:
        return self.console.export_text()


def _window(end, recovery):
    return WindowSummary(2, "force", 3.0, end, np.array([0.001, 0.002]), np.array([0.01, 0.02]),
                         np.array([0.0015, 0.003]), np.array(recovery), 1.0)


def test_a_closed_window_prints_its_levels_and_recovery_or_not_yet():
    c = _Console()
    _print_disturbance_windows(c, [_window(4.5, [0.25, np.nan])], ["j1", "j2"], 1.0)
    text = c.text()
    assert "disturbance 2: force in [3 s, 4.5 s)" in text
    assert "before (t>=1 s)" in text
    rows = {cells[0]: cells[1:] for cells in ([x.strip() for x in ln.split("│") if x.strip()]
                                              for ln in text.splitlines()) if len(cells) == 5}
    assert rows["j1"] == ["1.000e-03", "1.000e-02", "1.500e-03", "0.250"]
    assert rows["j2"] == ["2.000e-03", "2.000e-02", "3.000e-03", "not yet"]


def test_a_window_open_to_the_end_of_the_run_has_no_recovery():
    c = _Console()
    _print_disturbance_windows(c, [_window(None, [0.0, 0.0])], ["j1", "j2"], 1.0)
    text = c.text()
    assert "[3 s, end of run)" in text
    rows = [[x.strip() for x in ln.split("│") if x.strip()] for ln in text.splitlines()]
    assert [r[-1] for r in rows if len(r) == 5 and r[0] in ("j1", "j2")] == ["-", "-"]


@pytest.mark.parametrize("count", [0, 2])
def test_one_table_per_window(count):
    c = _Console()
    _print_disturbance_windows(c, [_window(4.5, [0.1, 0.1])] * count, ["j1", "j2"], 1.0)
    assert c.text().count("disturbance 2:") == count
