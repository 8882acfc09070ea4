"""`tvblf compare`: per-joint metrics of run logs, each run as a ratio to a baseline (docs/metrics.md)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer


def compare(
    baseline: Annotated[Path, typer.Argument(help="Baseline run log (.h5); ratios are to this run",
                                             show_default=False)],
    runs: Annotated[list[Path], typer.Argument(help="Run logs to compare with the baseline", show_default=False)],
    after: Annotated[float, typer.Option("--after", help="Start of the steady-state window (s): tracking, "
                                         "chattering, effort and estimation use t >= AFTER")] = 1.0,
    cutoff_hz: Annotated[float, typer.Option("--cutoff-hz", help="Cut-off frequency of the high-frequency "
                                             "chattering powers (Hz)")] = 10.0,
    cutoff_old: Annotated[Optional[float], typer.Option("--cutoff", hidden=True,
                                                        help="Former name of --cutoff-hz")] = None,
    json_out: Annotated[Optional[Path], typer.Option("--json", help="Also write the comparison as JSON here",
                                                     show_default=False)] = None,
    csv_out: Annotated[Optional[Path], typer.Option("--csv", help="Also write the comparison as CSV (one row per "
                                                    "run, metric and joint) here", show_default=False)] = None,
) -> None:
    """Compare RUNS with BASELINE: tracking, constraint, chattering, effort and estimation metrics per joint."""
    from tvblf_cli.analysis import compare as cmp
    from tvblf_cli.errors import TvblfError
    from tvblf_cli.logs.targets import check_file_target, write_text_atomic

    if cutoff_old is not None:  # the option's name before it became --cutoff-hz, as in tvblf sweep
        if cutoff_hz != 10.0 and cutoff_hz != cutoff_old:
            raise TvblfError(f"--cutoff {cutoff_old:g} and --cutoff-hz {cutoff_hz:g}: give one (--cutoff is the "
                             "former name of --cutoff-hz)")
        cutoff_hz = cutoff_old
    for path, option in ((json_out, "--json"), (csv_out, "--csv")):
        if path is not None:
            check_file_target(path, option)
    result = cmp.compare(baseline, runs, after=after, cutoff_hz=cutoff_hz)
    texts = []
    if json_out is not None:
        import json

        texts.append((json_out, json.dumps(result.to_json(), indent=2) + "\n"))
    if csv_out is not None:
        texts.append((csv_out, result.to_csv()))
    for path, text in texts:
        write_text_atomic(path, text)
    typer.echo(cmp.format_table(result), nl=False)
    for path, _ in texts:
        typer.echo(f"wrote {path}")
