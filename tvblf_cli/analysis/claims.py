"""Claims of the article as data (scenarios/paper/claims.yaml), and their evaluation against run logs.

A claim quotes the article, names the runs and metrics it is judged by and one or more criteria; its verdict is
``reproduced`` when every criterion holds. The file also records ``expected``, our current finding, so that a
changed finding fails the reproduction and becomes a reviewed edit of data rather than of code.

Criteria (metrics are per joint, from :func:`tvblf_cli.analysis.metrics.all_metrics` over a time window; the
flange's :data:`~tvblf_cli.analysis.metrics.TASK_METRICS`, e.g. ``min_task_margin`` of an ``envelope.task``, are
one value, judged as a single joint):

* ``threshold``: ``metric(run) OP value`` (or ``metric / per`` of the same run);
* ``ordering``: ``metric(lower) < factor * metric(higher)`` (the ``lower`` run is the one expected smaller);
* ``similar``: ``|metric(a) / metric(b) - 1| <= rel_tol``;
* ``status``: the run ended as stated (``completed`` or ``diverged``: e.g. "without learning the arm falls").

A window is in seconds (``start``, ``end``) or in fractions of the run's duration (``start_fraction``,
``end_fraction``: ``{start_fraction: 0.5}`` is the second half of the run, whatever its length, so a claim means
the same in a ``--quick`` run). Its default start is 1 s (after the start-up transient) for every metric but the
constraint ones (``min_margin``, ``violations``, ...), which cover the whole log from t = 0 unless a start is given.

``joints`` selects joints (1-based) or ``all``; ``require`` says whether every selected joint must satisfy the
criterion (``all``), at least one (``any``), or the criterion applies to the ``max``/``mean`` over the joints.

A run may take command-line style ``overrides`` of its scenario (and ``quick_overrides`` under ``--quick``). A
**condition** names runs to use instead of others (e.g. the same experiment with the drag as a body); a claim's
``under`` lists conditions, each with its recorded finding, and is then also judged with its runs so replaced,
reported as ``<id>.<condition>`` (:func:`expand`).

A study that is not an article (scenarios/constrained/) words its claims as ``statement`` instead of ``article``,
and may declare its own ``figures`` (sets of runs drawn overlaid) and a ``summary`` table of metrics per run.
"""

from __future__ import annotations

import operator
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Callable, Literal, Union

import numpy as np
import yaml
from pydantic import Field, ValidationError, model_validator

from tvblf_cli.analysis.metrics import METRICS, TASK_METRICS
from tvblf_cli.errors import ScenarioError
from tvblf_cli.logs import RunLog
from tvblf_cli.scenario.types import StrictModel

_OPS: dict[str, Callable[[Any, Any], Any]] = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge}


class Window(StrictModel):
    start: float = Field(default=1.0, ge=0, description="Window start (s)")
    end: float | None = Field(default=None, description="Window end (s); none = end of run")
    start_fraction: float | None = Field(default=None, ge=0, lt=1,
                                         description="Window start as a fraction of the run's duration (instead of start)")
    end_fraction: float | None = Field(default=None, gt=0, le=1,
                                       description="Window end as a fraction of the run's duration (instead of end)")

    @model_validator(mode="after")
    def _one_form_per_edge(self) -> "Window":
        if self.start_fraction is not None and "start" in self.model_fields_set:
            raise ValueError("give start or start_fraction, not both")
        if self.end_fraction is not None and self.end is not None:
            raise ValueError("give end or end_fraction, not both")
        if self.start_fraction is not None and self.end_fraction is not None and \
                not self.start_fraction < self.end_fraction:
            raise ValueError("start_fraction must be below end_fraction")
        return self

    @property
    def relative(self) -> bool:
        return self.start_fraction is not None or self.end_fraction is not None

    def bounds(self, duration: float | None) -> tuple[float, float | None]:
        """(start, end) in seconds for a run of this duration (end None = the end of the run)."""
        if self.relative and duration is None:
            raise ValueError("a window in fractions of the run needs the run's duration")
        start = self.start if self.start_fraction is None else self.start_fraction * duration  # type: ignore[operator]
        end = self.end if self.end_fraction is None else self.end_fraction * duration  # type: ignore[operator]
        return start, end

    def text(self, duration: float | None = None) -> str:
        if self.relative and duration is None:
            lo = f"{100 * (self.start_fraction or 0):g} %" if self.start_fraction is not None else f"{self.start:g} s"
            hi = f"{100 * self.end_fraction:g} %" if self.end_fraction is not None else \
                ("end" if self.end is None else f"{self.end:g} s")
            return f"t in [{lo}, {hi}] of the run"
        start, end = self.bounds(duration)
        return f"t in [{start:g}, {'end' if end is None else f'{end:g}'}] s"


class _CriterionBase(StrictModel):
    metric: str = Field(description="A key of tvblf_cli.analysis.metrics.all_metrics")
    window: Window = Field(default_factory=Window)
    joints: Union[Literal["all"], list[Annotated[int, Field(ge=1)]]] = Field(
        default="all", description="1-based joint numbers of the run's arm, or all (checked against the arm when "
        "the claim is judged)")
    require: Literal["all", "any", "max", "mean"] = "all"

    @model_validator(mode="before")
    @classmethod
    def _constraint_metrics_from_the_start(cls, data: Any) -> Any:
        """A constraint metric (margins, violations, band use) covers the whole log unless the window's start is
        given, as in docs/metrics.md and the report's summary: "never leaves the envelope" must see the start-up.
        The other metrics start at 1 s by default (after the start-up transient)."""
        if not isinstance(data, dict):
            return data
        info = METRICS.get(data.get("metric", ""))
        if info is None or info.group != "constraint":
            return data
        w = data.get("window")
        if w is None:
            return {**data, "window": {"start": 0.0}}
        if isinstance(w, dict) and "start" not in w and "start_fraction" not in w:
            return {**data, "window": {**w, "start": 0.0}}
        return data


class Threshold(_CriterionBase):
    kind: Literal["threshold"] = "threshold"
    run: str
    op: Literal["<", "<=", ">", ">="]
    value: float
    per: str | None = Field(default=None, description="Divide the metric by this metric of the same run first")


class Ordering(_CriterionBase):
    kind: Literal["ordering"] = "ordering"
    lower: str = Field(description="Run expected to have the smaller metric")
    higher: str
    factor: float = Field(default=1.0, gt=0, description="lower < factor * higher")
    higher_window: Window | None = Field(
        default=None, description="Window for the higher run (default: the same window); lets a run be compared "
        "with itself at another time, e.g. after a disturbance against before it")


class Similar(_CriterionBase):
    kind: Literal["similar"] = "similar"
    runs: list[str] = Field(min_length=2, max_length=2)
    rel_tol: float = Field(gt=0)


class Status(StrictModel):
    kind: Literal["status"] = "status"
    run: str
    status: Literal["completed", "diverged"] = Field(description="How the run must end")


Criterion = Annotated[Union[Threshold, Ordering, Similar, Status], Field(discriminator="kind")]


class RunSpec(StrictModel):
    scenario: str = Field(description="Scenario file, relative to claims.yaml")
    quick_duration: float | None = Field(default=None, gt=0, description="Duration used by --quick (s)")
    overrides: list[str] = Field(default_factory=list, description="key.path=value overrides of the scenario, as "
                                 "on tvblf run's command line")
    quick_overrides: list[str] = Field(default_factory=list, description="More overrides used by --quick only")
    status: Literal["completed", "diverged"] = Field(
        default="completed", description="How the run is expected to end; a diverging run is a finding (kept log, "
        "exit 0 of the reproduction) only when declared here")


Verdict = Literal["reproduced", "not_reproduced"]


class Condition(StrictModel):
    description: str = Field(description="What the condition changes, for the report")
    runs: dict[str, str] = Field(min_length=1, description="run -> the run used instead under this condition")


class Claim(StrictModel):
    id: str = Field(pattern=r"^[A-Za-z0-9_.-]+$")
    article: str | None = Field(default=None, description="The article's words, briefly, with section/figure")
    statement: str | None = Field(
        default=None, description="A study's own statement, in words (instead of article, for claims no article makes)")
    figure: str | None = Field(default=None, description="Our figure that shows it (relative to the output folder)")
    criteria: list[Criterion] = Field(min_length=1)
    expected: Verdict
    note: str = ""
    under: dict[str, Verdict] = Field(default_factory=dict, description="Also judge the claim under these "
                                      "conditions (the file's 'conditions'), each with its recorded finding")

    @model_validator(mode="after")
    def _one_wording(self) -> "Claim":
        if (self.article is None) == (self.statement is None):
            raise ValueError("give exactly one of article (the article's words) and statement (a study's own)")
        return self

    @property
    def words(self) -> str:
        """What the claim says: the article's words or the study's statement."""
        return self.article if self.article is not None else str(self.statement)


class FigureSet(StrictModel):
    """Runs drawn overlaid in one set of figures (one colour per run, in this order)."""

    runs: list[str] = Field(min_length=1)
    title: str = ""
    figures: list[str] | None = Field(default=None, description="Figure names (tvblf plot --figure); none = all")


class SummarySpec(StrictModel):
    """A table in the report: per run, each metric of its worst joint (smallest margin, largest of the others)."""

    metrics: list[str] = Field(min_length=1, description="Keys of tvblf_cli.analysis.metrics.METRICS")
    window: Window = Field(default_factory=Window, description="Window of the non-constraint metrics")


class ClaimsFile(StrictModel):
    runs: dict[str, RunSpec]
    conditions: dict[str, Condition] = Field(default_factory=dict)
    claims: list[Claim]
    figures: dict[str, FigureSet] | None = Field(
        default=None, description="Figure sets, each drawn into figures/<key>/; none = the article's sets")
    summary: SummarySpec | None = Field(default=None, description="A table of metrics per run in the report")

    @model_validator(mode="after")
    def _runs_exist(self) -> "ClaimsFile":
        for name, cond in self.conditions.items():
            for old, new in cond.runs.items():
                for run in (old, new):
                    if run not in self.runs:
                        raise ValueError(f"condition {name}: run {run!r} is not declared under runs")
        for claim in self.claims:
            used = set()
            for c in claim.criteria:
                for run in _runs_of(c):
                    if run not in self.runs:
                        raise ValueError(f"claim {claim.id}: run {run!r} is not declared under runs")
                    used.add(run)
            for name in claim.under:
                if name not in self.conditions:
                    raise ValueError(f"claim {claim.id}: condition {name!r} is not declared under conditions")
                if not used & set(self.conditions[name].runs):
                    raise ValueError(f"claim {claim.id}: condition {name!r} replaces none of its runs")
        for key, fs in (self.figures or {}).items():
            for run in fs.runs:
                if run not in self.runs:
                    raise ValueError(f"figures {key}: run {run!r} is not declared under runs")
        if self.summary is not None:
            for m in self.summary.metrics:
                if m not in METRICS and m not in TASK_METRICS:
                    raise ValueError(f"summary: unknown metric {m!r} (known: {', '.join([*METRICS, *TASK_METRICS])})")
        ids = [c.id for c in expand(self)]
        if len(set(ids)) != len(ids):
            raise ValueError("claim ids must be unique")
        return self


def _renamed(c: Any, runs: dict[str, str]) -> Any:
    if isinstance(c, Threshold):
        return c.model_copy(update={"run": runs.get(c.run, c.run)})
    if isinstance(c, Ordering):
        return c.model_copy(update={"lower": runs.get(c.lower, c.lower), "higher": runs.get(c.higher, c.higher)})
    return c.model_copy(update={"runs": [runs.get(r, r) for r in c.runs]})


def expand(spec: ClaimsFile) -> list[Claim]:
    """Every claim as written, each followed by its variants under the conditions it lists: the same criteria on
    the condition's runs, id ``<id>.<condition>``, the condition's recorded finding."""
    out = []
    for claim in spec.claims:
        out.append(claim)
        for name, expected in claim.under.items():
            cond = spec.conditions[name]
            note = f"Under condition {name}: {cond.description.strip()}"
            out.append(claim.model_copy(update={
                "id": f"{claim.id}.{name}", "criteria": [_renamed(c, cond.runs) for c in claim.criteria],
                "expected": expected, "under": {}, "note": note + ("\n\n" + claim.note if claim.note else "")}))
    return out


def _runs_of(c: Any) -> list[str]:
    if isinstance(c, (Threshold, Status)):
        return [c.run]
    if isinstance(c, Ordering):
        return [c.lower, c.higher]
    return list(c.runs)


def precheck(spec: ClaimsFile, claims_path: Path | str, runs: dict[str, tuple[int, float]]) -> None:
    """Every criterion against the runs it reads, before any run starts: a known metric, joints of that run's arm
    (``runs[name] = (joints, duration)``) and a window that starts before that run's end. One line naming the
    claims file and the claim (exit 2, nothing run, nothing written)."""
    known = [*METRICS, *TASK_METRICS]
    for claim in expand(spec):
        where = f"{claims_path}: claim {claim.id}"
        for c in claim.criteria:
            if isinstance(c, Status):
                continue
            metrics = [c.metric] + ([c.per] if isinstance(c, Threshold) and c.per else [])
            for m in metrics:
                if m not in known:
                    import difflib

                    close = difflib.get_close_matches(m, known, n=1)
                    hint = f"did you mean '{close[0]}'? " if close else ""
                    raise ScenarioError(f"{where}: unknown metric {m!r}; {hint}(known: {', '.join(known)})")
            windows = [(run, c.window) for run in _runs_of(c)]
            if isinstance(c, Ordering) and c.higher_window is not None:
                windows[1] = (c.higher, c.higher_window)
            for run, window in windows:
                n, duration = runs[run]
                if c.joints != "all":
                    beyond = [j for j in c.joints if j > n]
                    if beyond:
                        raise ScenarioError(f"{where}: joints: joint {beyond[0]} does not exist: run {run!r} has {n} "
                                            f"joints (1..{n})")
                start, end = window.bounds(duration)
                if start >= duration:
                    raise ScenarioError(f"{where}: window: starts at t = {start:g} s, at or after the end of run "
                                        f"{run!r} (duration {duration:g} s): it would have no rows")
                if end is not None and end <= start:
                    raise ScenarioError(f"{where}: window: ends at t = {end:g} s, not after its start ({start:g} s)")


def load_claims(path: Path) -> ClaimsFile:
    from tvblf_cli.scenario.loading import _parse_yaml, _read_text
    from tvblf_cli.scenario.wording import format_validation_error

    data = _parse_yaml(_read_text(path), str(path))
    try:
        return ClaimsFile.model_validate(data)
    except ValidationError as exc:
        msg = format_validation_error(exc, str(path), data, model=ClaimsFile)
        raise ScenarioError(msg) from None


@dataclass
class CriterionResult:
    text: str
    measured: dict[str, list[float]]
    value: float | None
    passed: bool


@dataclass
class ClaimResult:
    claim: Claim
    results: list[CriterionResult]

    @property
    def verdict(self) -> str:
        return "reproduced" if all(r.passed for r in self.results) else "not_reproduced"

    @property
    def as_expected(self) -> bool:
        return self.verdict == self.claim.expected


MetricFn = Callable[[RunLog, float, float | None], dict[str, np.ndarray]]


def _select(values: np.ndarray, joints: Any, run: str = "") -> np.ndarray:
    if joints == "all":
        return values
    beyond = [j for j in joints if j > len(values)]
    if beyond:
        raise ScenarioError(f"a criterion selects joint {beyond[0]}, but run {run!r} has {len(values)} joints")
    return values[[j - 1 for j in joints]]


def _reduce(passed: np.ndarray, require: str) -> bool:
    return bool(np.all(passed)) if require == "all" else bool(np.any(passed))


def _joint_label(joints: Any) -> str:
    return "all joints" if joints == "all" else "joint " + ", ".join(str(j) for j in joints)


def evaluate(claim: Claim, metric_of: Callable[[str, str, Window], np.ndarray],
             status_of: Callable[[str], tuple[str, float]] | None = None,
             duration_of: Callable[[str], float] | None = None) -> ClaimResult:
    """Evaluate one claim; ``metric_of(run, metric, window)`` returns that metric per joint, ``status_of(run)`` how
    the run ended and when (s), ``duration_of(run)`` its duration (to state fraction windows in seconds)."""
    results = []
    for c in claim.criteria:
        if isinstance(c, Status):
            if status_of is None:
                raise ValueError("a status criterion needs the runs' statuses")
            got, t_end = status_of(c.run)
            text = f"status({c.run}) is {c.status}"
            results.append(CriterionResult(text, {f"{c.run}: {got}, ended at t (s)": [t_end]}, None, got == c.status))
            continue
        first = _runs_of(c)[0]
        win = c.window.text(duration_of(first) if duration_of else None)
        where = f"{_joint_label(c.joints)}, {win}"
        agg = c.require in ("max", "mean")
        if isinstance(c, Threshold):
            v = _select(metric_of(c.run, c.metric, c.window), c.joints, c.run)
            name = c.metric
            if c.per is not None:
                v = v / _select(metric_of(c.run, c.per, c.window), c.joints, c.run)
                name = f"{c.metric}/{c.per}"
            op = _OPS[c.op]
            if agg:
                x = float(np.max(v) if c.require == "max" else np.mean(v))
                passed, value = bool(op(x, c.value)), x
            else:
                passed, value = _reduce(op(v, c.value), c.require), None
            text = f"{name}({c.run}) {c.op} {c.value:g} [{c.require} of {where}]"
            measured = {c.run: v.tolist()}
        elif isinstance(c, Ordering):
            lo = _select(metric_of(c.lower, c.metric, c.window), c.joints, c.lower)
            hi_win = c.higher_window or c.window
            hi = _select(metric_of(c.higher, c.metric, hi_win), c.joints, c.higher)
            if agg:
                red = np.max if c.require == "max" else np.mean
                ratio = float(red(lo) / red(hi)) if red(hi) != 0 else float("inf")
                passed, value = ratio < c.factor, ratio
            else:
                passed, value = _reduce(lo < c.factor * hi, c.require), None
            if c.higher_window is None:
                text = f"{c.metric}({c.lower}) < {c.factor:g} x {c.metric}({c.higher}) [{c.require} of {where}]"
                measured = {c.lower: lo.tolist(), c.higher: hi.tolist()}
            else:
                hw = hi_win.text(duration_of(c.higher) if duration_of else None)
                text = (f"{c.metric}({c.lower}, {win}) < {c.factor:g} x {c.metric}({c.higher}, {hw}) "
                        f"[{c.require} of {_joint_label(c.joints)}]")
                measured = {f"{c.lower} {win}": lo.tolist(), f"{c.higher} {hw}": hi.tolist()}
        else:
            a = _select(metric_of(c.runs[0], c.metric, c.window), c.joints, c.runs[0])
            b = _select(metric_of(c.runs[1], c.metric, c.window), c.joints, c.runs[1])
            if agg:
                red = np.max if c.require == "max" else np.mean
                dev = float(abs(red(a) / red(b) - 1.0))
                passed, value = dev <= c.rel_tol, dev
            else:
                dev_j = np.abs(a / b - 1.0)
                passed, value = _reduce(dev_j <= c.rel_tol, c.require), float(np.max(dev_j))
            text = (f"|{c.metric}({c.runs[0]}) / {c.metric}({c.runs[1]}) - 1| <= {c.rel_tol:g} "
                    f"[{c.require} of {where}]")
            measured = {c.runs[0]: a.tolist(), c.runs[1]: b.tolist()}
        results.append(CriterionResult(text, measured, value, passed))
    return ClaimResult(claim, results)


def dump_claims_json(results: list[ClaimResult]) -> list[dict[str, Any]]:
    return [
        {
            "id": r.claim.id,
            "article": r.claim.article,
            "statement": r.claim.statement,
            "figure": r.claim.figure,
            "verdict": r.verdict,
            "expected": r.claim.expected,
            "as_expected": r.as_expected,
            "note": r.claim.note,
            "criteria": [
                {"criterion": c.text, "measured": c.measured, "value": c.value, "passed": c.passed}
                for c in r.results
            ],
        }
        for r in results
    ]


def yaml_text(results: list[ClaimResult]) -> str:
    return yaml.safe_dump(dump_claims_json(results), sort_keys=False)
