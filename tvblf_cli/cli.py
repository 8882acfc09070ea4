"""The ``tvblf`` command line. Parsing and error mapping only: each command calls one library function.

Heavy libraries (mujoco, numba, h5py, matplotlib) are imported inside the commands so that ``--help`` and argument
errors answer at once. A :class:`~tvblf_cli.errors.TvblfError` becomes one line on stderr and its exit code
(2 bad input, 3 diverged or failed, 128+signal interrupted); 1 is a command's own negative finding (a sweep run
failed, a verdict changed, two dynamics libraries disagree); anything else is a bug: its traceback and exit 70.
"""

from __future__ import annotations

import sys

import typer

from tvblf_cli.commands import compare as _compare
from tvblf_cli.commands import export as _export
from tvblf_cli.commands import model as _model
from tvblf_cli.commands import plot as _plot
from tvblf_cli.commands import render as _render
from tvblf_cli.commands import bench as _bench
from tvblf_cli.commands import reproduce as _reproduce
from tvblf_cli.commands import run as _run
from tvblf_cli.commands import sweep as _sweep
from tvblf_cli.commands import tune as _tune

app = typer.Typer(
    name="tvblf",
    help="Experiment runner for constrained adaptive control of robot arms (TVBLF neural-network control, "
    "KUKA iiwa14, MuJoCo).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

def _print_version(value: bool) -> None:
    """``tvblf --version``: this package's version (the one every log records as ``tvblf_version``) and those of
    the libraries that decide its numbers, read from the installed packages' metadata (no heavy import)."""
    if not value:
        return
    from importlib.metadata import PackageNotFoundError, version

    from tvblf_cli import __version__

    def of(name: str) -> str:
        try:
            return version(name)
        except PackageNotFoundError:
            return "not installed"

    libs = ", ".join(f"{name} {of(name)}" for name in ("mujoco", "numba", "numpy", "pin", "h5py"))
    typer.echo(f"tvblf {__version__} ({libs}; python {sys.version.split()[0]})")
    raise typer.Exit()


@app.callback()
def _root(version: bool = typer.Option(False, "--version", callback=_print_version, is_eager=True,
                                       help="Print tvblf's version (and its libraries') and exit")) -> None:
    pass


# One line per command; each command lives in tvblf_cli/commands/<name>.py.
app.command("run")(_run.run)
app.command("validate")(_run.validate)
app.command("schema")(_run.schema)
app.command("model")(_model.model)
app.command("bench")(_bench.bench)
app.command("sweep")(_sweep.sweep)
app.command("tune")(_tune.tune)
app.command("compare")(_compare.compare)
app.command("export")(_export.export)
app.command("plot")(_plot.plot)
app.command("render")(_render.render)
app.command("reproduce")(_reproduce.reproduce)


def _err(message: str) -> None:
    typer.echo(f"tvblf: error: {message}", err=True)


def main() -> None:
    """Console entry point: run the app, turning TvblfErrors into one line and an exit code."""
    from tvblf_cli.errors import TvblfError

    try:
        # Without standalone mode click returns (not raises) the code of a typer.Exit raised by a command.
        code = app(standalone_mode=False)
        if isinstance(code, int) and code != 0:
            sys.exit(code)
    except TvblfError as exc:
        _err(str(exc))
        sys.exit(exc.exit_code)
    except typer.Exit as exc:
        sys.exit(exc.exit_code)
    except typer.Abort:
        _err("aborted")
        sys.exit(130)
    except KeyboardInterrupt:  # Ctrl-C outside a run's own handling (loading, reading, drawing): a line, not 130 alone
        _err("interrupted by SIGINT (Ctrl-C); the command did not finish")
        sys.exit(130)
    except Exception as exc:  # usage errors from click (vendored by recent typer as typer._click)
        if _is_click_error(exc):
            exc.show()  # type: ignore[attr-defined]
            sys.exit(getattr(exc, "exit_code", 2))
        # A bug in tvblf: its traceback, and an exit code of its own (sysexits' EX_SOFTWARE), so that exit 1 keeps
        # its one meaning, "the command ran and its check found a difference" (docs/errors.md)
        import traceback

        traceback.print_exc()
        _err(f"internal error ({type(exc).__name__}): a bug in tvblf; please report it with the traceback above")
        sys.exit(INTERNAL_ERROR)


INTERNAL_ERROR = 70
"""Exit code of a bug in tvblf (an exception that is not a TvblfError)."""


def _is_click_error(exc: Exception) -> bool:
    classes = []
    try:
        from typer._click.exceptions import ClickException as vendored  # typer >= 0.20

        classes.append(vendored)
    except ImportError:
        pass
    try:
        import click

        classes.append(click.ClickException)
    except ImportError:
        pass
    return isinstance(exc, tuple(classes))


if __name__ == "__main__":  # pragma: no cover
    main()
