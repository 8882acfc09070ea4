"""`tvblf sweep`: many runs of one scenario over axes of values (grid and Monte Carlo), in parallel, summarized."""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Annotated, Any, Optional

import typer

from tvblf_cli.commands.options import Jobs, Scheduler, check_executor


def sweep(
    target: Annotated[Path, typer.Argument(help="Base scenario YAML, or a sweep YAML file naming one and its axes",
                                           show_default=False)],
    axes: Annotated[Optional[list[str]], typer.Argument(
        help="Axes key.path=VALUES: a,b,c | range(start,stop[,step]) | linspace(start,stop,num) | uniform(lo,hi) | "
             "normal(mean,std) | loguniform(lo,hi) | randint(lo,hi); one value = a fixed override (duration=2)",
        show_default=False)] = None,
    samples: Annotated[Optional[int], typer.Option("--samples", "-n", min=1,
                                                   help="Monte Carlo draws of the random axes")] = None,
    seed: Annotated[Optional[int], typer.Option("--seed", min=0, help="Seed of the Monte Carlo draws (default 0)",
                                                show_default=False)] = None,
    jobs: Jobs = None,
    scheduler: Scheduler = None,
    out: Annotated[Optional[Path], typer.Option(
        "--out", "-o", help="Sweep folder [default: outputs/sweeps/<sweep file or scenario name>]",
        show_default=False)] = None,
    force: Annotated[bool, typer.Option("--force", help="Redo runs whose complete logs exist")] = False,
    after: Annotated[float, typer.Option("--after", help="Metrics use t >= AFTER seconds")] = 1.0,
    cutoff_hz: Annotated[float, typer.Option("--cutoff-hz", help="Cut-off of the chattering metrics (Hz)")] = 10.0,
    dry_run: Annotated[bool, typer.Option("--dry-run", help="Validate and list the runs; run nothing")] = False,
) -> None:
    """Run SCENARIO over every combination of the AXES (and --samples Monte Carlo draws), in parallel.

    Logs go to DIR/runs/<run>.h5, one row per run to DIR/summary.csv and DIR/summary.json. Running the same sweep
    again reuses complete logs (resume); `tvblf plot DIR` draws each metric against each axis.
    """
    from tvblf_cli.experiments.sweep import SweepError, make_spec, plan, run_sweep

    check_executor(jobs, scheduler, "sweep", SweepError)
    spec = make_spec(target, axes or [], samples, seed)
    if out is None:
        label = spec.sweep_file.stem if spec.sweep_file else None
        if label is None:
            from tvblf_cli.scenario import load_scenario

            label = load_scenario(spec.scenario).scenario.name
        out = Path("outputs") / "sweeps" / label
    sweep_plan = plan(spec, out, after=after, cutoff_hz=cutoff_hz, force=force)
    if dry_run:
        _print_plan(sweep_plan)
        return
    result = run_sweep(sweep_plan, jobs=jobs, scheduler=scheduler, progress=_Bar(str(out)))
    _print_result(result)
    if result.counts.get("failed"):
        from tvblf_cli.experiments.sweep import RunsFailed

        raise RunsFailed(f"{result.counts['failed']} of {len(result.rows)} runs failed (status=failed, with the "
                         f"reason, in {result.summary_csv}); the other runs are complete")


class _Bar:
    """rich progress bar on a terminal (runs done, diverged, failed, reused, time left); plain lines otherwise."""

    def __init__(self, label: str) -> None:
        self.label = label
        self.counts = {"completed": 0, "diverged": 0, "failed": 0, "reused": 0}
        self.done = 0
        self.total = 0
        self.bar: Any = None
        self.started = time.perf_counter()
        self.first_fresh: float | None = None
        self.fresh = 0
        self.last_line = 0.0

    def start(self, total: int) -> None:
        self.total = total
        self.started = time.perf_counter()
        if sys.stderr.isatty():
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

            self.bar = Progress(TextColumn("sweep"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[info]}"),
                                TimeElapsedColumn(), TextColumn("left {task.fields[eta]}"),
                                console=Console(stderr=True), transient=False)
            self.bar.start()
            self.task = self.bar.add_task("sweep", total=total, info="", eta="?")

    def _eta(self) -> str:
        """Time left from the pace of the runs actually simulated (reused runs take no time and would fool it)."""
        remaining = self.total - self.done
        if remaining == 0:
            return "0s"
        if self.fresh == 0:
            return "?"
        per_run = (time.perf_counter() - self.started) / max(self.fresh, 1)
        return _fmt_seconds(per_run * remaining)

    def update(self, row: dict[str, Any]) -> None:
        self.done += 1
        status = row.get("status", "failed")
        self.counts[status] = self.counts.get(status, 0) + 1
        if row.get("reused"):
            self.counts["reused"] += 1
        else:
            self.fresh += 1
        info = (f"{self.counts['completed']} ok, {self.counts['diverged']} diverged, {self.counts['failed']} failed"
                + (f", {self.counts['reused']} reused" if self.counts["reused"] else ""))
        if self.bar is not None:
            self.bar.update(self.task, completed=self.done, info=info, eta=self._eta())
        else:
            now = time.perf_counter()
            if now - self.last_line > 5.0 or self.done == self.total:
                typer.echo(f"sweep: {self.done}/{self.total} runs ({info}), left {self._eta()}", err=True)
                self.last_line = now

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()
            self.bar = None


def _fmt_seconds(s: float) -> str:
    s = int(round(s))
    if s < 60:
        return f"{s}s"
    if s < 3600:
        return f"{s // 60}m{s % 60:02d}s"
    return f"{s // 3600}h{(s % 3600) // 60:02d}m"


def _print_plan(sweep_plan: Any) -> None:
    import shlex

    for spec in sweep_plan.runs:
        typer.echo(f"{spec.name}\t{shlex.join(spec.overrides)}")
    parts = []
    if sweep_plan.grid_axes:
        parts.append(" x ".join(str(len(a.values)) for a in sweep_plan.grid_axes) + " grid")
    if sweep_plan.random_axes:
        parts.append(f"{sweep_plan.spec.samples} samples")
    shape = f" ({' x '.join(parts)})" if parts else ""
    typer.echo(f"{len(sweep_plan.runs)} runs{shape}, every scenario valid; nothing run (--dry-run)", err=True)


def _print_result(result: Any) -> None:
    from rich.console import Console
    from rich.table import Table

    from tvblf_cli.experiments.sweep import aggregate, summary_stat

    rows = result.rows
    metric_names = []
    for r in rows:
        for name in r["metrics"]:
            if name not in metric_names:
                metric_names.append(name)
    shown = metric_names[:4]
    axes = [a for a in result.plan.spec.axes if a.kind != "fixed"]
    console = Console(width=140)
    limit = 30
    table = Table(title=f"sweep {result.plan.out_dir}: {len(rows)} runs", title_justify="left")
    for a in axes:
        table.add_column(a.key, justify="right")
    if result.plan.random_axes:
        table.add_column("sample", justify="right")
    table.add_column("status")
    for name in shown:
        how = summary_stat(name)
        table.add_column(f"{name} ({how} over joints)", justify="right")
    for r in rows[:limit]:
        cells = [_fmt_value(r["values"].get(a.key)) for a in axes]
        if result.plan.random_axes:
            cells.append(str(r["sample"]))
        cells.append(r["status"] + (" (reused)" if r["reused"] else ""))
        for name in shown:
            vals = r["metrics"].get(name)
            cells.append("" if vals is None else f"{aggregate(vals, summary_stat(name)):.4g}")
        table.add_row(*cells)
    console.print(table)
    if len(rows) > limit:
        console.print(f"... {len(rows) - limit} more rows in {result.summary_csv}")
    counts = ", ".join(f"{v} {k}" for k, v in result.counts.items() if v)
    console.print(f"{counts}; {result.elapsed_s:.1f} s")
    console.print(f"summary: {result.summary_csv} and {result.summary_json.name}; logs: {result.plan.out_dir / 'runs'}")


def _fmt_value(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)
