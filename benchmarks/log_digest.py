"""SHA-256 of every dataset's raw bytes in tvblf logs: the check that a refactor left a log unchanged.

    python benchmarks/log_digest.py outputs/fig1_tracking.h5 outputs/fig5_drag.h5 [--json FILE]
    python benchmarks/log_digest.py --golden-check        # the golden runs against the set for these versions
    python benchmarks/log_digest.py --golden-add          # record a set for these versions (see below)

``--golden-add`` runs every scenario of tests/golden/log_digests.json with the installed libraries and stores their
digests as the set for (machine, MuJoCo, numba, numpy). Do it only with code that has just passed
``--golden-check`` (or tests/test_golden_logs.py) on the versions of an existing set, in another environment:
otherwise the new set records whatever the code does now, and stops guarding anything.

Reads the files with plain h5py (not with tvblf's reader), so the digest does not depend on the code under test.
Attributes are left out: they describe the act of running (time, git commit, versions), not its result.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

import h5py
import numpy as np


def digests(path: str) -> dict[str, str]:
    out: dict[str, str] = {}

    def visit(name: str, obj: object) -> None:
        if isinstance(obj, h5py.Dataset):
            data = np.ascontiguousarray(obj[()])
            h = hashlib.sha256()
            h.update(f"{data.dtype.str}{data.shape}".encode())
            h.update(data.tobytes())
            out[name] = h.hexdigest()

    with h5py.File(path, "r") as f:
        f.visititems(visit)
    return dict(sorted(out.items()))


GOLDEN_FILE = Path(__file__).resolve().parents[1] / "tests" / "golden" / "log_digests.json"


def version_key() -> tuple[str, str, str, str]:
    """What a set of golden digests is valid for: (machine, mujoco, numba, numpy) versions."""
    import mujoco
    import numba

    return (platform.machine(), mujoco.__version__, numba.__version__, np.__version__)


def matching_set(golden: dict, key: tuple[str, str, str, str]) -> dict[str, dict[str, str]] | None:
    """{scenario: {dataset: sha256}} of the set made with ``key``'s versions, or None."""
    if (golden["machine"], golden["mujoco"], golden["numba"], golden["numpy"]) == tuple(key):
        return {scenario: entry["datasets"] for scenario, entry in golden["runs"].items()}
    for extra in golden.get("more_versions", []):
        if (extra["machine"], extra["mujoco"], extra["numba"], extra["numpy"]) == tuple(key):
            return extra["datasets"]
    return None


def golden_runs(golden: dict) -> dict[str, dict[str, str]]:
    """Run every golden scenario with the installed tvblf (a subprocess each) and digest its log."""
    root = GOLDEN_FILE.parents[2]
    out: dict[str, dict[str, str]] = {}
    with tempfile.TemporaryDirectory(prefix="tvblf-golden-") as tmp:
        for scenario, entry in sorted(golden["runs"].items()):
            res = subprocess.run([sys.executable, "-m", "tvblf_cli", "run", str(root / "scenarios" / scenario),
                                  *entry["overrides"], "--out", tmp, "--quiet"], capture_output=True, text=True,
                                 cwd=tmp)
            if res.returncode != 0:
                raise SystemExit(f"{scenario}: tvblf run failed: {res.stderr.strip()}")
            out[scenario] = digests(str(Path(tmp) / (Path(scenario).stem + ".h5")))
    return out


def _golden(add: bool) -> int:
    golden = json.loads(GOLDEN_FILE.read_text())
    key = version_key()
    have = matching_set(golden, key)
    got = golden_runs(golden)
    if not add:
        if have is None:
            print(f"no golden set for {key}")
            return 2
        changed = {s: [d for d in got[s] if got[s][d] != have[s].get(d)] for s in got}
        changed = {s: d for s, d in changed.items() if d or sorted(got[s]) != sorted(have[s])}
        print("unchanged" if not changed else f"changed: {changed}")
        return 0 if not changed else 1
    if have is not None:
        print(f"a set for {key} exists already; nothing written")
        return 2
    golden.setdefault("more_versions", []).append(
        {"machine": key[0], "mujoco": key[1], "numba": key[2], "numpy": key[3], "datasets": got})
    GOLDEN_FILE.write_text(json.dumps(golden, indent=1) + "\n")
    print(f"added the set for {key} to {GOLDEN_FILE}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("logs", nargs="*")
    parser.add_argument("--json", help="write {log file name: {dataset: sha256}} here")
    parser.add_argument("--golden-check", action="store_true", help="check the golden runs against their set")
    parser.add_argument("--golden-add", action="store_true", help="record the golden set for these versions")
    args = parser.parse_args(argv)
    if args.golden_check or args.golden_add:
        return _golden(args.golden_add)
    result = {path.rsplit("/", 1)[-1]: digests(path) for path in args.logs}
    text = json.dumps(result, indent=1)
    if args.json:
        with open(args.json, "w") as f:
            f.write(text + "\n")
    else:
        sys.stdout.write(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
