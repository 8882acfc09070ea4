"""`tvblf reproduce`: the article, re-run and checked claim by claim."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer


def reproduce(
    out: Annotated[Path, typer.Option("--out", "-o", help="Output folder")] = Path("outputs/reproduction"),
    quick: Annotated[bool, typer.Option("--quick", help="Shortened durations (stated in the report), for CI")] = False,
    claims: Annotated[Optional[Path], typer.Option("--claims", help="Claims file (default: scenarios/paper/claims.yaml)",
                                                   exists=True, dir_okay=False)] = None,
    no_figures: Annotated[bool, typer.Option("--no-figures", help="Skip figures and renders")] = False,
    jobs: Annotated[Optional[int], typer.Option(
        "--jobs", "-j", help="Worker processes for the runs and the figures (default: one per core)",
        show_default=False)] = None,
) -> None:
    """Run every experiment of the article, check each claim, draw the figures; write OUT/report.md and claims.json.

    Exit 0 when every run ended as declared (completed, unless its claims file declares it to diverge) and every
    claim's verdict equals its recorded finding; 1 otherwise, naming the claims that changed.
    """
    import sys

    from tvblf_cli.figures.render import ensure_gl_backend

    ensure_gl_backend()  # before mujoco is imported: the drag frames render offscreen
    from rich.console import Console

    from tvblf_cli.experiments.reproduce import reproduce as run_reproduction

    if jobs is not None and jobs < 1:
        from tvblf_cli.errors import TvblfError

        raise TvblfError(f"--jobs: {jobs} is not allowed; give 1 or more worker processes")
    err = Console(stderr=True)
    rep = run_reproduction(out, quick=quick, claims_file=claims, figures=not no_figures, jobs=jobs,
                           progress=lambda msg: err.print(f"[dim]{msg}[/dim]") if sys.stderr.isatty() else None)
    console = Console(width=110)
    for r in rep.results:
        flag = "" if r.as_expected else f"  <- CHANGED (recorded: {r.claim.expected})"
        console.print(f"{r.claim.id:26s} {r.verdict}{flag}")
    console.print(f"report: {rep.out / 'report.md'}  ({rep.wall_s:.1f} s)")
    if not rep.ok:
        problems = []
        if rep.changed:
            problems.append("claims changed: " + ", ".join(r.claim.id for r in rep.changed))
        if not rep.all_completed:
            problems.append("runs not ended as declared: " + ", ".join(
                f"{k} ({v.status}, declared {v.expected_status})" for k, v in rep.runs.items() if not v.as_declared))
        if rep.figure_errors:
            problems.append("figure errors: " + "; ".join(rep.figure_errors))
        typer.echo("tvblf: reproduction differs: " + " | ".join(problems), err=True)
        raise typer.Exit(1)
