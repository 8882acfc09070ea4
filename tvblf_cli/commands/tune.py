"""`tvblf tune`: search a scenario's gains with Optuna, trials run in parallel on the sweep's executor."""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Annotated, Any, Optional

import typer

from tvblf_cli.commands.options import Jobs, Scheduler, check_executor


def tune(
    tune_file: Annotated[Path, typer.Argument(help="Tune file (YAML): scenario, space, objective, constraints, "
                                              "trials, sampler (docs/tuning.md)", show_default=False)],
    trials: Annotated[Optional[int], typer.Option("--trials", "-n", help="Budget: trials in all (replaces the "
                                                  "file's trials)", show_default=False)] = None,
    jobs: Jobs = None,
    scheduler: Scheduler = None,
    out: Annotated[Optional[Path], typer.Option(
        "--out", "-o", help="Tune folder [default: outputs/tune/<tune file name>]", show_default=False)] = None,
    force: Annotated[bool, typer.Option("--force", help="Start afresh in a DIR that holds another tune's study")] = False,
    quick: Annotated[bool, typer.Option("--quick", help="The file's quick: block (fewer trials, shorter runs); "
                                        "default DIR outputs/tune/<name>-quick")] = False,
    no_figures: Annotated[bool, typer.Option("--no-figures", help="Skip the figures")] = False,
) -> None:
    """Tune the scenario keys of TUNE_FILE's space towards its objective under its constraints.

    The study lives in DIR/study.journal: running the same command again resumes it (after Ctrl-C, or a killed
    worker or client) and raising --trials continues it. Writes DIR/trials.csv and .json, DIR/best.yaml (runnable:
    `tvblf run DIR/best.yaml`), DIR/figures/ and every trial's logs in DIR/runs/.
    """
    from tvblf_cli.experiments.tune import TuneError, load_tune_file, run_tune

    check_executor(jobs, scheduler, "trials", TuneError)
    if trials is not None and trials <= 0:
        raise TuneError(f"--trials: the budget must be a whole number >= 1, got {trials}")
    spec = load_tune_file(tune_file, trials=trials, quick=quick)
    if out is None:
        out = Path("outputs") / "tune" / (tune_file.stem + ("-quick" if quick else ""))
    result = run_tune(spec, out, jobs=jobs, scheduler=scheduler, force=force, progress=_Lines(spec),
                      figures=not no_figures)
    _print_result(result, spec)


class _Lines:
    """One line per trial on stderr (state, objective, the best so far); at most one every 2 s off a terminal."""

    def __init__(self, spec: Any) -> None:
        self.spec = spec
        self.total = 0
        self.done = 0
        self.started = time.perf_counter()
        self.fresh = 0
        self.last = 0.0
        self.counts: dict[str, int] = {}

    def start(self, total: int, done: int) -> None:
        self.total, self.done = total, done
        if done:
            typer.echo(f"tune: resuming, {done} of {total} trials already told", err=True)

    def update(self, s: dict[str, Any], best: dict[str, Any] | None) -> None:
        self.done += 1
        self.fresh += 0 if s.get("reused") else 1
        key = s["state"] if s["state"] != "complete" or s["feasible"] else "infeasible"
        self.counts[key] = self.counts.get(key, 0) + 1
        now = time.perf_counter()
        if not sys.stderr.isatty() and now - self.last < 2.0 and self.done < self.total:
            return
        self.last = now
        obj = s["objective"] or s["objective_measured"]
        shown = "" if not obj else " ".join(f"{v:.4g}" for v in obj if v is not None)
        what = s["state"] + ("" if s["state"] != "complete" else (" feasible" if s["feasible"] else " infeasible"))
        best_text = "none feasible yet" if best is None else (
            f"best {' '.join(f'{v:.4g}' for v in best['objective'])} (trial {best['trial']})")
        counts = ", ".join(f"{v} {k}" for k, v in sorted(self.counts.items()))
        left = ""
        if self.fresh and self.done < self.total:
            per = (now - self.started) / self.fresh
            left = f", left ~{per * (self.total - self.done):.0f}s"
        typer.echo(f"tune: {self.done}/{self.total} trial {s['trial']} {what} {shown}; {best_text} [{counts}]{left}",
                   err=True)

    def close(self) -> None:
        pass


def _print_result(result: Any, spec: Any) -> None:
    rows = [r for r in result.summaries if r["trial"] < spec.trials]
    counts: dict[str, int] = {}
    for r in rows:
        key = r["state"] if r["state"] != "complete" or r["feasible"] else "infeasible"
        counts[key] = counts.get(key, 0) + 1
    typer.echo(f"tune {result.out_dir}: {len(rows)} trials ({', '.join(f'{v} {k}' for k, v in sorted(counts.items()))})"
               f"; {result.elapsed_s:.1f} s" + (" (timeout reached)" if result.timed_out else ""))
    if not result.best:
        typer.echo("no feasible trial: no best.yaml; see trials.csv for each trial's constraints and reason")
        return
    label = "best" if not spec.multi else f"Pareto front ({len(result.best)} trials), first"
    b = result.best[0]
    objective = ", ".join(f"{m} = {v:.6g}" for m, v in zip(spec.objective.metrics, b["objective"]))
    typer.echo(f"{label}: trial {b['trial']}: {objective}")
    for k, v in b["values"].items():
        typer.echo(f"  {k} = {v if not isinstance(v, float) else f'{v:.6g}'}")
    typer.echo(f"best scenario: {result.out_dir / 'best.yaml'}; trials: {result.out_dir / 'trials.csv'} and .json"
               + ("; Pareto front: pareto.csv" if spec.multi else ""))
