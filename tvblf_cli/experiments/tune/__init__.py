"""`tvblf tune`: gains searched by Optuna over a scenario's keys, every law on the same budget (docs/tuning.md).

The way through::

    TUNE.yaml ──load_tune_file()──▶ TuneSpec: conditions, space, objective, constraints, budget; every scenario and
                                    every range end validated before anything is written (spec.py)
        │ run_tune(): the study in DIR/study.journal (study.py), batches asked, each trial's runs as sweep tasks on
        ▼ the sweep's Dask executor (trials.py, run.py), told in trial order
    DIR/runs/<trial>__<condition>.h5, DIR/trials.csv and .json, DIR/best.yaml, DIR/figures/ (output.py, figures.py)
"""

from tvblf_cli.experiments.tune.output import best_of, best_scenario_text, summaries, write_outputs
from tvblf_cli.experiments.tune.run import TuneProgress, TuneResult, run_tune
from tvblf_cli.experiments.tune.spec import (
    TUNE_FILE_KEYS, Condition, Constraint, Dimension, Objective, TuneError, TuneSpec, load_tune_file,
    parse_constraint, parse_dimension,
)
from tvblf_cli.experiments.tune.study import STUDY_FILE, open_study, trial_seed
from tvblf_cli.experiments.tune.trials import judge, plan_trial, run_name

__all__ = [
    "STUDY_FILE", "TUNE_FILE_KEYS", "Condition", "Constraint", "Dimension", "Objective", "TuneError", "TuneProgress",
    "TuneResult", "TuneSpec", "best_of", "best_scenario_text", "judge", "load_tune_file", "open_study",
    "parse_constraint", "parse_dimension", "plan_trial", "run_name", "run_tune", "summaries", "trial_seed",
    "write_outputs",
]
