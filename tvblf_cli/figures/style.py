"""The figures' shared style: sizes, formats, colours, matplotlib rc, and the canvas every figure is drawn on
(matplotlib's object-oriented API under ``rc_context``, never pyplot, so no global state leaks between figures)."""

from __future__ import annotations

from typing import TYPE_CHECKING
from dataclasses import dataclass
from typing import Any, Callable, Sequence

from tvblf_cli.figures.data import RunData

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure


FORMATS = ("png", "pdf", "svg")


SIZES = {"single": 3.5, "double": 7.16}
"""Figure widths in inches: one and two columns of a two-column journal page (IEEE: 3.5 in and 7.16 in)."""


MIN_DPI = 150


# Okabe & Ito's colour-blind-safe palette; the first run is blue, the second vermilion, ...
RUN_COLORS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000")


REF_COLOR = "#222222"


REF_DASH = (0, (3.0, 2.5))


LIMIT_COLOR = "#B2182B"


WINDOW_COLOR = "#F0C05A"


STATUS_COLOR = "#B2182B"


STYLE_RC: dict[str, Any] = {
    "font.family": "DejaVu Sans",
    "mathtext.fontset": "dejavusans",
    "font.size": 8.0,
    "axes.titlesize": 8.0,
    "axes.labelsize": 8.0,
    "xtick.labelsize": 7.0,
    "ytick.labelsize": 7.0,
    "legend.fontsize": 7.0,
    "figure.titlesize": 9.0,
    "figure.labelsize": 8.0,
    "lines.linewidth": 0.9,
    "axes.linewidth": 0.6,
    "xtick.major.width": 0.6,
    "ytick.major.width": 0.6,
    "xtick.major.size": 2.5,
    "ytick.major.size": 2.5,
    "axes.grid": True,
    "grid.linewidth": 0.4,
    "grid.alpha": 0.45,
    "axes.axisbelow": True,
    "axes.formatter.useoffset": False,
    "axes.formatter.limits": (-3, 4),
    "axes.titlepad": 2.5,
    "legend.frameon": False,
    "legend.handlelength": 1.8,
    "pdf.fonttype": 42,  # TrueType in PDFs: what journals ask for
    "svg.fonttype": "path",
    "path.simplify": True,
}
"""The fixed style: 7-8 pt text (readable at print size in a 3.5 in column), thin lines, light grid."""


@dataclass(frozen=True)
class Style:
    """Figure size and presentation. ``size`` is 'single' (3.5 in, joints stacked) or 'double' (7.16 in, 4 x 2)."""

    size: str = "double"
    title: bool = True
    max_points: int = 2500
    """Longest line drawn: longer series are reduced to per-bucket minima and maxima (chattering stays visible)."""
    dpi: float = 100.0
    """The resolution the figure is laid out at: the PNG's (tvblf plot --dpi), so that text is measured as drawn."""

    @property
    def width(self) -> float:
        return SIZES[self.size]

    @property
    def layout(self) -> str:
        return "grid" if self.size == "double" else "column"


class _Canvas:
    """A figure in the fixed style, built with the OO API under rc_context (nothing global is touched)."""

    def __init__(self, style: Style, height: float) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.style = style
        self.fig = Figure(figsize=(style.width, height), dpi=style.dpi, layout="constrained")
        FigureCanvasAgg(self.fig)
        self.fig.get_layout_engine().set(w_pad=2 / 72, h_pad=2 / 72, wspace=0.02, hspace=0.02)


def _with_style(builder: Callable[..., "Figure"]) -> Callable[..., "Figure"]:
    import functools

    @functools.wraps(builder)
    def wrapped(runs: Sequence[RunData], style: Style | None = None, **kwargs: Any) -> "Figure":
        import matplotlib

        if not runs:
            raise ValueError("no runs to plot")
        style = style or Style()
        with matplotlib.rc_context(STYLE_RC):
            fig = builder(list(runs), style, **kwargs)
        fig._tvblf_rc = dict(STYLE_RC)  # type: ignore[attr-defined]  # re-applied when saving
        return fig

    return wrapped


NOTE_SIZE = 6.5


RUN_DASHES: tuple[Any, ...] = ("-", (0, (5.0, 2.0)), (0, (1.5, 1.5)), (0, (6.0, 1.5, 1.5, 1.5)))
"""Line style per run: later runs are drawn dashed on top, so that curves which coincide stay visible as two."""


def _run_kw(i: int, runs: Sequence[RunData]) -> dict[str, Any]:
    return {"color": RUN_COLORS[i % len(RUN_COLORS)], "ls": RUN_DASHES[i % len(RUN_DASHES)], "zorder": 3 + i * 0.01}
