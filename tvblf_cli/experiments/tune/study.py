"""The Optuna study of a tune: stored in DIR/study.journal (Optuna's journal file storage: an append-only log of
operations, written with a file lock, so it survives a crash of the client at any point and several processes may
read and write it), the sampler of each trial, and the distributions of the space."""

from __future__ import annotations

import contextlib
import warnings
from pathlib import Path
from typing import Any, Iterator

import numpy as np

from tvblf_cli.experiments.tune.spec import Dimension, TuneError, TuneSpec

STUDY_FILE = "study.journal"
STUDY_NAME = "tvblf-tune"
LAG = 2
"""Batches in flight in a new study (run.py): batch k+2 is asked once batch k is told. 2 keeps every worker busy up
to ``batch`` workers; more would let the sampler see less of the results at each ask for no gain at 2 workers."""


def study_lag(study: Any) -> int:
    """The batches in flight of this study: stored when it was created; a study without it was made by the
    batch-barrier schedule (lag 1) and is resumed by it, so its trials stay the ones it would have had."""
    return int(study.user_attrs.get("lag", 1))


@contextlib.contextmanager
def quiet_optuna() -> Iterator[None]:
    """Optuna logs every trial at INFO and warns that its journal storage and matplotlib plots are experimental:
    the tune reports progress itself."""
    import optuna

    level = optuna.logging.get_verbosity()
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            warnings.filterwarnings("ignore", message=".*constraints_func.*")
            yield
    finally:
        optuna.logging.set_verbosity(level)


def distribution(dim: Dimension) -> Any:
    from optuna.distributions import CategoricalDistribution, FloatDistribution, IntDistribution

    if dim.dist == "loguniform":
        return FloatDistribution(dim.low, dim.high, log=True)
    if dim.dist == "uniform":
        return FloatDistribution(dim.low, dim.high)
    if dim.dist == "int":
        return IntDistribution(int(dim.low), int(dim.high))
    return CategoricalDistribution(list(dim.choices))


def trial_seed(seed: int, number: int) -> int:
    """The sampler's seed for trial ``number``: a fresh, seeded sampler per trial makes a trial's draw depend only
    on (seed, number, the trials before it in storage), not on how many processes asked before, nor on whether the
    client was restarted in between (docs/tuning.md, Determinism)."""
    return int(np.random.SeedSequence([seed, number]).generate_state(1)[0])


RECORD_ATTR = "tvblf"
"""The user attribute holding what a tune measured of a trial (its runs, statuses, constraints, ...; run._tell),
as one JSON object: one journal append per trial instead of one per field."""


def trial_record(trial: Any) -> dict[str, Any]:
    """What the tune measured of a trial: the ``tvblf`` user attribute, or for a trial told before it existed
    (journals of 2026-12-23 and 2026-12-24, one user attribute per field) the user attributes themselves."""
    attrs = trial.user_attrs
    record = attrs.get(RECORD_ATTR)
    return record if isinstance(record, dict) else attrs


def constraint_values(trial: Any) -> list[float]:
    return list(trial_record(trial).get("constraint_violations", []))


def make_sampler(spec: TuneSpec, number: int) -> Any:
    import optuna

    seed = trial_seed(spec.seed, number)
    with_constraints = constraint_values if spec.constraints else None
    if spec.sampler == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    if spec.sampler == "cmaes":
        # CMA-ES keeps its state in the trials' system attributes (the storage), so a new sampler resumes it; it
        # has no notion of constraints: an infeasible trial is told with its objective (docs/tuning.md)
        return optuna.samplers.CmaEsSampler(seed=seed, n_startup_trials=spec.startup, warn_independent_sampling=False,
                                            independent_sampler=optuna.samplers.RandomSampler(seed=seed))
    return optuna.samplers.TPESampler(seed=seed, n_startup_trials=spec.startup, constraints_func=with_constraints)


def open_study(spec: TuneSpec, out_dir: Path, force: bool) -> Any:
    """Create the study in ``out_dir``, or load the one there if it is this tune file's (same fingerprint).

    Raises:
        TuneError: DIR holds the study of another tune file (and not --force); nothing is written then.
    """
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    journal = out_dir / STUDY_FILE
    fingerprint = spec.fingerprint()
    if journal.exists():
        try:
            old = _stored_fingerprint(journal)
        except TuneError:
            if not force:
                raise
            old = None
        if old != fingerprint:
            if not force:
                raise TuneError(f"{journal}: the study of another tune file (or of this one before an edit of its "
                                "scenarios, space, objective, constraints or sampler); use another --out, or --force "
                                "to start this tune afresh there")
            journal.unlink()
    out_dir.mkdir(parents=True, exist_ok=True)
    storage = JournalStorage(JournalFileBackend(str(journal)))
    directions = ["minimize"] * len(spec.objective.metrics)
    with quiet_optuna():
        study = optuna.create_study(storage=storage, study_name=STUDY_NAME, directions=directions,
                                    load_if_exists=True, sampler=make_sampler(spec, 0))
        if "fingerprint" not in study.user_attrs:
            study.set_user_attr("fingerprint", fingerprint)
            study.set_user_attr("tune_file", str(spec.path))
            study.set_user_attr("metrics", list(spec.objective.metrics))
            if not study.get_trials(deepcopy=False):  # a new study: two batches in flight (run.py)
                study.set_user_attr("lag", LAG)
    return study


def _stored_fingerprint(journal: Path) -> str | None:
    """The fingerprint in a journal, read without taking its lock or writing anything."""
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    try:
        with quiet_optuna():
            storage = JournalStorage(JournalFileBackend(str(journal)))
            study = optuna.load_study(study_name=STUDY_NAME, storage=storage)
            return study.user_attrs.get("fingerprint")
    except Exception as exc:  # a damaged or foreign file: refuse it like another study's
        raise TuneError(f"{journal}: not a tvblf tune study ({type(exc).__name__}: {exc}); use another --out, or "
                        "remove the file") from None
