#!/usr/bin/env python3
"""Mutation testing of tvblf's core with cosmic-ray: does the suite fail when the code is deliberately broken?

Not part of CI (hours of CPU for the whole core). How to run it, what it measures and its last score:
docs/testing.md. From the repository root, with the test dependencies and ``cosmic-ray`` installed
(``pip install '.[mutation]'``)::

    python benchmarks/mutation.py --list                 # the targets: module, scope, tests, JIT or not
    python benchmarks/mutation.py metrics logio_read     # run some targets (default: all)
    python benchmarks/mutation.py --dry-run              # count the mutants only
    python benchmarks/mutation.py --report               # the last results again, from the work folder

How it works, per target: the repository's files (tracked and untracked, not ignored) are copied once into
``--work`` (default ``outputs/mutation``); cosmic-ray's ``init`` lists every mutant of the target module in a
session database; mutants outside the target's scope (its named functions and classes) and mutants of the operators
in :data:`EXCLUDED_OPERATORS` are marked skipped; the target's tests run once unmutated (they must pass, and their
time sets the per-mutant timeout); then ``cosmic-ray exec`` applies one mutant at a time to the copy, runs the
target's few test files (``pytest -x``, one process) and restores the file. The developer's tree is never touched.

Why cosmic-ray and not mutmut: cosmic-ray rewrites the module file on disk, so a numba-compiled function is compiled
from the mutant and a test that starts ``python -m tvblf_cli`` in a subprocess runs the mutant too. mutmut 3 puts
every mutant into the file at once behind a Python trampoline that picks one at run time from an environment
variable; inside an ``@njit`` function that trampoline cannot compile.

Compiled modules (``jit=False`` targets: the law, the reference, the envelope) are tested with
``NUMBA_DISABLE_JIT=1``: their functions then run as plain Python on numpy, no compile per mutant. Their tests are
the ones that call those functions directly; tests of the closed loop cannot run without JIT (it calls MuJoCo
through numba intrinsics), and with JIT they would not see the mutant anyway: numba's cache of the loop, which
inlines these functions, is keyed on loop.py's own source only. The loop's logging (``jit=True``) is mutated with
JIT on: each such mutant costs one compile of the loop (~10-20 s).
"""

from __future__ import annotations

import argparse
import ast
import json
import os
import re
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Target:
    name: str
    module: str
    """Path of the module, relative to the repository root."""
    tests: tuple[str, ...]
    """The few test files (or node ids) that cover it: the per-mutant command runs only these."""
    scope: tuple[str, ...] = ()
    """Top-level functions/classes (or Class.method) to mutate; empty: the whole module."""
    jit: bool = False
    """False: run with NUMBA_DISABLE_JIT=1 (no compile per mutant). True: the closed loop must run compiled."""
    k: str = ""
    """Optional pytest -k expression, to keep the per-mutant run to seconds."""
    note: str = ""
    sample: int = 1
    """Run every sample-th mutant (in source order), the rest marked skipped: a systematic sample, for a score
    estimate at 1/sample of the cost. ``--full`` runs all."""


LEAN_LOGS_K = "not compare_exits and not plot_exits and not real_process"
"""The damaged-log cases through the commands repeat read_log's own cases at ten times the cost per mutant."""

TARGETS: tuple[Target, ...] = (
    Target("reference", "tvblf_cli/tasks/reference.py",
           ("tests/sim/test_reference.py",
            "tests/test_properties.py::test_reference_derivatives_match_finite_differences"),
           scope=("pack", "evaluate", "_sample_into", "sample")),
    Target("envelope", "tvblf_cli/tasks/envelope.py",
           ("tests/sim/test_envelope.py", "tests/test_properties.py::test_envelope_rates_match_finite_differences",
            "tests/test_properties.py::test_funnel_with_positive_bands_contains_the_reference",
            "tests/test_properties.py::test_affine_with_positive_bands_contains_the_reference"),
           scope=("pack", "evaluate", "sample", "_sample_into"), sample=3),
    Target("law_tvblf_nn", "tvblf_cli/laws/builtin/tvblf_nn.py",
           ("tests/laws/test_tvblf_nn_per_joint.py", "tests/laws/test_tvblf_nn.py",
            "tests/test_properties.py::test_barrier_is_finite_odd_and_monotone_inside",
            "tests/test_properties.py::test_barrier_stays_finite_at_and_beyond_the_edge"),
           scope=("prepare", "init", "barrier_term", "compute", "control"),
           k="not along_a_run and not closed_loop", sample=3),
    Target("law_rbf", "tvblf_cli/laws/rbf.py",
           ("tests/laws/test_tvblf_nn_per_joint.py", "tests/laws/test_rbf_centres.py", "tests/laws/test_tvblf_nn.py",
            "tests/laws/test_nn.py", "tests/laws/test_rbf_layouts.py"),
           scope=("RbfSpec._shape", "pack_network", "_input_value", "network_step", "network_output"),
           k="not along_a_run and not closed_loop and not logged_largest_activation", sample=2,
           note="the network shared by the article's law and nn (before issue 13: inside laws/tvblf_nn.py)"),
    Target("law_nn", "tvblf_cli/laws/builtin/nn.py", ("tests/laws/test_nn.py",),
           scope=("prepare", "init", "compute", "control"), sample=3),
    Target("loop_logging", "tvblf_cli/sim/loop.py",
           ("tests/sim/test_log_columns.py", "tests/sim/test_reference_impl.py",
            "tests/sim/test_simulate.py::test_writer_chunk_boundaries_do_not_change_the_log",
            "tests/sim/test_simulate.py::test_a_divergence_ends_at_the_step_that_failed",
            "tests/laws/test_plugin_files.py::test_a_law_failing_after_an_event_keeps_exactly_the_rows_before_it",
            "tests/sim/test_drag_body.py::test_tau_ext_is_the_rope_force_through_the_flange_jacobian",
            "tests/sim/test_drag_body.py::test_the_object_rests_before_the_window_travels_during_it_and_rests_after"),
           scope=("LOG_BLOCKS", "MEAS_BLOCKS", "_put", "run_chunk"), jit=True,
           note="only the lines of run_chunk that write the log are in scope (LOOP_LOGGING_LINES)", sample=4),
    Target("log_columns", "tvblf_cli/sim/driver.py",
           ("tests/sim/test_log_columns.py",
            "tests/sim/test_drag_body.py::test_the_object_rests_before_the_window_travels_during_it_and_rests_after"),
           scope=("log_columns",), jit=True),
    Target("metrics", "tvblf_cli/analysis/metrics.py",
           ("tests/analysis/test_metrics.py", "tests/analysis/test_metrics_closed_form.py",
            "tests/figures/test_learning.py::test_learning_curve_per_window_matches_the_closed_form"),
           k="not run_prints",
           sample=3, note="the printed summary's test runs a simulation: it is run_summary_print's"),
    Target("compare", "tvblf_cli/analysis/compare.py",
           ("tests/analysis/test_compare_notes.py", "tests/analysis/test_metrics_closed_form.py",
            "tests/analysis/test_compare.py"),
           k="not run_prints and (closed_form or notes or ratio_rules)", sample=4,
           note="tests/analysis/test_compare.py's other tests simulate three runs per call: left to the full suite"),
    Target("claims", "tvblf_cli/analysis/claims.py",
           ("tests/analysis/test_claims_known_answers.py", "tests/analysis/test_claims.py",
            "tests/analysis/test_claims_schema.py"), sample=2),
    Target("logs_writer", "tvblf_cli/logs/writer.py",
           ("tests/logs/test_logio.py", "tests/sim/test_log_columns.py", "tests/logs/test_corrupt_logs.py",
            "tests/logs/test_storage.py"),
           k=LEAN_LOGS_K, jit=True, sample=3),
    Target("logs_background", "tvblf_cli/logs/background.py",
           ("tests/logs/test_background.py", "tests/logs/test_logio.py"),
           k="background or writer_thread or write_error or byte_for_byte",
           note="the writer's thread: its tests, and the writer's tests that hand chunks to it"),
    Target("logs_reader", "tvblf_cli/logs/reader.py",
           ("tests/logs/test_corrupt_logs.py", "tests/logs/test_logio.py", "tests/logs/test_storage.py"), k=LEAN_LOGS_K,
           jit=True, sample=2),
    Target("sweep_task", "tvblf_cli/experiments/sweep/task.py", ("tests/experiments/test_sweep_resume.py",),
           jit=True, sample=2, note="run_task: run or reuse (the resume), and a run's metrics"),
    Target("sweep_summary", "tvblf_cli/experiments/sweep/summary.py", ("tests/experiments/test_sweep_resume.py",),
           k="summary or aggregates or infinities", sample=2),
    Target("disturbance_windows", "tvblf_cli/sim/disturbances/windows.py",
           ("tests/sim/test_disturbance_windows.py",), k="not run_prints", sample=2,
           note="the printed drag table's test runs a simulation: it is run_summary_print's"),
    Target("run_summary_print", "tvblf_cli/commands/run.py",
           ("tests/commands/test_run_summary.py",
            "tests/analysis/test_metrics_closed_form.py::test_run_prints_its_summary_numbers",
            "tests/sim/test_disturbance_windows.py::test_run_prints_the_drag_summary_of_its_log"),
           scope=("_print_summary", "_print_disturbance_windows"), jit=True),
)

BINARY_KEPT = {"Add": "Sub", "Sub": "Add", "Mul": "Div", "Div": "Mul", "Pow": "Mul", "FloorDiv": "Div",
               "Mod": "Div", "BitAnd": "BitOr", "BitOr": "BitAnd", "BitXor": "BitOr"}
"""One replacement per arithmetic or bitwise operator, its counterpart (the choice mutmut makes). cosmic-ray also
generates every other replacement (+ by *, /, //, %, **, shifts, bitwise ...): a test that tells + from - almost
always tells + from * too, the shifts and bitwise ones raise TypeError on floats at first execution (they say only
that the line runs), and together they would triple the cost of a run."""
COMPARISON_KEPT = {"Lt": ("LtE", "GtE"), "LtE": ("Lt", "Gt"), "Gt": ("GtE", "LtE"), "GtE": ("Gt", "Lt"),
                   "Eq": ("NotEq",), "NotEq": ("Eq",), "Is": ("IsNot",), "IsNot": ("Is",), "In": ("NotIn",),
                   "NotIn": ("In",)}
"""Per comparison its boundary shift (< to <=) and its negation (< to >=): the sufficient set for relational
operators (Kaminski, Ammann and Offutt 2011). Identity replacements of numbers (``k == 0`` to ``k is 0``) are
equivalent for CPython's small ints and always False for floats or arrays."""
EXCLUDED_OPERATORS = (
    # -x -> ~x on a float: TypeError at first execution (the line runs, nothing more)
    r"ReplaceUnaryOperator_(UAdd|USub)_Invert$",
)
JIT_FREE_EXCLUDED = (
    # under NUMBA_DISABLE_JIT=1, @njit is the identity: removing it is equivalent by construction
    r"RemoveDecorator$",
)

LOOP_LOGGING_LINES = re.compile(r"_put\(|flat\[|offsets\[|spans\[|base_ddq|base_nt|log_meas|meas_block|obj_ds|"
                                r"src|row \+= 1|row - row0|row = row0|LOG_BLOCKS|MEAS_BLOCKS|\"rad|\"N m")
"""In loop.py only lines that write or lay out the log are mutated (the physics and the control of run_chunk are
tested by the closed-loop tests, which cost a compile per mutant; docs/testing.md)."""

@dataclass(frozen=True)
class IssueMutant:
    """A deliberate bug named in issue 19 that survived the suite: one exact text replacement (cosmic-ray's operators
    do not make these: they swap a variable, an index or a dataset, not an operator)."""

    target: str
    """Whose test command judges it."""
    what: str
    old: str
    new: str
    within: str = ""
    """Top-level definition the text must be found in (it may occur elsewhere too)."""


ISSUE_MUTANTS: tuple[IssueMutant, ...] = (
    IssueMutant("law_tvblf_nn", "k1 of joint 1 for every joint", "gain = P[K1, i] + s", "gain = P[K1, 0] + s"),
    IssueMutant("law_tvblf_nn", "lambda of joint 1", "r = P[LAM, i] * e1 + de1", "r = P[LAM, 0] * e1 + de1"),
    IssueMutant("law_tvblf_nn", "k3 of joint 1 (torque)", "- P[K3, i] * sat", "- P[K3, 0] * sat"),
    IssueMutant("law_tvblf_nn", "sat width of joint 1", "sat = r / P[SAT, i]", "sat = r / P[SAT, 0]"),
    IssueMutant("law_tvblf_nn", "beta of joint 1", "beta = P[BETA, i]", "beta = P[BETA, 0]"),
    IssueMutant("law_tvblf_nn", "K2 of joint 1", "- P[K2, i] * e2", "- P[K2, 0] * e2"),
    IssueMutant("law_tvblf_nn", "W_bar of joint 1", "w_bar = P[W_BAR, i]", "w_bar = P[W_BAR, 0]"),
    IssueMutant("metrics", "rms_de1 from the position error", "de1 = velocity_error(log)[mask]",
                "de1 = position_error(log)[mask]", within="all_metrics"),
    IssueMutant("metrics", "peak_tau from the commanded torque", 'out["peak_tau"] = max_abs(tau)',
                'out["peak_tau"] = max_abs(log["control/tau_cmd"][mask])', within="all_metrics"),
    IssueMutant("metrics", "run summary over the whole run", "e1 = position_error(log)[mask]",
                "e1 = position_error(log)", within="run_summary"),
    IssueMutant("logs_reader", "read_log without its equal-length check", "if len(shape) and shape[0] != rows:",
                "if False:", within="_check_shapes"),
    IssueMutant("loop_logging", "a wrong units attribute (state/dq in rad)", '("state/dq", "rad/s"),',
                '("state/dq", "rad"),', within="LOG_BLOCKS"),
    IssueMutant("sweep_task", "resume reuses an interrupted log",
                'FINAL_STATUSES = ("completed", "diverged", "failed")',
                'FINAL_STATUSES = ("completed", "diverged", "failed", "interrupted")'),
    IssueMutant("disturbance_windows", "the drag's recovery time always 0",
                "recovery[j] = tp[outside[-1] + 1] - end", "recovery[j] = 0.0"),
)

EQUIVALENT: dict[str, str] = {
    'sweep_task:begin:core/NumberReplacer:if rows * sum(max(widths[name], 1) for name in METRIC_DATASETS) * 9 > KEEP_BYTES:':
        'moves the bound by 1/8 (bytes per value) or 1/256 (MB): only which runs keep their rows in memory rather than read the log back; the metrics are the same either way (test_a_task_keeps_its_metric_rows_only_when_they_fit)',
    'sweep_task:None:core/NumberReplacer:KEEP_BYTES = 257 * 2**20':
        'moves the bound by 1/8 (bytes per value) or 1/256 (MB): only which runs keep their rows in memory rather than read the log back; the metrics are the same either way (test_a_task_keeps_its_metric_rows_only_when_they_fit)',
    'sweep_task:None:core/NumberReplacer:KEEP_BYTES = 255 * 2**20':
        'moves the bound by 1/8 (bytes per value) or 1/256 (MB): only which runs keep their rows in memory rather than read the log back; the metrics are the same either way (test_a_task_keeps_its_metric_rows_only_when_they_fit)',
    'sweep_task:begin:core/NumberReplacer:if rows * sum(max(widths[name], 0) for name in METRIC_DATASETS) * 8 > KEEP_BYTES:':
        "only `time` has width 0: it is counted as 8 bytes a row instead of 0, out of ~700; that moves the 256 MB bound by ~1 %, and a run's metrics are the same kept or read back (test_a_task_keeps_its_metric_rows_only_when_they_fit)",
    'law_rbf:network_step:core/NumberReplacer:h_max = -1.0':
        'every activation h is >= 0 and a network has at least one node (the schema refuses none): the maximum over the nodes is the same from any start <= 0',
    'metrics:learning_curve:core/NumberReplacer:return (np.array(ends), np.array(err).reshape(-1, n), np.array(fit).reshape(- 2, n))':
        'numpy takes any negative size as the one unknown dimension: reshape(-2, n) is reshape(-1, n)',
    'metrics:all_metrics:core/NumberReplacer:"near_edge_time": np.sum(use >= NEAR_EDGE, axis=0) * dt if use.shape[ 1] else np.full(n, np.nan),':
        'with fewer than two rows the row spacing dt is NaN, so sum * dt is NaN on either branch',
    'logs_reader:_check_shapes:core/NumberReplacer:joints = collections.Counter(columns.values()).most_common( 2)[0][0]':
        'most_common(k)[0] is the most common value for any k >= 1',
    'law_tvblf_nn:init:core/NumberReplacer:return {"S": pack_network(params, n, beta=np.zeros(n), beta_outside=False, p= 0)[3]}':
        'init keeps only the initial weights (item 3), which the barrier order p does not touch',
    'law_tvblf_nn:barrier_term:core/ReplaceComparisonOperator_Lt_LtE:if den <= floor:':
        'differs only at den == floor, where den = floor assigns the value den already has',
    'law_tvblf_nn:compute:core/NumberReplacer:n = q.shape[ -1]':
        'q is one-dimensional: shape[0] is shape[-1]',
    'run_summary_print:_print_summary:core/ReplaceAndWithOr:assert result is not None or summary is not None':
        'the caller prints only once watch.result is set (end), and begin, which sets summary, always runs before end',
    'logs_writer:_shuffle_deflate:core/NumberReplacer:shuffled = np.ascontiguousarray(chunk.reshape(- 2).view(np.uint8).reshape(-1, size).T)':
        'numpy takes any negative size as the one unknown dimension: reshape(-2) is reshape(-1)',
    'compare:_fmt:core/NumberReplacer:return "nan" if math.isnan(v) else ("inf" if v > 1 else "-inf")':
        'v is +-inf in this branch (not finite, not NaN): v > 1 and v > 0 agree',
    'compare:_fmt:core/NumberReplacer:return "nan" if math.isnan(v) else ("inf" if v > -1 else "-inf")':
        'as above',
    'logs_writer:_shuffle_deflate:core/NumberReplacer:shuffled = np.ascontiguousarray(chunk.reshape(-1).view(np.uint8).reshape(- 2, size).T)':
        'numpy 2.4 takes any negative size as the one unknown dimension: reshape(-2, size) is reshape(-1, size)',
    'loop_logging:run_chunk:core/NumberReplacer:return NONFINITE_STATE, k + 0, row - row0':
        "not reached: mj_step warns (BADQPOS/BADQVEL/BADQACC, checked just before) on any non-finite or huge state or "
        "acceleration and resets it, and |qvel + dt qacc| stays under 2e10 otherwise; the check is a safety net",
    'law_nn:prepare:core/ReplaceFalseWithTrue:P, X, I, _ = pack_network(params, n, beta=np.zeros(n), beta_outside=True, p=1)':
        'nn has no barrier: its compute never reads P[BETA_OUT], the only thing beta_outside sets',
    'law_nn:init:core/ReplaceFalseWithTrue:return {"S": pack_network(params, n, beta=np.zeros(n), beta_outside=True, p=1)[3]}':
        'init keeps only the initial weights (item 3), which beta_outside does not touch',
    'law_rbf:network_step:core/ReplaceComparisonOperator_Gt_GtE:if gamma_dt >= 0.0:':
        'differs only at gamma_dt = 0, where the step subtracts 0 x (a finite number): the same weights',
    'law_rbf:network_step:core/ReplaceComparisonOperator_Gt_GtE:if h >= h_max:':
        'replacing the maximum by an equal value leaves the maximum unchanged',
    "law_tvblf_nn:pack_network:core/NumberReplacer:P[_BETA_OUT] = 2.0 if beta_outside else 0.0":
        "a flag: compute reads only P[_BETA_OUT] > 0, true for 1 and 2 alike",
    "law_tvblf_nn:pack_network:core/NumberReplacer:P[_BETA_OUT] = 1.0 if beta_outside else -1.0":
        "a flag: compute reads only P[_BETA_OUT] > 0, false for 0 and -1 alike",
    "law_tvblf_nn:compute:core/ReplaceComparisonOperator_Gt_GtE:k = kb if e1 >= 0.0 else ka":
        "differs only at e1 == 0, where the barrier term e1^(2p-1)/(k^2p - e1^2p) is 0 for either edge",
    "law_tvblf_nn:compute:core/ReplaceComparisonOperator_Gt_GtE:if sat >= 1.0:":
        "differs only at r == sat_width exactly, where sat(r) = 1 either way; only dq_gain's one-sided slope at the "
        "kink of clip() changes, where the derivative does not exist",
    "law_tvblf_nn:compute:core/ReplaceComparisonOperator_Lt_LtE:elif sat <= -1.0:":
        "as above at r == -sat_width",
    "reference:evaluate:core/NumberReplacer:n = q.shape[ -1]": "q is one-dimensional: shape[0] is shape[-1]",
    "reference:_sample_into:core/NumberReplacer:for k in range(times.shape[ -1]):":
        "times is one-dimensional (sample flattens it): shape[0] is shape[-1]",
    "reference:evaluate:core/NumberReplacer:sn = cs = 1.0":
        "overwritten before use: the first joint always computes sin and cos (arg != NaN is always true)",
    "reference:evaluate:core/NumberReplacer:sn = cs = -1.0": "as above",
    "reference:sample:core/NumberReplacer:t = np.ascontiguousarray(times, dtype=np.float64).reshape(- 2)":
        "numpy takes any negative size as the one unknown dimension: reshape(-2) is reshape(-1)",
    "envelope:evaluate:core/NumberReplacer:n = qd.shape[ -1]": "qd is one-dimensional: shape[0] is shape[-1]",
    "envelope:_sample_into:core/NumberReplacer:for k in range(times.shape[ -1]):":
        "times is one-dimensional (sample flattens it): shape[0] is shape[-1]",
    "envelope:sample:core/NumberReplacer:t = np.ascontiguousarray(times, dtype=np.float64).reshape(- 2)":
        "numpy takes any negative size as the one unknown dimension: reshape(-2) is reshape(-1)",
    "metrics:window:core/ReplaceComparisonOperator_GtE_Gt:mask = t > after - 1e-12":
        "differs only for a sample at exactly after - 1e-12 s; sample times are multiples of the step, and the "
        "1e-12 exists so that a sample at `after` itself is in",
    "metrics:window:core/ReplaceComparisonOperator_LtE_Lt:mask &= t < until + 1e-12": "as above at until",
    "metrics:detrend:core/ReplaceBinaryOperator_Sub_Add:slope = (s @ (x + mean)) / max(float(s @ s), 1e-300)":
        "s is centred (sum of s = 0), so s @ (x + mean) = s @ (x - mean) = s @ x: the same slope",
    "sweep_task:compute_metrics:core/NumberReplacer:arr = np.asarray(value, dtype=np.float64).reshape(- 2)":
        "numpy takes any negative size as the one unknown dimension: reshape(-2) is reshape(-1)",
    'compare:compare:core/NumberReplacer:n = logs[ -1]["state/q"].shape[1]':
        "every log has the same joint count (refused otherwise just above)",
    'compare:_fmt_ratio:core/ReplaceComparisonOperator_Gt_GtE:return "-" if math.isnan(v) else ("x inf" if v >= 0 else "x -inf")':
        "v is +-inf in this branch: v >= 0 and v > 0 agree",
    "logs_reader:_warn_status:core/NumberReplacer:key = (str(log.path), 1)":
        "a placeholder for a file that cannot be stat()ed; any constant keys it the same way",
    "logs_reader:_check_shapes:core/NumberReplacer:joints = collections.Counter(columns.values()).most_common(1)[ -1][0]":
        "most_common(1) has one entry: [0] is [-1]",
    "logs_writer:__init__:core/NumberReplacer:def __init__(self, final_path: Path, columns: list[tuple[str, int, str]], chunk_rows: int = 4097) -> None:":
        "the HDF5 chunk size changes the file's layout and speed, not a value read back",
    "logs_background:None:core/NumberReplacer:_SYNC_FILE_RANGE_WRITE = 3  # <linux/fs.h>: start writeback of the range's dirty pages, do not wait for it":
        "3 is WAIT_BEFORE | WRITE: the write-out is still started, after waiting for pages already in flight (time on "
        "the writer's thread, nothing a test can see but a clock)",
    "logs_background:start:core/NumberReplacer:return fn(fd, 1, 0, _SYNC_FILE_RANGE_WRITE) == 0":
        "the kernel rounds the range to whole pages: from byte 1 is from byte 0",
    "logs_writer:__init__:core/NumberReplacer:self._buf = self._buffers[ 1]":
        "the two buffer sets are alike and take turns: which one is filled first does not matter",
    "logs_writer:__init__:core/ReplaceBinaryOperator_BitOr_BitAnd:self.single: list[np.ndarray & None] = []":
        "an annotation of a local, never evaluated (from __future__ import annotations)",
    "logs_writer:_write_chunk:core/ReplaceComparisonOperator_Lt_LtE:if valid <= len(chunk):":
        "at valid == len(chunk) the zero-fill of chunk[valid:] is empty: the same chunk is written",
    "law_nn:pack:core/NumberReplacer:P, X, I, S0 = pack_network(cfg, n, beta=np.zeros(n), beta_outside=False, p= 2)":
        "nn's compute never reads the barrier order I[0] (it has no barrier)",
    "law_nn:compute:core/NumberReplacer:n = q.shape[ -1]": "q is one-dimensional: shape[0] is shape[-1]",
    'sweep_summary:_json_float:core/NumberReplacer:return None if math.isnan(x) else ("inf" if x > 1 else "-inf")':
        "x is +-inf in this branch: x > 1 and x > 0 agree",
    'sweep_summary:_json_float:core/ReplaceComparisonOperator_Gt_GtE:return None if math.isnan(x) else ("inf" if x >= 0 else "-inf")':
        "x is +-inf in this branch: x >= 0 and x > 0 agree",
    'sweep_summary:write_summary:core/NumberReplacer:widths[name] = max((len(r["metrics"][name]) for r in rows if name in r["metrics"]), default= 2)':
        "never empty: the names come from the rows' metrics, so some row has each",
    'sweep_summary:write_summary:core/ReplaceComparisonOperator_Lt_LtE:metric_cols += [(f"{name}.{joints[j] if j <= len(joints) else j}", name, j) for j in range(widths[name])]':
        "joints has max_width names and j < widths[name] <= max_width: both conditions are always true",
    'sweep_summary:write_summary:core/NumberReplacer:"fixed": [a.override( -1) for a in sweep.spec.axes if a.kind == "fixed"],':
        "a fixed axis has exactly one value: index 0 is index -1",
    'sweep_summary:write_summary:core/NumberReplacer:_atomic_write(json_path, json.dumps(doc, indent= 0, allow_nan=False) + "\\n")':
        "layout of the file only: the same JSON document is read back",
    "metrics:saturation_fraction:core/ReplaceComparisonOperator_GtE_Gt:at = np.abs(tau) > lim * (1.0 - 1e-12)":
        "differs only at |tau| = lim (1 - 1e-12) exactly; a clipped torque is at lim, above that",
}
"""Surviving mutants argued equivalent (docs/testing.md), keyed by ``module:definition:operator:mutated line``."""


# ----------------------------------------------------------------------------------------------------------------


def _scope_lines(path: Path, scope: tuple[str, ...]) -> list[tuple[int, int]]:
    """Line ranges (inclusive) of the named top-level definitions (``Class.method`` for a method, a NAME for an
    assignment at module level)."""
    tree = ast.parse(path.read_text())
    found: dict[str, tuple[int, int]] = {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            start = min([node.lineno, *(d.lineno for d in node.decorator_list)])
            found[node.name] = (start, node.end_lineno or node.lineno)
            if isinstance(node, ast.ClassDef):
                for sub in node.body:
                    if isinstance(sub, (ast.FunctionDef, ast.AsyncFunctionDef)):
                        s = min([sub.lineno, *(d.lineno for d in sub.decorator_list)])
                        found[f"{node.name}.{sub.name}"] = (s, sub.end_lineno or sub.lineno)
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            for t in targets:
                if isinstance(t, ast.Name):
                    found[t.id] = (node.lineno, node.end_lineno or node.lineno)
    missing = [s for s in scope if s not in found]
    if missing:
        raise SystemExit(f"mutation.py: {path}: no top-level definition named {', '.join(missing)}")
    return [found[s] for s in scope]


def _copy_tree(work: Path) -> Path:
    """The repository's files (tracked and untracked, not ignored) in WORK/src, with their modification times."""
    src = work / "src"
    if src.exists():
        shutil.rmtree(src)
    out = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=ROOT, capture_output=True,
                         check=True)
    for rel in out.stdout.decode().split("\0"):
        if not rel:
            continue
        s = ROOT / rel
        if not s.is_file():
            continue  # deleted but still listed
        d = src / rel
        d.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(s, d)
    return src


def _env(src: Path, target: Target) -> dict[str, str]:
    env = dict(os.environ)
    env.update(PYTHONPATH=str(src), MUJOCO_GL=env.get("MUJOCO_GL", "egl"), HYPOTHESIS_PROFILE="ci",
               PYTHONDONTWRITEBYTECODE="1")
    if target.jit:
        env.pop("NUMBA_DISABLE_JIT", None)
    else:
        env["NUMBA_DISABLE_JIT"] = "1"
    return env


def _test_command(target: Target) -> list[str]:
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "--no-header", *target.tests]
    if target.k:
        cmd += ["-k", target.k]
    return cmd


def _cosmic_ray() -> str:
    """The cosmic-ray command of this interpreter's environment."""
    beside = Path(sys.executable).parent / "cosmic-ray"
    found = str(beside) if beside.exists() else shutil.which("cosmic-ray")
    if not found:
        raise SystemExit("mutation.py: cosmic-ray is not installed (pip install '.[mutation]')")
    return found


def _config(target: Target, src: Path, timeout: float) -> str:
    import shlex

    return "\n".join([
        "[cosmic-ray]",
        f"module-path = {json.dumps(str(src / target.module))}",
        f"timeout = {timeout:.0f}",
        "excluded-modules = []",
        f"test-command = {json.dumps(shlex.join(_test_command(target)))}",
        "",
        "[cosmic-ray.distributor]",
        'name = "local"',
        "",
    ])


NUMBA_DECORATOR = re.compile(r"^\s*@(njit|jit|numba\.njit|numba\.jit)\b")


def _equivalent_by_construction(path: Path) -> tuple[set[int], list[tuple[int, int, int, int]]]:
    """Where a mutant cannot change behaviour, whatever the tests: the lines of numba decorators (``cache=True`` to
    ``False`` changes compile time only; under NUMBA_DISABLE_JIT the decorator is the identity), and function
    signature annotations of a module with ``from __future__ import annotations`` (never evaluated)."""
    text = path.read_text()
    tree = ast.parse(text)
    decorator_lines = {i + 1 for i, ln in enumerate(text.splitlines()) if NUMBA_DECORATOR.match(ln)}
    spans: list[tuple[int, int, int, int]] = []
    postponed = any(isinstance(n, ast.ImportFrom) and n.module == "__future__"
                    and any(a.name == "annotations" for a in n.names) for n in tree.body)
    if postponed:
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                a = node.args
                anns = [x.annotation for x in (*a.posonlyargs, *a.args, *a.kwonlyargs, a.vararg, a.kwarg)
                        if x is not None and x.annotation is not None]
                if node.returns is not None:
                    anns.append(node.returns)
                spans += [(n.lineno, n.col_offset, n.end_lineno or n.lineno, n.end_col_offset or 0) for n in anns]
    return decorator_lines, spans


def _skip_out_of_scope(db: Path, target: Target, src: Path, sample: int = 1) -> tuple[int, int]:
    """Mark skipped the mutants outside the target's scope and those of excluded operators. Returns (kept, skipped)."""
    from cosmic_ray.work_db import WorkDB, use_db
    from cosmic_ray.work_item import WorkerOutcome, WorkResult

    path = src / target.module
    ranges = _scope_lines(path, target.scope) if target.scope else [(1, 10 ** 9)]
    lines = path.read_text().splitlines()
    excluded = EXCLUDED_OPERATORS + (() if target.jit else JIT_FREE_EXCLUDED)
    rx = re.compile("|".join(f"(?:{e})" for e in excluded))
    decorator_lines, annotation_spans = _equivalent_by_construction(path)
    skip, keep = [], 0
    kept: list[tuple] = []
    with use_db(str(db), WorkDB.Mode.open) as wdb:
        for item in wdb.pending_work_items:
            m = item.mutations[0]
            line = m.start_pos[0]
            inside = any(a <= line <= b for a, b in ranges)
            pos = tuple(m.start_pos)
            if line in decorator_lines or any((l0, c0) <= pos < (l1, c1) for l0, c0, l1, c1 in annotation_spans):
                inside = False
            if inside and target.name == "loop_logging":
                inside = bool(LOOP_LOGGING_LINES.search(lines[line - 1]))
            if not inside or rx.search(m.operator_name) or not _kept_replacement(m.operator_name):
                skip.append(item.job_id)
            else:
                kept.append((tuple(m.start_pos), m.operator_name, m.occurrence, item.job_id))
        kept.sort()
        for i, (*_, job_id) in enumerate(kept):
            if i % sample:
                skip.append(job_id)
            else:
                keep += 1
        if skip:
            wdb.set_multiple_results(skip, WorkResult(output="out of scope or excluded operator",
                                                      worker_outcome=WorkerOutcome.SKIPPED))
    return keep, len(skip)


def _kept_replacement(operator: str) -> bool:
    operator = operator.split("/")[-1]  # "core/ReplaceBinaryOperator_Add_Sub"
    parts = operator.split("_")
    if operator.startswith("ReplaceBinaryOperator_"):
        return BINARY_KEPT.get(parts[1]) == parts[2]
    if operator.startswith("ReplaceComparisonOperator_"):
        return parts[2] in COMPARISON_KEPT.get(parts[1], ())
    return True


def _mutated_line(diff: str) -> str:
    plus = [ln[1:].strip() for ln in (diff or "").splitlines() if ln.startswith("+") and not ln.startswith("+++")]
    return plus[0] if plus else ""


def _original_line(diff: str) -> str:
    minus = [ln[1:].strip() for ln in (diff or "").splitlines() if ln.startswith("-") and not ln.startswith("---")]
    return minus[0] if minus else ""


def _key(target: Target, item, res) -> str:
    m = item.mutations[0]
    return f"{target.name}:{m.definition_name}:{m.operator_name}:{_mutated_line(res.diff)}"


def results(db: Path, target: Target) -> dict:
    """Counts and survivors of a finished (or partly finished) session."""
    from cosmic_ray.work_db import WorkDB, use_db
    from cosmic_ray.work_item import TestOutcome, WorkerOutcome

    counts = {"killed": 0, "survived": 0, "incompetent": 0, "skipped": 0, "no_test": 0, "pending": 0,
              "equivalent": 0}
    survivors = []
    with use_db(str(db), WorkDB.Mode.open) as wdb:
        counts["pending"] = sum(1 for _ in wdb.pending_work_items)
        for item, res in wdb.completed_work_items:
            m = item.mutations[0]
            if res.worker_outcome == WorkerOutcome.SKIPPED:
                counts["skipped"] += 1
            elif res.worker_outcome == WorkerOutcome.NO_TEST:
                counts["no_test"] += 1
            elif res.test_outcome == TestOutcome.KILLED:
                counts["killed"] += 1
            elif res.test_outcome == TestOutcome.SURVIVED:
                key = f"{target.name}:{m.definition_name}:{m.operator_name}:{_mutated_line(res.diff)}"
                if key in EQUIVALENT:
                    counts["equivalent"] += 1
                else:
                    counts["survived"] += 1
                survivors.append({"line": m.start_pos[0], "definition": m.definition_name,
                                  "operator": m.operator_name, "occurrence": m.occurrence,
                                  "from": _original_line(res.diff), "to": _mutated_line(res.diff), "key": key,
                                  "equivalent": EQUIVALENT.get(key, "")})
            else:
                counts["incompetent"] += 1
    judged = counts["killed"] + counts["survived"]
    counts["score"] = round(100.0 * counts["killed"] / judged, 1) if judged else None
    survivors.sort(key=lambda s: (s["line"], s["operator"]))
    return {"target": target.name, "module": target.module, "counts": counts, "survivors": survivors}


def run_target(target: Target, work: Path, src: Path, dry_run: bool, resume: bool, sample: int | None = None) -> dict:
    tdir = work / target.name
    tdir.mkdir(parents=True, exist_ok=True)
    db = tdir / "session.sqlite"
    env = _env(src, target)
    if not (resume and db.exists()):
        baseline = 0.0
        if not dry_run:
            started = time.perf_counter()
            base = subprocess.run(_test_command(target), cwd=src, env=env, capture_output=True, text=True)
            baseline = time.perf_counter() - started
            if base.returncode != 0:
                tail = "\n".join((base.stdout + base.stderr).splitlines()[-15:])
                raise SystemExit(f"mutation.py: {target.name}: the tests fail without any mutant:\n{tail}")
        # a mutant may slow the tests (a loop that no longer stops early) or, with JIT, recompile the loop
        timeout = 3 * baseline + (60 if target.jit else 15)
        cfg = tdir / "config.toml"
        cfg.write_text(_config(target, src, timeout))
        db.unlink(missing_ok=True)
        subprocess.run([_cosmic_ray(), "init", str(cfg), str(db)], cwd=src, env=env, check=True)
        every = sample or target.sample
        keep, skipped = _skip_out_of_scope(db, target, src, every)
        (tdir / "baseline.json").write_text(json.dumps({"baseline_s": baseline, "timeout_s": timeout,
                                                        "mutants": keep, "skipped": skipped, "sample": every}))
        print(f"{target.name}: {keep} mutants (every {every}. of the kept ones; {skipped} skipped: out of scope, "
              f"excluded or not sampled), baseline {baseline:.1f} s, timeout {timeout:.0f} s", flush=True)
    if not dry_run:
        cfg = tdir / "config.toml"
        subprocess.run([_cosmic_ray(), "exec", str(cfg), str(db)], cwd=src, env=env, check=True)
    out = results(db, target)
    (tdir / "results.json").write_text(json.dumps(out, indent=1))
    return out


def run_issue_mutants(work: Path, src: Path, names: list[str]) -> list[dict]:
    """Apply each of :data:`ISSUE_MUTANTS` (of the chosen targets) alone, run its target's tests, restore the file
    with its modification time (so that numba's caches of the copy stay valid)."""
    by_name = {t.name: t for t in TARGETS}
    out = []
    for m in ISSUE_MUTANTS:
        if names and m.target not in names:
            continue
        target = by_name[m.target]
        path = src / target.module
        text = path.read_text()
        a, b = (_scope_lines(path, (m.within,))[0] if m.within else (1, 10 ** 9))
        lines = text.splitlines(keepends=True)
        hits = [i for i, ln in enumerate(lines) if a <= i + 1 <= b and m.old in ln]
        if len(hits) != 1:
            out.append({"target": m.target, "what": m.what, "outcome": f"not applied ({len(hits)} matches)"})
            continue
        stat = path.stat()
        lines[hits[0]] = lines[hits[0]].replace(m.old, m.new, 1)
        try:
            path.write_text("".join(lines))
            started = time.perf_counter()
            res = subprocess.run(_test_command(target), cwd=src, env=_env(src, target), capture_output=True,
                                 text=True, timeout=600)
            outcome = "killed" if res.returncode != 0 else "SURVIVED"
            failed = [ln.split(" ")[1] for ln in res.stdout.splitlines() if ln.startswith("FAILED ")]
        finally:
            path.write_text(text)
            os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))
        out.append({"target": m.target, "what": m.what, "outcome": outcome, "by": failed[:1],
                    "seconds": round(time.perf_counter() - started, 1)})
        print(f"issue mutant [{m.target}] {m.what}: {outcome} {' '.join(failed[:1])}", flush=True)
    (work / "issue_mutants.json").write_text(json.dumps(out, indent=1))
    return out


def retest_survivors(target: Target, work: Path, src: Path) -> dict:
    """Run the surviving mutants of a finished session again, against the repository's current tests (copied into
    the work folder). The module must be unchanged since the session began: its mutants are positions in it."""
    from cosmic_ray.work_db import WorkDB, use_db
    from cosmic_ray.work_item import TestOutcome

    if (src / target.module).read_bytes() != (ROOT / target.module).read_bytes():
        raise SystemExit(f"mutation.py: {target.module} changed since the session began; run the target afresh")
    tdir = work / target.name
    db = tdir / "session.sqlite"
    with use_db(str(db), WorkDB.Mode.open) as wdb:
        survived = [item.job_id for item, res in wdb.completed_work_items
                    if res.test_outcome == TestOutcome.SURVIVED and _key(target, item, res) not in EQUIVALENT]
        if survived:
            from sqlalchemy import delete

            from cosmic_ray.work_db import WorkResultStorage

            with wdb._session_maker.begin() as session:  # cosmic-ray has no API to forget a result
                session.execute(delete(WorkResultStorage).where(WorkResultStorage.job_id.in_(survived)))
    if survived:
        # the target's current test selection (tests added to it since the session began), the session's timeout
        cfg = tdir / "config.toml"
        timeout = float(re.search(r"^timeout = (\S+)$", cfg.read_text(), re.M).group(1))  # type: ignore[union-attr]
        cfg.write_text(_config(target, src, timeout))
        subprocess.run([_cosmic_ray(), "exec", str(cfg), str(db)], cwd=src, env=_env(src, target), check=True)
    out = results(db, target)
    (tdir / "results.json").write_text(json.dumps(out, indent=1))
    return out


def _refresh_tests(src: Path) -> None:
    """The repository's current tests/ (and conftest) into the work copy."""
    shutil.rmtree(src / "tests")
    shutil.copytree(ROOT / "tests", src / "tests", ignore=shutil.ignore_patterns("__pycache__"))


def markdown(all_results: list[dict]) -> str:
    """The results as the tables of docs/testing.md: per target, then every surviving mutant."""
    by_name = {t.name: t for t in TARGETS}
    lines = ["| target | module | mutants run | killed | survived | equivalent | score |", "|---|---|---|---|---|---|---|"]
    for r in all_results:
        c = r["counts"]
        t = by_name[r["target"]]
        run = c["killed"] + c["survived"] + c["equivalent"] + c["incompetent"]
        sample = f" (1 in {t.sample})" if t.sample > 1 else ""
        score = "-" if c["score"] is None else f"{c['score']:.1f} %"
        lines.append(f"| {r['target']} | `{r['module']}` | {run}{sample} | {c['killed']} | {c['survived']} | "
                     f"{c['equivalent']} | {score} |")
    for r in all_results:
        if not r["survivors"]:
            continue
        lines += ["", f"**{r['target']}** (`{r['module']}`):", ""]
        for sv in r["survivors"]:
            why = f"equivalent: {sv['equivalent']}" if sv["equivalent"] else "SURVIVES"
            lines.append(f"- line {sv['line']} `{sv['from']}` → `{sv['to']}`: {why}")
    return "\n".join(lines) + "\n"


def print_report(all_results: list[dict]) -> None:
    print(f"\n{'target':24} {'killed':>7} {'survived':>8} {'equiv.':>6} {'incomp.':>7} {'pending':>7} {'score %':>8}")
    for r in all_results:
        c = r["counts"]
        score = "-" if c["score"] is None else f"{c['score']:.1f}"
        print(f"{r['target']:24} {c['killed']:7d} {c['survived']:8d} {c['equivalent']:6d} {c['incompetent']:7d} "
              f"{c['pending']:7d} {score:>8}")
    for r in all_results:
        live = [s for s in r["survivors"] if not s["equivalent"]]
        if live:
            print(f"\n{r['target']} ({r['module']}): {len(live)} surviving")
            for s in live:
                print(f"  line {s['line']} [{s['definition']}] {s['operator']}: {s['from']}  ->  {s['to']}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("targets", nargs="*", help="target names (default: all; see --list)")
    ap.add_argument("--work", type=Path, default=ROOT / "outputs" / "mutation", help="work folder")
    ap.add_argument("--list", action="store_true", help="list the targets and exit")
    ap.add_argument("--dry-run", action="store_true", help="count the mutants, run none")
    ap.add_argument("--resume", action="store_true", help="continue the sessions in --work (same sources)")
    ap.add_argument("--report", action="store_true", help="print the results stored in --work, run nothing")
    ap.add_argument("--existing-tests-only", action="store_true",
                    help="drop a target's test files that do not exist (to measure an older suite)")
    ap.add_argument("--sample", type=int, help="run every N-th mutant of every target (default: each target's own)")
    ap.add_argument("--full", action="store_true", help="run every mutant (same as --sample 1)")
    ap.add_argument("--retest", action="store_true",
                    help="run the surviving mutants in --work again against the current tests")
    ap.add_argument("--issue-mutants", action="store_true",
                    help="run only the deliberate bugs named in issue 19 (ISSUE_MUTANTS) of the chosen targets")
    ap.add_argument("--markdown", type=Path, help="also write the results as Markdown tables to this file")
    ap.add_argument("--json", type=Path, help="also write the results to this file")
    args = ap.parse_args(argv)
    by_name = {t.name: t for t in TARGETS}
    if args.list:
        for t in TARGETS:
            print(f"{t.name}: {t.module} [{', '.join(t.scope) or 'whole module'}] "
                  f"{'JIT' if t.jit else 'NUMBA_DISABLE_JIT=1'}; tests: {' '.join(t.tests)}"
                  + (f" -k {t.k!r}" if t.k else ""))
        return 0
    unknown = [n for n in args.targets if n not in by_name]
    if unknown:
        ap.error(f"unknown target {unknown[0]!r}; choose from {', '.join(by_name)}")
    chosen = [by_name[n] for n in args.targets] if args.targets else list(TARGETS)
    if args.existing_tests_only:  # a measurement of the suite as it was, before new test files
        from dataclasses import replace

        def exists(node: str) -> bool:
            return (ROOT / node.split("::")[0]).exists()

        chosen = [replace(t, tests=tuple(x for x in t.tests if exists(x))) for t in chosen]
        chosen = [t for t in chosen if t.tests]
    work = args.work.resolve()
    all_results = []
    if args.report:
        for t in chosen:
            db = work / t.name / "session.sqlite"
            if db.exists():
                all_results.append(results(db, t))
    elif args.retest:
        src = work / "src"
        _refresh_tests(src)
        for t in chosen:
            if (work / t.name / "session.sqlite").exists():
                all_results.append(retest_survivors(t, work, src))
    elif args.issue_mutants:
        work.mkdir(parents=True, exist_ok=True)
        src = work / "src" if args.resume and (work / "src").exists() else _copy_tree(work)
        run_issue_mutants(work, src, args.targets)
        return 0
    else:
        work.mkdir(parents=True, exist_ok=True)
        src = work / "src" if args.resume and (work / "src").exists() else _copy_tree(work)
        for t in chosen:
            all_results.append(run_target(t, work, src, args.dry_run, args.resume, 1 if args.full else args.sample))
    print_report(all_results)
    if args.json:
        args.json.write_text(json.dumps(all_results, indent=1))
    if args.markdown:
        args.markdown.write_text(markdown(all_results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
