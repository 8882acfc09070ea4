"""Logs that a refactor must not change: every dataset of ten runs (the article's Fig. 1 and Fig. 5 in full, the
baselines and the disturbances for 3 s) against SHA-256 digests saved before the round-2 refactors
(tests/golden/log_digests.json, written by benchmarks/log_digest.py). Runs through the CLI in a subprocess, so the
check does not depend on the package's module layout.

The same arithmetic gives the same bits only with the same libraries: the file holds one set of digests per
(machine, MuJoCo, numba, numpy). The first set was made before the refactors; a later set is added only after the
code has reproduced an existing set bit for bit on that set's versions (benchmarks/log_digest.py --golden-add,
docs/testing.md "Golden logs"). Where no set matches the installed versions the test skips, saying so."""

from __future__ import annotations

import json
import platform
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import ROOT

GOLDEN = json.loads((ROOT / "tests" / "golden" / "log_digests.json").read_text())
sys.path.insert(0, str(ROOT / "benchmarks"))
from log_digest import digests, matching_set, version_key  # noqa: E402

DATASETS = matching_set(GOLDEN, version_key())
ADDED_GROUPS = ("task/",)
"""Log groups added after the digests were saved (issue 25: the flange's pose, computed from the logged rows after
the loop): additions, not changes, to every log."""


def test_every_set_covers_the_same_runs_and_datasets():
    """A set made later must check everything the first one does (a run or dataset left out is not checked)."""
    first = {s: sorted(e["datasets"]) for s, e in GOLDEN["runs"].items()}
    for extra in GOLDEN.get("more_versions", []):
        assert {s: sorted(d) for s, d in extra["datasets"].items()} == first, extra["mujoco"]


@pytest.mark.skipif(DATASETS is None, reason=f"no golden digests for {version_key()} (machine, mujoco, numba, numpy)")
@pytest.mark.parametrize("scenario", sorted(GOLDEN["runs"]))
def test_log_is_bit_identical_to_the_saved_digest(scenario, tmp_path):
    entry = GOLDEN["runs"][scenario]
    res = subprocess.run([sys.executable, "-m", "tvblf_cli", "run", str(ROOT / "scenarios" / scenario),
                          *entry["overrides"], "--out", str(tmp_path), "--quiet"],
                         capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert res.returncode == 0, res.stderr
    log = tmp_path / (Path(scenario).stem + ".h5")
    got = digests(str(log))
    want = DATASETS[scenario]
    # Datasets added since the digests were saved must be in a group that is new as a whole (ADDED_GROUPS): every
    # dataset the digests know must still be there, bit for bit, and no other new one may appear.
    assert sorted(set(want) - set(got)) == []
    assert [name for name in sorted(set(got) - set(want)) if not name.startswith(ADDED_GROUPS)] == []
    got = {name: value for name, value in got.items() if name in want}
    changed = [name for name in got if got[name] != want[name]]
    assert not changed, f"datasets changed: {changed}"


def test_the_version_key_is_what_the_sets_are_keyed_by():
    import mujoco
    import numba
    import numpy

    assert version_key() == (platform.machine(), mujoco.__version__, numba.__version__, numpy.__version__)
    first = (GOLDEN["machine"], GOLDEN["mujoco"], GOLDEN["numba"], GOLDEN["numpy"])
    assert matching_set(GOLDEN, first) == {s: e["datasets"] for s, e in GOLDEN["runs"].items()}
    assert matching_set(GOLDEN, ("no-such-machine", "0", "0", "0")) is None
