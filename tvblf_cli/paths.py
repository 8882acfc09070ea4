"""Where the project's data lives: `scenarios/` and `configs/` sit beside the package in the repository, not
inside it, so an installed tvblf finds them from the folder it is run in.

Search order: the current folder and its parents (a user inside a checkout), then the source tree this package
was imported from (an editable install). A plain `pip install .` copies only the package, which is why the first
place matters.
"""

from __future__ import annotations

from pathlib import Path

from tvblf_cli.errors import ScenarioError

_MARKER = Path("scenarios") / "paper" / "claims.yaml"


def project_root() -> Path | None:
    """The folder holding scenarios/paper/claims.yaml, or None."""
    here = Path.cwd().resolve()
    for base in (here, *here.parents):
        if (base / _MARKER).is_file():
            return base
    source = Path(__file__).resolve().parents[1]
    if (source / _MARKER).is_file():
        return source
    return None


def paper_dir(what: str) -> Path:
    """scenarios/paper of the project, or a one-line error saying how to point at it."""
    root = project_root()
    if root is None:
        raise ScenarioError(
            f"{_MARKER.parent}: not found in {Path.cwd()} or its parents; run tvblf from the repository root "
            f"(the folder with scenarios/ and configs/) or {what}"
        )
    return root / "scenarios" / "paper"
