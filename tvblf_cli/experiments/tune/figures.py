"""The tune's figures: Optuna's matplotlib visualisations (optimisation history, parameter importances, parallel
coordinates; the Pareto front of a multi-objective tune) drawn under tvblf's figure style, as PNG in DIR/figures/.

A figure Optuna cannot draw for this study (importances need two parameters and a few complete trials) is left
out with a note in DIR/figures/skipped.txt rather than failing the tune."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable

from tvblf_cli.experiments.tune.spec import TuneSpec


def _restyle(fig: Any, title: str) -> None:
    """Undo Optuna's ggplot look (grey panels, large titles) for tvblf's: white panels, light grid, small type."""
    for ax in fig.axes:
        ax.set_facecolor("white")
        ax.grid(True, color="#DDDDDD", linewidth=0.5)
        for loc in ("left", "center", "right"):  # Optuna's own titles: the figure's title says it in tvblf's words
            ax.set_title("", loc=loc)
        for text in ax.texts:  # e.g. the importances' value labels
            text.set_fontsize(7)
        ax.xaxis.label.set_size(8)
        ax.yaxis.label.set_size(8)
        ax.tick_params(labelsize=7)
        for spine in ax.spines.values():
            spine.set_color("#444444")
            spine.set_linewidth(0.6)
        legend = ax.get_legend()
        if legend is not None:
            for text in legend.get_texts():
                text.set_fontsize(7)
    fig.patch.set_facecolor("white")
    fig.suptitle(title, fontsize=9)


def _save(make: Callable[[], Any], path: Path, width: float, height: float, title: str = "") -> None:
    import matplotlib.pyplot as plt

    ax = make()
    axes = list(ax.ravel()) if hasattr(ax, "ravel") else [ax]
    fig = axes[0].figure
    try:
        _restyle(fig, title)
        fig.set_size_inches(width, height)
        fig.tight_layout()
        fig.savefig(path, dpi=150)
    finally:
        plt.close(fig)


_TITLES = {"history": "objective per trial and best so far", "importances": "parameter importances (PED-ANOVA)",
           "parallel": "parallel coordinates", "pareto": "Pareto front"}


def draw(study: Any, spec: TuneSpec, rows: list[dict[str, Any]], out_dir: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from optuna.importance import PedAnovaImportanceEvaluator
    from optuna.visualization import matplotlib as ov

    from tvblf_cli.experiments.tune.study import constraint_values, quiet_optuna
    from tvblf_cli.figures.style import STYLE_RC

    out_dir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    skipped: list[str] = []
    metrics = spec.objective.metrics
    jobs: list[tuple[str, Callable[[], Any], float, float]] = []
    head = f"{spec.path.stem}: "
    for i, m in enumerate(metrics):
        target = (lambda t, i=i: t.values[i]) if spec.multi else None
        suffix = f"_{m}" if spec.multi else ""
        jobs.append((f"history{suffix}", lambda target=target, m=m: ov.plot_optimization_history(
            study, target=target, target_name=m), 7.16, 3.0))
        if len(spec.space) > 1:
            jobs.append((f"importances{suffix}", lambda target=target, m=m: ov.plot_param_importances(
                study, target=target, target_name=m, evaluator=PedAnovaImportanceEvaluator()), 3.5, 2.6))
        jobs.append((f"parallel{suffix}", lambda target=target, m=m: ov.plot_parallel_coordinate(
            study, target=target, target_name=m), 7.16, 3.2))
    if spec.multi and len(metrics) <= 3:
        jobs.append(("pareto", lambda: ov.plot_pareto_front(
            study, target_names=list(metrics),
            constraints_func=(lambda t: constraint_values(t) or [0.0])
            if spec.constraints else None), 3.5, 3.0))
    rc = {**STYLE_RC, "figure.dpi": 150}
    with quiet_optuna(), matplotlib.rc_context(rc):
        for name, make, w, h in jobs:
            path = out_dir / f"{name}.png"
            try:
                _save(make, path, w, h, head + _TITLES.get(name.split("_")[0], name))
                written.append(path)
            except Exception as exc:  # e.g. too few complete trials for importances: leave that figure out
                plt.close("all")
                skipped.append(f"{name}: {type(exc).__name__}: {exc}")
    note = out_dir / "skipped.txt"
    if skipped:
        note.write_text("\n".join(skipped) + "\n")
    elif note.exists():
        note.unlink()
    return written
