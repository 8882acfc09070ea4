"""`tvblf export`: a run log's time series as one CSV or Parquet table (tvblf_cli/logs/export.py)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer


def export(
    log: Annotated[Path, typer.Argument(help="Run log (.h5)", show_default=False)],
    csv: Annotated[bool, typer.Option("--csv", help="Write CSV (one row per logged step)")] = False,
    parquet: Annotated[bool, typer.Option("--parquet", help="Write Parquet (needs pyarrow: the [parquet] extra)")]
    = False,
    datasets: Annotated[Optional[list[str]], typer.Option(
        "--datasets", "-d", help="Datasets to write, e.g. state/q,control/tau (comma-separated or repeated); "
        "default every time series", show_default=False)] = None,
    out: Annotated[Optional[Path], typer.Option("--out", "-o", help="Output file [default: beside the log, "
                                                "<name>.csv or <name>.parquet]", show_default=False)] = None,
) -> None:
    """Write LOG's time series as a table: time, then one column per dataset and joint (state/q/joint1, ...)."""
    from tvblf_cli.errors import TvblfError
    from tvblf_cli.logs.export import export as write

    if csv == parquet:
        raise TvblfError("export: give one of --csv or --parquet")
    names = [d.strip() for item in datasets for d in item.split(",") if d.strip()] if datasets else None
    written = write(log, "csv" if csv else "parquet", out, names)
    typer.echo(f"wrote {written}")
