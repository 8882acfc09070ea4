"""`tvblf bench`: the closed loop's cost per step next to MuJoCo's own step, start-up, and memory of a long run."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Optional

import typer


def bench(
    json_file: Annotated[Optional[Path], typer.Option("--json", help="Also write the results to this JSON file")] = None,
    quick: Annotated[bool, typer.Option("--quick", help="Short runs and few repeats (seconds; indicative only)")] = False,
    scenario: Annotated[Optional[Path], typer.Option("--scenario", help="Scenario to time (default: the article's "
                                                                       "Fig. 1, scenarios/paper/fig1_tracking.yaml)")] = None,
    repeats: Annotated[Optional[int], typer.Option("--repeats", min=1, help="Timed repeats; the minimum is kept")] = None,
    no_memory: Annotated[bool, typer.Option("--no-memory", help="Skip the long-run memory measurement")] = False,
) -> None:
    """Time the closed loop per controller kind against a bare mj_step loop; report start-up and peak memory."""
    import sys

    from tvblf_cli.experiments.bench import BenchOptions, default_scenario, run_bench

    path = scenario or default_scenario()
    opts = BenchOptions.quick_options(path) if quick else BenchOptions(scenario=path)
    if repeats is not None:
        opts.repeats = repeats
    opts.memory = not no_memory
    if json_file is not None:
        from tvblf_cli.logs import check_writable

        check_writable(json_file.resolve().parent)

    def log(message: str) -> None:
        typer.echo(f"  {message}", err=True)

    res = run_bench(opts, log if sys.stderr.isatty() else (lambda s: None))
    _print(res)
    if json_file is not None:
        import json

        json_file.write_text(json.dumps(res, indent=2) + "\n")
        typer.echo(f"written: {json_file}")


def _print(res: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.table import Table

    console = Console(width=120)
    m = res["machine"]
    console.print(f"machine: {m['cpu']}, {m['cpus']} CPUs, {m['platform']}")
    console.print(f"versions: python {m['python']}, mujoco {m['mujoco']}, numba {m['numba']}, numpy {m['numpy']}, "
                  f"h5py {m['h5py']}")
    console.print(f"load average before/after: {res['load_average_before']} / {res['load_average_after']}")
    console.print(f"scenario: {res['scenario']} ({res['n_steps']} steps per timed run, minimum of "
                  f"{res['repeats']} repeats{', QUICK: indicative only' if res['quick'] else ''})")
    console.print(f"bare mj_step (Python loop): {res['bare_step_us']:.2f} us/step, "
                  f"{res['bare_steps_per_s']:,.0f} steps/s")
    table = Table(title="closed loop per simulated step (wall; ratio to the bare step)", title_justify="left")
    for col in ("controller", "logged us", "ratio", "steps/s", "no log us", "ratio ", "steps/s ", "status"):
        table.add_column(col, justify="left" if col in ("controller", "status") else "right")
    for kind, row in res["controllers"].items():
        st = row["log_status"] if row["log_status"] == row["nolog_status"] else f"{row['log_status']}/{row['nolog_status']}"
        if st != "completed":
            st += f" after {row['log_steps']} steps"
        table.add_row(kind, f"{row['log_step_us']:.2f}", f"{row['log_ratio']:.2f}", f"{row['log_steps_per_s']:,.0f}",
                      f"{row['nolog_step_us']:.2f}", f"{row['nolog_ratio']:.2f}", f"{row['nolog_steps_per_s']:,.0f}",
                      st)
    console.print(table)
    main = res["controllers"].get(res["scenario_controller"])
    if main is not None:
        console.print(f"per run, not per step: log file created in {main['log_log_create_ms']:.1f} ms, closed in "
                      f"{main['log_log_close_ms']:.1f} ms; CPU-time ratios (logged/no log): "
                      f"{main['log_cpu_ratio']:.2f}/{main['nolog_cpu_ratio']:.2f}")
    if "scenario_simulated_s" in res:
        console.print(f"simulated part of the scenario ({res['scenario_steps']} steps): "
                      f"{res['scenario_simulated_s']:.3f} s")
    if main is not None:
        console.print(f"streamed run summary: {main['log_summary_us']:.3f} us/step "
                      f"({100 * main['log_summary_share']:.1f} % of a logged step)")
    p = res["process"]
    console.print(f"tvblf run as a process (warm caches): {p['process_s']:.2f} s "
                  f"(peak RSS {p['process_peak_rss_mb']:.0f} MB)")
    if "marginal" in res:
        mg = res["marginal"]
        short, long_ = mg["durations_s"]
        for every, row in mg["by_log_every"].items():
            console.print(f"whole process, {long_:g} s minus {short:g} s (log_every {every}, summary included): "
                          f"{row['marginal_us']:.2f} us per extra step (CPU {row['marginal_cpu_us']:.2f}), "
                          f"{row['ratio']:.2f}x the bare step (CPU time {row['cpu_ratio']:.2f}x), medians of "
                          f"{len(row['repeats'])} repeats (the bare step moved {100 * row['bare_drift']:.0f} % "
                          f"within a repeat); ratio of the minima {row['ratio_of_minima']:.2f}x")
    phases = ", ".join(f"{k} {v:.3f}" for k, v in res["startup"].items())
    console.print(f"start-up phases (s): {phases}")
    if "memory" in res:
        mem = res["memory"]
        console.print(f"memory: {mem['long_duration_s']:g} s run, log_every {mem['log_every']}: peak RSS "
                      f"{mem['long_peak_rss_mb']:.0f} MB (log {mem['long_log_mb']:.0f} MB, {mem['long_wall_s']:.1f} s); "
                      f"{mem['short_duration_s']:g} s run: {mem['short_peak_rss_mb']:.0f} MB; growth "
                      f"{mem['growth_mb']:+.0f} MB")
    refs = res.get("references", {})
    if refs:
        from tvblf_cli.experiments.bench import TARGET_REFERENCE_RATIO

        rt = Table(title=f"reference kinds (issue 25), the scenario's law, logged: whole step (min over repeats, "
                   f"interleaved; median ratio beside) and the compiled evaluator alone; target: evaluator's extra "
                   f"cost <= {100 * (TARGET_REFERENCE_RATIO - 1):.0f} % of the sinusoid's step", title_justify="left")
        for col in ("trajectory", "us/step", "/ sinusoid", "median / sinusoid", "evaluate ns", "extra %",
                    "table kB", "met", "status"):
            rt.add_column(col, justify="left" if col in ("trajectory", "status") else "right")
        for kind, row in refs.items():
            extra = 100 * (row["eval_ratio_to_sinusoid"] - 1.0)
            met = "" if kind == "sinusoid" else ("yes" if row["eval_ratio_to_sinusoid"] <= TARGET_REFERENCE_RATIO
                                                 else "NO")
            rt.add_row(kind, f"{row['log_step_us']:.3f}", f"{row['ratio_to_sinusoid']:.4f}",
                       f"{row['median_ratio_to_sinusoid']:.4f}", f"{row['eval_ns']:.1f}", f"{extra:+.2f}",
                       f"{row.get('table_bytes', 0) / 1e3:.1f}", met, row.get("status", ""))
        console.print(rt)
    targets = Table(title="targets (issues 7, 18 and 25)", title_justify="left")
    for col in ("target", "value", "limit", "met"):
        targets.add_column(col, justify="left" if col == "target" else "right")
    for t in res["targets"]:
        targets.add_row(t["target"], f"{t['value']:.3g}", f"{t['limit']:.3g}", "yes" if t["met"] else "NO")
    console.print(targets)
