"""Bad input, case by case: each gives exit 2 and one line naming the file, the place in it and what is allowed.

Every case runs the real command-line entry point (``tvblf_cli.cli.main``, in-process to keep the table fast; the
subprocess path is covered in tests/test_cli.py and at the end of this file) as ``tvblf validate FILE [overrides]``,
which loads, merges, overrides and validates the scenario and checks the envelope against the initial state.
"""

from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
import yaml

from tvblf_cli.errors import ScenarioError
from tvblf_cli.scenario import MAX_FILE_BYTES, MAX_YAML_NODES, load_scenario
from tests.conftest import PAPER, ROOT

ARTICLE = ROOT / "configs" / "article.yaml"


def scen(extra: dict | None = None, name: str = "case", extends: bool = True) -> str:
    """A valid one-second scenario extending the article preset, with ``extra`` merged in on top."""
    body: dict = {"extends": str(ARTICLE)} if extends else {"controller": {"kind": "tvblf_nn"}}
    body.update({"name": name, "duration": 1.0})
    for key, value in (extra or {}).items():
        if isinstance(value, dict) and isinstance(body.get(key), dict):
            body[key] = {**body[key], **value}
        else:
            body[key] = value
    return yaml.safe_dump(body, sort_keys=False)


def _funnel(band: float) -> dict:
    edge = {"initial": band, "final": band, "rate": 0.0}
    return {"kind": "funnel", "below": edge, "above": edge}


def _laughs(levels: int = 9) -> str:
    lines = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, levels + 1):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]")
    return "\n".join(lines) + "\n" + scen(extends=False)


def _disturbance_typo() -> tuple[dict, str]:
    """A misspelt field in the first disturbance kind (a union inside a list), or the placeholder's refusal."""
    from typing import get_args

    from tvblf_cli.scenario import Scenario
    from tvblf_cli.scenario.wording import _is_model, _kind_of, _leaves

    (listed,) = _leaves(Scenario.model_fields["disturbances"].annotation)
    kinds = [m for m in _leaves(get_args(listed)[0]) if _is_model(m)]
    if not kinds:
        return {"disturbances": [{"kind": "anything"}]}, "disturbances.0: "
    model = kinds[0]
    fld = next(n for n in model.model_fields if n != "kind")
    return ({"disturbances": [{"kind": _kind_of(model), f"{fld}_": 1.0}]},
            f"disturbances.0.{fld}_: unknown key; did you mean {fld!r}?")


@dataclass
class Case:
    id: str
    expected: str
    text: str | bytes | None = None
    """Contents of case.yaml (None: use the paper's fig1 scenario)."""
    args: tuple[str, ...] = ()
    """Overrides after the file."""
    files: dict[str, str] = field(default_factory=dict)
    """Further files beside case.yaml."""
    in_file: str = "case.yaml"
    """The file the message must name."""


_dist_patch, _dist_expected = _disturbance_typo()

CASES = [
    # --- unknown keys, with "did you mean" at every level (unions and lists included)
    Case("typo-top", "controler: unknown key; did you mean 'controller'?", scen({"controler": {}})),
    Case("typo-controller", "controller.k22: unknown key; did you mean 'k2'?", scen({"controller": {"k22": 1}})),
    Case("typo-controller-rbf", "controller.rbf.widht: unknown key; did you mean 'width'?",
         scen({"controller": {"rbf": {"widht": 0.3}}})),
    Case("typo-affine-edge", "envelope.lower.ofset: unknown key; did you mean 'offset'?",
         scen({"envelope": {"lower": {"scale": 0.2, "ofset": -3.14}}})),
    Case("typo-funnel", "envelope.belo: unknown key; did you mean 'below'?",
         scen({"envelope": {"kind": "funnel", "belo": {}, "above": {}}})),
    Case("typo-funnel-edge", "envelope.below.rat: unknown key; did you mean 'rate'?",
         scen({"envelope": {**_funnel(0.5), "below": {"initial": 0.5, "final": 0.5, "rat": 0}}})),
    Case("typo-trajectory", "trajectory.amplitud: unknown key; did you mean 'amplitude'?",
         scen({"trajectory": {"amplitud": 1.0}})),
    Case("typo-robot-initial", "robot.initial.qq: unknown key; did you mean 'q'?", scen({"robot": {"initial": {"qq": 0}}})),
    Case("typo-simulation", "simulation.timestpe: unknown key; did you mean 'timestep'?",
         scen({"simulation": {"timestpe": 0.001}})),
    Case("typo-in-list-union", _dist_expected, scen(_dist_patch)),
    Case("typo-in-payload", "disturbances.0.mas: unknown key; did you mean 'mass'? (allowed: kind, start, end, mass",
         scen({"disturbances": [{"kind": "payload", "mas": 1.0}]})),
    Case("unknown-no-near-miss", "zzzz: unknown key (allowed: name, description, duration", scen({"zzzz": 1})),
    Case("unknown-controller-kind", "controller.kind: unknown kind 'tvblf_n'; did you mean 'tvblf_nn'?",
         scen({"controller": {"kind": "tvblf_n"}})),
    Case("unknown-envelope-kind", "envelope.kind: unknown kind 'zzz' (allowed: affine, funnel)",
         scen({"envelope": {"kind": "zzz"}})),
    Case("missing-required", "duration: required field is missing", "name: x\ncontroller: {kind: tvblf_nn}\n"),
    # --- wrong types
    Case("gain-is-text", "controller.k2: expected one number or a list of numbers (one per joint) (got 'fast')",
         scen({"controller": {"k2": "fast"}})),
    Case("gain-is-bool", "controller.k2: expected one number or a list of numbers (one per joint) (got True)",
         scen({"controller": {"k2": True}})),
    Case("number-quoted", "duration: Input should be a valid number (got the string '10': quoted in YAML?)",
         scen().replace("duration: 1.0", "duration: '10'")),
    Case("name-is-number", "name: Input should be a valid string", scen({"name": 12})),
    Case("section-is-scalar", "controller: expected a mapping (key: value pairs) (got 'tvblf_nn')",
         scen({"controller": "tvblf_nn"})),
    Case("literal-or-vector", "robot.armature: expected 'file', 'reflected' or 'none' or one number or a list of numbers",
         scen({"robot": {"armature": "lots"}})),
    Case("bad-literal", "simulation.integrator: Input should be 'euler', 'implicitfast' or 'rk4' (got 'rk45')",
         scen({"simulation": {"integrator": "rk45"}})),
    Case("bad-list-item", "controller.rbf.inputs.2: Input should be 'q', 'dq'",
         scen({"controller": {"rbf": {"inputs": ["q", "dq", "jerk"]}}})),
    Case("bool-is-text", "robot.collisions: Input should be a valid boolean", scen({"robot": {"collisions": "maybe"}})),
    Case("disturbances-not-list", "disturbances: Input should be a valid list", scen({"disturbances": {"a": 1}})),
    # --- wrong list lengths (the arm's joints: the iiwa14's 7; 3 x 7 centres)
    Case("w_bar-3-values", "controller.w_bar: has 3 values; iiwa14 has 7 joints (joint1, joint2, joint3, joint4, joint5, joint6, joint7)",
         scen({"controller": {"w_bar": [1.0, 2.0, 3.0]}})),
    Case("torque-limits-6", "robot.torque_limits: has 6 values; iiwa14 has 7 joints (joint1, joint2, joint3, joint4, joint5, joint6, joint7)",
         scen({"robot": {"torque_limits": [1.0] * 6}})),
    Case("initial-q-8", "robot.initial.q: has 8 values; iiwa14 has 7 joints (joint1, joint2, joint3, joint4, joint5, joint6, joint7)",
         scen({"robot": {"initial": {"q": [0.0] * 8}}})),
    Case("centres-2-rows", "controller.rbf: centers has 2 rows but inputs names 3 signals",
         scen({"controller": {"rbf": {"centers": [[0.0] * 7] * 2}}})),
    Case("centres-ragged", "controller.rbf: centers: every row must have the same number of columns",
         scen({"controller": {"rbf": {"centers": [[0.0] * 6, [0.0] * 7, [0.0] * 7]}}})),
    Case("centres-empty", "controller.rbf: centers must have at least one row and one column",
         scen({"controller": {"rbf": {"centers": []}}})),
    Case("list-item-wrong-type", "controller.k2.6: Input should be a valid number (got 'a')",
         scen({"controller": {"k2": [1.0] * 6 + ["a"]}})),
    # --- out-of-range values
    Case("negative-inertia", "controller.w_bar: every value must be > 0, got -5",
         scen({"controller": {"w_bar": [100.0, 250.0, 80.0, 10.0, 5.0, 5.0, -5.0]}})),
    Case("negative-armature", "robot.armature: every value must be >= 0, got -1",
         scen({"robot": {"armature": [-1.0] + [0.0] * 6}})),
    Case("negative-mass", "disturbances.0.mass: Input should be greater than 0 (got -1.0)",
         scen({"disturbances": [{"kind": "payload", "mass": -1.0}]})),
    Case("negative-noise", "disturbances.0.q_std: every value must be >= 0, got -1",
         scen({"disturbances": [{"kind": "sensor_noise", "q_std": -1.0}]})),
    Case("window-backwards", "disturbances.0: end (1 s) must be greater than start (2 s)",
         scen({"disturbances": [{"kind": "sensor_noise", "start": 2.0, "end": 1.0}]})),
    Case("negative-width", "controller.rbf.width: Input should be greater than 0 (got -0.4)",
         scen({"controller": {"rbf": {"width": -0.4}}})),
    Case("negative-duration", "duration: Input should be greater than 0 (got -1.0)",
         scen().replace("duration: 1.0", "duration: -1.0")),
    Case("duration-below-step", "duration (0.0001 s) must be at least one simulation.timestep (0.001 s)",
         scen().replace("duration: 1.0", "duration: 0.0001")),
    Case("duration-inf", "duration: Input should be a finite number (got inf)",
         scen().replace("duration: 1.0", "duration: .inf")),
    Case("gain-nan", "controller.rbf.gamma: Input should be a finite number (got nan)",
         scen().replace("duration: 1.0", "duration: 1.0\ncontroller: {rbf: {gamma: .nan}}")),
    Case("duration-absurd", "physics steps; at most 1e+12 are allowed", scen().replace("duration: 1.0", "duration: 1.0e+12")),
    Case("timestep-large", "simulation.timestep: Input should be less than or equal to 0.1",
         scen({"simulation": {"timestep": 0.5}})),
    Case("control-period-not-multiple", "control_period (0.0015 s) must be a whole multiple of timestep (0.001 s)",
         scen({"simulation": {"control_period": 0.0015}})),
    Case("control-period-below-step", "control_period (0.0005 s) must be a whole multiple of timestep",
         scen({"simulation": {"control_period": 0.0005}})),
    Case("funnel-negative-band", "envelope.below.initial: every value must be > 0, got -0.1",
         scen({"envelope": {**_funnel(0.5), "below": {"initial": -0.1, "final": 0.1, "rate": 0.0}}})),
    Case("envelope-excludes-initial-state", "robot.initial.q: joint1 starts at 0.5 rad, outside the envelope",
         scen({"robot": {"initial": {"q": 0.5}}, "envelope": _funnel(0.1)})),
    Case("envelope-excludes-reference", "envelope: k_a (reference minus lower edge) is",
         scen({"envelope": {"lower": {"scale": 1.0, "offset": 0.1}}})),
    Case("reference-overflows", "trajectory: the reference velocity of joint1 is inf at t = 0 s",
         scen({"trajectory": {"amplitude": 1e308, "frequency": 1e10}})),
    Case("p-too-large", "controller.p: Input should be less than or equal to 8 (got 9)", scen({"controller": {"p": 9}})),
    Case("log-every-zero", "simulation.log_every: Input should be greater than or equal to 1 (got 0)",
         scen({"simulation": {"log_every": 0}})),
    Case("seed-negative", "seed: Input should be greater than or equal to 0 (got -1)", scen({"seed": -1})),
    Case("name-with-slash", "name: String should match pattern", scen({"name": "../evil"})),
    # --- the file itself
    Case("empty-file", "empty file, expected a YAML mapping", ""),
    Case("only-comments", "empty file, expected a YAML mapping", "# nothing here\n"),
    Case("top-level-list", "top level is a list, expected a mapping", "- a\n- b\n"),
    Case("top-level-scalar", "top level is a str, expected a mapping", "hello\n"),
    Case("binary", "binary file (contains NUL bytes)", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR"),
    Case("latin-1", "not UTF-8 text (byte 24)", "name: x\ndescription: caf\xe9\n".encode("latin-1")),
    Case("yaml-unclosed", "line 2, column 1: YAML syntax error", "name: [unclosed\n"),
    Case("yaml-bad-indent", "line 3, column 13: YAML syntax error: mapping values are not allowed",
         "name: x\nduration: 1\n  controller: 3\n"),
    Case("yaml-tab", "line 2, column 1: YAML syntax error: found a tab character", "name: x\n\tduration: 1\n"),
    Case("yaml-two-documents", "line 2, column 1: YAML syntax error: but found another document", "a: 1\n---\nb: 2\n"),
    Case("yaml-undefined-alias", "line 1, column 4: YAML syntax error: found undefined alias", "a: *nope\n"),
    Case("tag-python-object", "line 1, column 7: tag not allowed",
         "name: !!python/object/apply:os.system ['echo pwned']\n"),
    Case("tag-python-name", "tag not allowed", "name: !!python/name:os.system\n"),
    Case("tag-custom", "tag not allowed (could not determine a constructor for the tag '!foo')", "name: !foo x\n"),
    Case("billion-laughs", f"document expands to more than {MAX_YAML_NODES} values", _laughs()),
    Case("recursive-alias", "recursive structures are not allowed", "a: &a [1, *a]\n"),
    Case("deep-nesting", "nested more than 32 levels deep", "a: " + "[" * 40 + "]" * 40 + "\n"),
    Case("very-deep-nesting", "line 1, column", "a: " + "[" * 5000 + "]" * 5000 + "\n"),
    Case("duplicate-key", "line 6, column 3: duplicate key 'k2' (first at line 5)",
         f"extends: {ARTICLE}\nname: x\nduration: 1\ncontroller:\n  k2: 1\n  k2: 2\n"),
    Case("too-large", f"scenario files are limited to {MAX_FILE_BYTES} bytes",
         "# " + "x" * (MAX_FILE_BYTES + 10) + "\n"),
    Case("unhashable-key", "line 1, column 3: found unhashable key", "? [a, b]\n: 1\n"),
    Case("non-string-key", "1: Keys should be strings (got 1)", scen() + "1: 2\n"),
    # --- extends
    Case("extends-cycle", "extends: cycle", "extends: b.yaml\nname: a\n", files={"b.yaml": "extends: case.yaml\n"}, in_file="b.yaml"),
    Case("extends-self", "extends: cycle", "extends: case.yaml\nname: a\n"),
    Case("extends-missing", "extends: 'nowhere.yaml' not found (looked for ", "extends: nowhere.yaml\nname: a\n"),
    Case("extends-not-a-path", "extends: expected a path or a list of paths", "extends: 3\nname: a\n"),
    Case("extends-nul", "extends: 'a\\x00b' is not a usable path", 'extends: "a\\0b"\nname: a\n'),
    Case("extends-device", "/dev/zero: not a regular file", "extends: /dev/zero\nname: a\n", in_file="/dev/zero"),
    Case("extends-too-deep", "extends: more than 16 levels", "extends: p0.yaml\nname: a\n",
         files={f"p{i}.yaml": f"extends: p{i + 1}.yaml\n" for i in range(20)} | {"p20.yaml": "seed: 1\n"},
         in_file="p14.yaml"),
    Case("error-in-preset-names-preset", "controller.k22: unknown key; did you mean 'k2'?",
         "extends: base.yaml\nname: a\nduration: 1\n",
         files={"base.yaml": "controller: {kind: tvblf_nn, k22: 1}\n"}, in_file="base.yaml"),
    Case("syntax-error-in-preset", "base.yaml: line 2, column 1: YAML syntax error: did not find expected node content", "extends: base.yaml\nname: a\n",
         files={"base.yaml": "controller: [\n"}, in_file="base.yaml"),
    # --- overrides
    Case("override-no-equals", "override 'duration': expected key.path=value", None, ("duration",)),
    Case("override-empty-key", "override '=3': empty key path", None, ("=3",)),
    Case("override-empty-segment", "override 'controller..k2=1': empty key path", None, ("controller..k2=1",)),
    Case("override-no-field", "controler: unknown key; did you mean 'controller'?", None, ("controler.k2=1",)),
    Case("override-names-itself", "(set by override 'controller.k22=1')", None, ("controller.k22=1",)),
    Case("override-unparsable", "override 'duration=[1,': value '[1,' is not valid YAML", None, ("duration=[1,",)),
    Case("override-tag", "tag not allowed", None, ("duration=!!python/object/apply:os.system [ls]",)),
    Case("override-into-value", "override 'duration.x=1': duration is a value (20.0), not a mapping", None,
         ("duration.x=1",)),
    Case("override-index-range", "controller.rbf.centers.5: list index must be an integer in 0..2", None,
         ("controller.rbf.centers.5.0=1",)),
    Case("override-bad-value", "controller.k2: expected one number or a list of numbers (one per joint) (got 'abc')",
         None, ("controller.k2=abc",)),
]


def _call_main(args: list[str], monkeypatch, capsys) -> tuple[int, str, str]:
    from tvblf_cli import cli

    monkeypatch.setattr(sys, "argv", ["tvblf", *args])
    with pytest.raises(SystemExit) as info:
        cli.main()
    out = capsys.readouterr()
    return info.value.code, out.out, out.err


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_bad_scenario_input(case: Case, tmp_path: Path, monkeypatch, capsys):
    for name, body in case.files.items():
        (tmp_path / name).write_text(body)
    if case.text is None:
        target = PAPER / "fig1_tracking.yaml"
    else:
        target = tmp_path / "case.yaml"
        (target.write_bytes if isinstance(case.text, bytes) else target.write_text)(case.text)
    monkeypatch.chdir(tmp_path)
    code, out, err = _call_main(["validate", str(target), *case.args], monkeypatch, capsys)
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1, err
    assert "Traceback" not in err and out == ""
    named = target if case.text is None or case.in_file == "case.yaml" else tmp_path / case.in_file  # abs stays
    assert lines[0].startswith(f"tvblf: error: {named}") or lines[0].startswith(f"tvblf: error: {named.resolve()}")
    assert case.expected in lines[0], lines[0]
    assert list(tmp_path.glob("MUJOCO_LOG.TXT")) == []


def test_alias_bomb_is_refused_fast(tmp_path):
    """10^10 expanded strings from a 1 kB file: counted on the composed graph (each alias sized once), not expanded.

    The bound is generous (expansion would take hours and exhaust memory); the measured time is well under 10 ms.
    Why 1 s holds on a loaded 2-core machine: the check is pure CPU work in this process, and even at a load of 8 on
    2 cores this process gets a quarter of a core, i.e. < 40 ms; a wall-clock bound 25 times that still separates
    it from the failure (hours) by five orders of magnitude.
    """
    p = tmp_path / "bomb.yaml"
    p.write_text(_laughs(levels=10))
    started = time.perf_counter()
    with pytest.raises(ScenarioError, match="expands to more than"):
        load_scenario(p)
    assert time.perf_counter() - started < 1.0


def test_oversized_file_is_refused_before_reading(tmp_path):
    """A sparse 10 GB file: refused by its size alone (reading it would take seconds and 10 GB of memory).

    Why 1 s holds on a loaded 2-core machine: the refusal is one stat() and the error's formatting (microseconds of
    CPU, no I/O of the file's content); reading 10 GB, the failure, takes over 10 s even from memory."""
    p = tmp_path / "huge.yaml"
    with open(p, "wb") as fh:
        fh.truncate(10 * 1024**3)
    started = time.perf_counter()
    with pytest.raises(ScenarioError, match="limited to"):
        load_scenario(p)
    assert time.perf_counter() - started < 1.0


def test_large_valid_file_parses_in_bounded_time(tmp_path):
    """Just under the size limit, a plain (alias-free) document is parsed, guarded and refused for its keys quickly.

    About 1 MB of YAML; libyaml parses it in ~1-2 s on one core; 30 s bounds a loaded CI machine (a 2-core machine at
    a load of 8 gives this process a quarter of a core: 4-8 s). The failure it guards against, quadratic work in the
    guard or the error wording, would take minutes.
    """
    p = tmp_path / "big.yaml"
    lines = [f"k{i}: [1.0, 2.0]" for i in range(50000)]
    text = scen() + "\n".join(lines) + "\n"
    assert len(text.encode()) < MAX_FILE_BYTES
    p.write_text(text)
    started = time.perf_counter()
    with pytest.raises(ScenarioError, match="unknown key"):
        load_scenario(p)
    assert time.perf_counter() - started < 30.0


def test_exponent_floats_are_numbers(tmp_path):
    """YAML 1.1 reads 1e-3 and 1.0e12 as strings; the loader reads them as YAML 1.2 does: as numbers."""
    p = tmp_path / "exp.yaml"
    p.write_text(scen().replace("duration: 1.0", "duration: 2e0\ncontroller: {k2: 3E1, rbf: {sigma: 1e-2}}"))
    s = load_scenario(p).scenario
    assert (s.duration, s.controller.k2, s.controller.rbf.sigma) == (2.0, 30.0, 0.01)


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads files regardless of their permissions")
def test_unreadable_file(tmp_path, monkeypatch, capsys):
    p = tmp_path / "secret.yaml"
    p.write_text(scen())
    p.chmod(0)
    code, _, err = _call_main(["validate", str(p)], monkeypatch, capsys)
    assert code == 2 and "cannot read" in err


def test_directory_and_missing_file(tmp_path, monkeypatch, capsys):
    code, _, err = _call_main(["validate", str(tmp_path)], monkeypatch, capsys)
    assert code == 2 and f"{tmp_path}: is a directory" in err
    code, _, err = _call_main(["validate", str(tmp_path / "nope.yaml")], monkeypatch, capsys)
    assert code == 2 and "nope.yaml: no such file" in err


def test_bad_scenario_writes_nothing(tmp_path, monkeypatch, capsys):
    """`run` with a bad scenario (or one the envelope check refuses) leaves the output folder empty."""
    bad = tmp_path / "bad.yaml"
    out = tmp_path / "out"
    for text in (scen({"controller": {"k22": 1}}, name="bad"),
                 scen({"robot": {"initial": {"q": 0.5}}, "envelope": _funnel(0.1)}, name="bad")):
        bad.write_text(text)
        code, _, err = _call_main(["run", str(bad), "--out", str(out)], monkeypatch, capsys)
        assert code == 2, err
        assert not out.exists() or list(out.iterdir()) == []


# ------------------------------------------------------------------------------------------------------------------
# Faults: divergence keeps the evidence and exits 3; the output location is checked before the simulation starts


def _load(*overrides: str):
    return load_scenario(PAPER / "fig1_tracking.yaml", list(overrides))


def test_divergence_out_of_range_is_caught_within_one_step(tmp_path, monkeypatch):
    """No armature, no torque limits: the loop gain explodes (derivation notes 5.1) and a joint leaves its range.

    Every logged state is inside range + margin, so the excursion happened in the step after the last row: it was
    detected in the step it occurred. The reason and its time are attributes; exit code 3.
    """
    from tvblf_cli.errors import SimulationDiverged
    from tvblf_cli.logs import read_log
    from tvblf_cli.sim.driver import build_plant, run

    monkeypatch.chdir(tmp_path)
    loaded = _load("robot.armature=none", "robot.torque_limits=none", "duration=2")
    with pytest.raises(SimulationDiverged) as info:
        run(loaded, tmp_path / "out")
    assert info.value.exit_code == 3
    log = read_log(tmp_path / "out" / "fig1_tracking.h5")
    assert log.status == "diverged"
    reason = log.attrs["status_reason"]
    assert "left its mechanical range" in reason
    steps = log.attrs["steps"]
    assert 0 < steps < 2000 and len(log.time) == steps  # the failing step's row (state before it) is kept
    assert log.attrs["status_time"] == pytest.approx(log.time[-1], abs=1e-12)
    assert f"at t = {log.time[-1]:.6g} s (step {steps - 1})" in reason
    plant = build_plant(loaded.scenario)
    q = log["state/q"]
    assert np.all((q >= plant.q_low) & (q <= plant.q_high))
    for name, arr in log.data.items():
        assert np.all(np.isfinite(arr)), name
    assert list(tmp_path.glob("MUJOCO_LOG.TXT")) == []


def test_divergence_mujoco_warning_goes_into_the_log_not_the_cwd(tmp_path, run_cli):
    """A torque of ~1e14 N m (k2 = 1e12, no limits, a velocity error at t = 0): MuJoCo flags the control as huge.

    MuJoCo's default handler would write MUJOCO_LOG.TXT into the working directory; the run routes the message
    into the log's status_reason and mujoco_warnings instead. Real process, cwd = tmp_path.
    """
    import json

    from tvblf_cli.logs import read_log

    res = run_cli("run", PAPER / "fig1_tracking.yaml", "controller.k2=1e12", "robot.torque_limits=none",
                  "robot.initial.dq=0", "duration=1", "--out", tmp_path / "out", "--quiet")
    assert res.returncode == 3, res.stderr
    assert len(res.stderr.strip().splitlines()) == 1 and "simulation diverged" in res.stderr
    assert "Traceback" not in res.stderr and "WARNING" not in res.stdout + res.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no MUJOCO_LOG.TXT
    log = read_log(tmp_path / "out" / "fig1_tracking.h5")
    assert log.status == "diverged"
    assert "MuJoCo reported an unstable simulation" in log.attrs["status_reason"]
    assert "MuJoCo: Nan, Inf or huge value in CTRL" in log.attrs["status_reason"]
    assert log.attrs["mujoco_warning_count"] >= 1
    assert any("CTRL" in m for m in json.loads(log.attrs["mujoco_warnings"]))
    assert len(log.time) == 1 and log.attrs["status_time"] == 0.0


def test_divergence_non_finite_torque_at_the_first_step(tmp_path, run_cli):
    """Initial network weights of 1e308: f_hat overflows, tau is inf before the first step is taken.

    Nothing is simulated (0 rows) but the log exists and says why and when; exit 3 and a readable summary.
    """
    from tvblf_cli.logs import read_log

    res = run_cli("run", PAPER / "fig1_tracking.yaml", "controller.rbf.initial_weight=1e308", "duration=0.1",
                  "--out", tmp_path / "out")
    assert res.returncode == 3, res.stderr
    assert "Traceback" not in res.stderr
    assert "status: diverged" in res.stdout and "0 rows" in res.stdout
    log = read_log(tmp_path / "out" / "fig1_tracking.h5")
    assert log.attrs["status_reason"] == "the controller commanded a non-finite torque at t = 0 s (step 0)"
    assert log.attrs["steps"] == 0 and log.attrs["status_time"] == 0.0 and len(log.time) == 0


def test_out_is_a_file(tmp_path, monkeypatch, capsys):
    """Refused before the plant is built or anything compiled: building the plant is made to fail loudly here, so
    the order is checked directly (a wall-clock bound could not tell a refusal from a fast build with a warm numba
    cache, and would depend on the machine's load)."""
    from tvblf_cli.sim import driver

    def must_not_build(*args, **kwargs):
        raise AssertionError("the plant was built before the output folder was checked")

    monkeypatch.setattr(driver, "build_plant", must_not_build)
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    for out in (blocker, blocker / "sub"):
        code, _, err = _call_main(["run", str(PAPER / "fig1_tracking.yaml"), "--out", str(out)], monkeypatch, capsys)
        assert code == 2 and f"{blocker}: is a file, not a folder" in err, err
    assert blocker.read_text() == "not a folder"


def test_target_is_a_folder(tmp_path, monkeypatch, capsys):
    (tmp_path / "fig1_tracking.h5").mkdir()
    code, _, err = _call_main(["run", str(PAPER / "fig1_tracking.yaml"), "--out", str(tmp_path)], monkeypatch, capsys)
    assert code == 2 and "fig1_tracking.h5: is a folder" in err, err


def test_unwritable_out(monkeypatch, capsys):
    """/proc refuses new folders even to root (a chmod-ed folder would not stop root)."""
    code, _, err = _call_main(["run", str(PAPER / "fig1_tracking.yaml"), "--out", "/proc/tvblf-out"], monkeypatch,
                              capsys)
    assert code == 2 and "/proc/tvblf-out: output folder is not writable" in err, err


def test_full_disk_is_refused_before_the_run(tmp_path, monkeypatch):
    """The log's size is known before the run: rows x columns x 8 bytes (600 000 rows of 1 + 7 x (13 standard blocks
    + the law's aux signals) columns: over 600 MB), so a full disk is refused before anything is simulated."""
    import shutil
    from collections import namedtuple

    from tvblf_cli.errors import OutputError
    from tvblf_cli.sim.driver import build_plant, log_columns, run

    loaded = _load("duration=600")
    columns = sum(max(width, 1) for _, width, _ in log_columns(build_plant(loaded.scenario)))
    expected_mb = 600_000 * columns * 8 / 1e6
    assert expected_mb > 600
    usage = namedtuple("usage", "total used free")
    monkeypatch.setattr(shutil, "disk_usage", lambda path: usage(10**9, 10**9 - 10**6, 10**6))
    with pytest.raises(OutputError, match=rf"the log needs about {expected_mb:.4g} MB but only 1 MB are free"):
        run(loaded, tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_write_failure_mid_run_keeps_previous_file(tmp_path, monkeypatch):
    """The disk fills up during the run: one-line OutputError, the temporary file removed, the old log intact."""
    import errno

    from tvblf_cli import logs as logio
    from tvblf_cli.errors import OutputError
    from tvblf_cli.sim.driver import run

    final = tmp_path / "fig1_tracking.h5"
    final.write_bytes(b"previous")
    calls = {"n": 0}
    real_write = logio.LogWriter._write_chunk

    def write_chunk(self, buf, start, valid):  # the second chunk to reach the disk fails (fig1's 20 000 rows: 5)
        calls["n"] += 1
        if calls["n"] == 2:
            raise OSError(errno.ENOSPC, "No space left on device")
        real_write(self, buf, start, valid)

    monkeypatch.setattr(logio.LogWriter, "_write_chunk", write_chunk)
    with pytest.raises(OutputError, match="writing the log failed \\(No space left on device\\)"):
        run(_load("duration=10"), tmp_path)
    assert final.read_bytes() == b"previous"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig1_tracking.h5"]


# ------------------------------------------------------------------------------------------------------------------
# Logs given to compare / plot / render: refused with one line (exit 2), or, when diverged, used with a warning


def _commands() -> set[str]:
    from tvblf_cli import cli

    return {c.name for c in cli.app.registered_commands}


LOG_COMMANDS = [c for c in ("compare", "plot", "render") if c in _commands()]


def _log_args(command: str, good: Path, log: Path, out: Path) -> list[str]:
    if command == "compare":
        return ["compare", str(good), str(log), "--after", "0", "--json", str(out / "c.json")]
    if command == "plot":
        return ["plot", str(log), "--out", str(out), "--figure", "position_error", "--format", "png", "--dpi", "150"]
    return ["render", str(log), "--out", str(out), "--times", "0", "--size", "320x240"]


def _nan_except(*keep: str):  # type: ignore[no-untyped-def]
    """An h5py visitor writing NaN over every dataset but ``keep``."""
    import h5py

    def visit(name: str, obj) -> None:  # type: ignore[no-untyped-def]
        if isinstance(obj, h5py.Dataset) and name not in keep:
            obj[...] = np.nan

    return visit


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    """A good log, a diverged one, one diverged before its first step, and every kind of bad file."""
    import shutil

    import h5py

    from tvblf_cli.errors import SimulationDiverged
    from tvblf_cli.sim.driver import run

    folder = tmp_path_factory.mktemp("logs")
    good = run(_load("duration=0.3"), folder).path
    with pytest.raises(SimulationDiverged):
        run(_load("duration=0.3", "name=div", "robot.armature=none", "robot.torque_limits=none"), folder)
    with pytest.raises(SimulationDiverged):
        run(_load("duration=0.3", "name=empty", "controller.rbf.initial_weight=1e308"), folder)
    data = good.read_bytes()
    (folder / "truncated.h5").write_bytes(data[: len(data) // 2])
    (folder / "text.h5").write_text("time,q\n0,1\n")
    (folder / "zero.h5").write_bytes(b"")
    (folder / "folder.h5").mkdir()
    with h5py.File(folder / "foreign.h5", "w") as f:
        f["time"] = np.arange(3.0)
    for name, edit in (
        ("v9.h5", lambda f: f.attrs.__setitem__("schema_version", 9)),
        ("no_tau.h5", lambda f: f.__delitem__("control/tau")),
        ("bad_status.h5", lambda f: f.attrs.__setitem__("status", "exploded")),
        ("bad_shape.h5", lambda f: (f.__delitem__("state/q"), f.__setitem__("state/q", np.zeros(len(f["time"]))))),
        ("all_nan.h5", lambda f: f.visititems(_nan_except())),
        ("nan_q.h5", lambda f: f.visititems(_nan_except("time"))),
    ):
        shutil.copy(good, folder / name)
        with h5py.File(folder / name, "a") as f:
            edit(f)
    return folder


BAD_LOGS = [
    ("missing.h5", "missing.h5: no such file"),
    ("truncated.h5", "truncated.h5: unreadable HDF5 file (truncated or damaged?)"),
    ("text.h5", "text.h5: not an HDF5 file (expected a tvblf run log"),
    ("zero.h5", "zero.h5: not an HDF5 file"),
    ("folder.h5", "folder.h5: is a directory"),
    ("foreign.h5", "foreign.h5: HDF5 file but not a tvblf run log (no schema_version/scenario_yaml attributes)"),
    ("v9.h5", "v9.h5: schema_version 9 is not supported (this tvblf reads version 1)"),
    ("no_tau.h5", "no_tau.h5: dataset 'control/tau' is missing (a schema 1 log has time, state/q"),
    ("bad_status.h5", "bad_status.h5: attribute 'status' is 'exploded'; allowed: completed, diverged, failed, interrupted"),
    ("bad_shape.h5", "bad_shape.h5: dataset 'state/q' has shape"),
    ("all_nan.h5", "all_nan.h5: dataset 'time' is nan at row 0; a run log's times are finite"),
]


@pytest.mark.parametrize("command", LOG_COMMANDS)
@pytest.mark.parametrize("name, expected", BAD_LOGS, ids=[b[0] for b in BAD_LOGS])
def test_bad_log_is_refused(logs, command, name, expected, tmp_path, monkeypatch, capsys):
    out = tmp_path / "out"
    out.mkdir()  # exists, so that an empty folder proves nothing was written
    code, stdout, err = _call_main(_log_args(command, logs / "fig1_tracking.h5", logs / name, out), monkeypatch,
                                   capsys)
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1 and expected in lines[0], err
    assert "Traceback" not in err
    assert list(out.iterdir()) == []


@pytest.mark.parametrize("command", LOG_COMMANDS)
def test_log_without_rows_is_refused(logs, command, tmp_path, monkeypatch, capsys):
    """A run that diverged before its first step: its log is valid but has nothing to measure, plot or draw."""
    out = tmp_path / "out"
    out.mkdir()  # exists, so that an empty folder proves nothing was written
    code, _, err = _call_main(_log_args(command, logs / "fig1_tracking.h5", logs / "empty.h5", out), monkeypatch,
                              capsys)
    lines = err.strip().splitlines()
    assert code == 2 and "Traceback" not in err, err
    assert lines[-1].startswith(f"tvblf: error: {logs / 'empty.h5'}") and "rows" in lines[-1], err
    assert list(out.iterdir()) == []


@pytest.mark.parametrize("command", LOG_COMMANDS)
def test_commands_refuse_a_bad_log_in_a_real_process(logs, command, tmp_path, run_cli):
    out = tmp_path / "out"
    out.mkdir()
    res = run_cli(*_log_args(command, logs / "fig1_tracking.h5", logs / "truncated.h5", out))
    assert res.returncode == 2, res.stderr
    assert res.stderr.strip().splitlines() == [
        f"tvblf: error: {logs / 'truncated.h5'}: " + res.stderr.split(": ", 3)[-1].strip()]
    assert "unreadable HDF5 file" in res.stderr and "Traceback" not in res.stderr
    assert list(out.iterdir()) == []


@pytest.mark.parametrize("command", LOG_COMMANDS)
def test_diverged_log_is_used_with_a_warning(logs, command, tmp_path, run_cli):
    """The data up to the divergence are real results: each command uses them and says on stderr how the run ended."""
    out = tmp_path / "out"
    out.mkdir()
    res = run_cli(*_log_args(command, logs / "fig1_tracking.h5", logs / "div.h5", out))
    assert res.returncode == 0, res.stderr
    lines = res.stderr.strip().splitlines()
    assert lines == [line for line in lines if line.startswith("tvblf: warning:")] and len(lines) == 1, res.stderr
    assert f"{logs / 'div.h5'}: the run ended 'diverged' (a joint left its mechanical range" in lines[0]
    assert out.exists() and list(out.iterdir())  # something was written
    if command == "compare":
        assert "div.h5 ended 'diverged'" in res.stdout  # and the table marks the run


def test_plot_of_a_log_without_one_finite_position_is_one_line(logs, tmp_path, monkeypatch, capsys):
    """Every dataset but time overwritten with NaN: nothing to draw, said in one line (was: matplotlib's "Axis
    limits cannot be NaN or Inf" as a traceback once time was NaN too, and blank figures otherwise)."""
    out = tmp_path / "out"
    out.mkdir()
    code, _, err = _call_main(_log_args("plot", logs / "fig1_tracking.h5", logs / "nan_q.h5", out), monkeypatch,
                              capsys)
    assert code == 2 and err.strip().splitlines() == [
        f"tvblf: error: {logs / 'nan_q.h5'}: every value of state/q in the window drawn is NaN or infinite; nothing "
        "to plot"], err
    assert list(out.iterdir()) == []


def _summary(**edits):
    from tvblf_cli.experiments.sweep import SUMMARY_FORMAT

    doc = {"format": SUMMARY_FORMAT, "samples": None, "metrics": ["rms_e1"], "joints": ["joint1", "joint2"],
           "axes": [{"key": "controller.k2", "kind": "grid", "spec": "10,20", "values": [10, 20]}],
           "runs": [{"status": "completed", "values": {"controller.k2": k}, "metrics": {"rms_e1": [0.1 * k, 0.2]}}
                    for k in (10, 20)]}
    for key, value in edits.items():
        if value is None:
            del doc[key]
        else:
            doc[key] = value(doc) if callable(value) else value
    return doc


BAD_SUMMARIES = [
    ("no-runs", _summary(runs=None), "key 'runs' is missing or not a list"),
    ("no-axes", _summary(axes=None), "key 'axes' is missing or not a list"),
    ("metrics-text", _summary(metrics="rms_e1"), "'metrics' is not a list"),
    ("axis-without-kind", _summary(axes=[{"key": "controller.k2", "values": [10, 20]}]),
     "axes[0] needs a 'key' and a 'kind' (grid or random)"),
    ("grid-without-values", _summary(axes=[{"key": "controller.k2", "kind": "grid"}]),
     "axes[0] (controller.k2): a grid axis needs its 'values'"),
    ("run-without-values", _summary(runs=lambda d: [{"status": "completed"}]), "runs[0] has no 'values'"),
    ("run-without-the-axis", _summary(runs=lambda d: [{"status": "completed", "values": {"controller.k1": 1}}]),
     "runs[0].values has no 'controller.k2'"),
    ("run-off-the-grid", _summary(runs=lambda d: [{"status": "completed", "values": {"controller.k2": 15}}]),
     "runs[0].values.controller.k2 = 15 is not one of the axis's values"),
    ("metric-not-numbers", _summary(runs=lambda d: [{"status": "completed", "values": {"controller.k2": 10},
                                                     "metrics": {"rms_e1": ["a", "b"]}}]),
     "runs[0].metrics.rms_e1 is not a list of numbers"),
]


@pytest.mark.parametrize("name, doc, expected", BAD_SUMMARIES, ids=[b[0] for b in BAD_SUMMARIES])
def test_plot_of_a_sweep_folder_with_a_broken_summary_is_one_line(name, doc, expected, tmp_path, monkeypatch,
                                                                   capsys):
    import json

    folder = tmp_path / "sweep"
    folder.mkdir()
    (folder / "summary.csv").write_text("run\n")
    (folder / "summary.json").write_text(json.dumps(doc))
    out = tmp_path / "out"
    code, _, err = _call_main(["plot", str(folder), "--out", str(out)], monkeypatch, capsys)
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith(f"tvblf: error: {folder / 'summary.json'}: {expected}"), lines[0]
    assert not out.exists() or list(out.iterdir()) == []


def test_plot_of_the_same_sweep_folder_intact_draws(tmp_path, monkeypatch, capsys):
    """The control of the cases above: the unedited summary draws."""
    import json

    folder = tmp_path / "sweep"
    folder.mkdir()
    (folder / "summary.csv").write_text("run\n")
    (folder / "summary.json").write_text(json.dumps(_summary()))
    from tests.conftest import cli_in_process

    code, stdout, err = cli_in_process(monkeypatch, capsys, "plot", folder, "--out", tmp_path / "out", "--dpi", "150")
    assert code == 0 and err == "", err
    assert [p.name for p in (tmp_path / "out").glob("*.png")] == ["line_rms_e1.png"]
