"""Options that several commands share, spelled and checked once: where the runs of a sweep or a tune execute."""

from __future__ import annotations

from typing import Annotated, Optional

import typer

from tvblf_cli.errors import TvblfError

Jobs = Annotated[Optional[int], typer.Option("--jobs", "-j", min=1,
                                             help="Local worker processes [default: the core count]",
                                             show_default=False)]
Scheduler = Annotated[Optional[str], typer.Option(
    "--scheduler", help="Run on a Dask cluster: its scheduler's address, e.g. tcp://HOST:8786 (DIR must be on a "
                        "file system the workers share)")]


def check_executor(jobs: int | None, scheduler: str | None, what: str, error: type[TvblfError]) -> None:
    """Refuse --jobs beside --scheduler: the cluster's workers, not local processes, run ``what``."""
    if scheduler and jobs is not None:
        raise error(f"--jobs sets the local worker count; with --scheduler the cluster's workers run the {what}")
