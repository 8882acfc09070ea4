"""The table of figures (name -> builder) and the atomic write of one figure: what both the file layer
(figures.files) and the workers (figures.pool) need, kept apart from both so that neither imports the other."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Callable

from tvblf_cli.figures.acceleration import plot_acceleration, plot_acceleration_error
from tvblf_cli.figures.band import plot_band
from tvblf_cli.figures.cartesian import plot_cartesian
from tvblf_cli.figures.estimate import plot_estimate
from tvblf_cli.figures.learning import plot_learning
from tvblf_cli.figures.reference import plot_reference
from tvblf_cli.figures.style import STYLE_RC
from tvblf_cli.figures.torque import plot_torque
from tvblf_cli.logs.targets import atomic_target
from tvblf_cli.figures.tracking import plot_position_error, plot_velocity_error

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure


FIGURES: dict[str, Callable[..., "Figure"]] = {
    "position_error": plot_position_error,
    "velocity_error": plot_velocity_error,
    "acceleration": plot_acceleration,
    "acceleration_error": plot_acceleration_error,
    "torque": plot_torque,
    "estimate": plot_estimate,
    "reference": plot_reference,
    "band": plot_band,
    "learning": plot_learning,
    "cartesian": plot_cartesian,
}
"""Figure name -> builder. Every builder takes (runs, style) and returns a Figure."""

ARTICLE_FIGURES = ("position_error", "velocity_error", "acceleration", "acceleration_error", "torque", "estimate",
                   "reference")
"""The figures of the article (docs/figures.md): what `tvblf reproduce` draws for the article's own claims."""


def save_figure(fig: "Figure", path: Path, fmt: str, dpi: int) -> Path:
    """Write ``fig`` atomically (temporary file renamed into place); PNG at ``dpi``, PDF/SVG as vectors."""
    import matplotlib

    from tvblf_cli.figures.panels import layout_once

    with atomic_target(path, "write figure") as tmp, matplotlib.rc_context(getattr(fig, "_tvblf_rc", STYLE_RC)):
        if fmt == "png" and fig.get_layout_engine() is not None and fig.dpi != dpi:
            fig.set_dpi(dpi)  # text is measured for the layout as it will be drawn
        layout_once(fig)  # saved in several formats: laid out once, not at each save
        metadata = {"Software": None} if fmt == "png" else None
        fig.savefig(tmp, format=fmt, dpi=dpi, metadata=metadata)
    return path


