"""`tvblf plot`: the article's figures from one run log, or several overlaid."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

FIGURE_NAMES = ("position_error", "velocity_error", "acceleration", "acceleration_error", "torque", "estimate",
                "reference", "band", "learning", "cartesian")
"""The same names as tvblf_cli.figures.FIGURES (kept here so that --help needs no matplotlib import)."""


def plot(
    logs: Annotated[list[Path], typer.Argument(help="Run logs (.h5). Several: the figures overlay them",
                                               show_default=False)],
    out: Annotated[Optional[Path], typer.Option(
        "--out", "-o", help="Output folder (default: beside the first log, <name>/figures/ or "
                            "<name1>_vs_<name2>/figures/)", show_default=False)] = None,
    figure: Annotated[Optional[list[str]], typer.Option(
        "--figure", "-f", help=f"Figure to make (repeatable): {', '.join(FIGURE_NAMES)} (default: all)",
        show_default=False)] = None,
    fmt: Annotated[Optional[list[str]], typer.Option(
        "--format", help="png (raster), pdf or svg (vector); repeatable (default: png)", show_default=False)] = None,
    size: Annotated[str, typer.Option(
        "--size", help="double: 7.16 in wide, joints in two columns; single: 3.5 in wide, joints stacked")] = "double",
    dpi: Annotated[int, typer.Option("--dpi", help="PNG resolution (at least 150)")] = 300,
    no_title: Annotated[bool, typer.Option("--no-title", help="Leave out the figure title (for a paper)")] = False,
    label: Annotated[Optional[list[str]], typer.Option(
        "--label", "-l", help="Legend label per log, in order (repeatable), or NAME:LABEL with NAME a run's scenario "
                              "name or log file name (default: '<scenario> (<law>)')", show_default=False)] = None,
    joints: Annotated[Optional[str], typer.Option(
        "--joints", help="Joints to draw: numbers or names, e.g. 1,2,4 or 2-5 (default: all)",
        show_default=False)] = None,
    t_from: Annotated[Optional[float], typer.Option(
        "--from", help="Start of the time window drawn (s; default: the log's start)", show_default=False)] = None,
    t_to: Annotated[Optional[float], typer.Option(
        "--to", help="End of the time window drawn (s; default: the log's end)", show_default=False)] = None,
    after: Annotated[float, typer.Option(
        "--after", help="Start of the steady-state window of the panel notes' RMS and fit (s): t >= AFTER, as "
                        "'tvblf compare --after'")] = 1.0,
    jobs: Annotated[Optional[int], typer.Option(
        "--jobs", "-j", help="Worker processes drawing the figures (default: one per core; 1: one after another)",
        show_default=False)] = None,
) -> None:
    """Draw the article's figures (Figs. 1-5) from run logs alone; one file per figure, several logs overlaid."""
    from tvblf_cli.errors import TvblfError

    formats = fmt or ["png"]
    names = figure or list(FIGURE_NAMES)
    for name in names:
        if name not in FIGURE_NAMES:
            raise TvblfError(f"--figure: unknown figure {name!r}; allowed: {', '.join(FIGURE_NAMES)}")
    for f in formats:
        if f not in ("png", "pdf", "svg"):
            raise TvblfError(f"--format: unknown format {f!r}; allowed: png, pdf, svg")
    if size not in ("single", "double"):
        raise TvblfError(f"--size: unknown size {size!r}; allowed: single, double")
    if dpi < 150 or dpi > 1200:
        raise TvblfError(f"--dpi: {dpi} is outside the allowed range 150..1200")
    if jobs is not None and jobs < 1:
        raise TvblfError(f"--jobs: {jobs} is not allowed; give 1 or more worker processes")
    # A directory holding summary.csv is a sweep (issue 9, docs/sweeps.md): each metric against each axis.
    for path in logs:
        if path.is_dir():
            if not (path / "summary.csv").is_file():
                raise TvblfError(f"{path}: is a directory without summary.csv; tvblf plot takes run logs (.h5 "
                                 "files) or a sweep folder written by 'tvblf sweep'")
            if len(logs) > 1:
                raise TvblfError(f"{path}: is a sweep folder; give it alone (one sweep per tvblf plot)")
            from tvblf_cli.figures.sweep import write_sweep_figures

            for written_path in write_sweep_figures(path, out, formats, dpi=dpi):
                typer.echo(str(written_path))
            return

    from tvblf_cli.figures import Style, default_out_dir, load_runs, write_figures

    if not after >= 0 or after != after or after == float("inf"):
        raise TvblfError(f"--after {after:g}: give a time in seconds, 0 or more")
    runs = load_runs(logs, labels=label, joints=joints, start=t_from, end=t_to, after=after)
    target = out if out is not None else default_out_dir(logs, runs)
    written = write_figures(runs, target, names, formats, Style(size=size, title=not no_title), dpi=dpi,
                            workers=jobs)
    for path in written:
        typer.echo(str(path))
