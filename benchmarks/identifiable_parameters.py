"""Which combinations of the iiwa14's parameters Slotine-Li's estimate converges in (docs/canon.md section 2).

Reads a slotine_li log (default: the adaptive study's 20 % lighter model, run here if missing), stacks the
regressor Y(q, dq, dq, ddq) along the logged motion (every 50th row), and splits the parameter error a_hat - theta
into the row space of the stacked regressor (the identifiable combinations, what the torques see) and its null
space (what no torque along the motion depends on), by SVD with regressor.IDENTIFIABLE_RTOL. The row space is cut
further into the better- and worse-excited halves of its singular directions (adaptation speed grows with the
singular value squared). Prints the rank, the singular-value gap, and each part's norm at the start and the end.

    PYTHONPATH=. nice python benchmarks/identifiable_parameters.py [LOG.h5]
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np

from tvblf_cli.laws import kit
from tvblf_cli.laws import regressor as reg
from tvblf_cli.laws.builtin.slotine_li import theta_hat
from tvblf_cli.laws.door import Arm, build_model
from tvblf_cli.logs import read_log
from tvblf_cli.robots.model import DEFAULT_ARM

DEFAULT = Path("outputs/identifiable/error_slotine_li.h5")


def main() -> None:
    path = Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT
    if not path.exists():
        subprocess.run([sys.executable, "-m", "tvblf_cli", "run", "scenarios/adaptive/runs/error_slotine_li.yaml",
                        "controller.model_error.mass_scale=0.8", "-o", str(path.parent), "-q"], check=True)
    log = read_log(path)
    with h5py.File(path) as f:
        truth = np.asarray(f["controller"].attrs["theta_true"])
    cm = build_model(Arm(7, tuple(f"joint{i}" for i in range(1, 8)), "iiwa14", DEFAULT_ARM), None)
    n, P = 7, reg.n_parameters(cm.model)
    rows = range(0, log.time.size, 50)
    Ys = []
    for k in rows:
        Y = np.zeros((n, P))
        q, dq = log["state/q"][k], log["state/dq"][k]
        kit.regressor(cm.python, q, dq, dq, log["reference/ddq"][k], Y)
        Ys.append(Y)
    S = np.vstack(Ys)
    rank, row, null = reg.identifiable(S)
    sv = np.linalg.svd(S, compute_uv=False)
    print(f"{path}: {len(Ys)} samples over {log.time[-1]:.1f} s; rank {rank} of {P} "
          f"(rtol {reg.IDENTIFIABLE_RTOL:g}; sigma_{rank}/sigma_1 = {sv[rank - 1] / sv[0]:.2e}, "
          f"sigma_{rank + 1}/sigma_1 = {sv[rank] / sv[0] if rank < sv.size else 0:.2e})")
    th = theta_hat(log)
    err0, err1 = th[0] - truth, th[-1] - truth
    half = rank // 2
    parts = {"identifiable, best-excited half": row[:half], "identifiable, worst-excited half": row[half:],
             "identifiable, all": row, "not identifiable (null space)": null}
    for name, basis in parts.items():
        a, b = np.linalg.norm(basis @ err0), np.linalg.norm(basis @ err1)
        print(f"  {name:34s} |error| {a:10.4g} -> {b:10.4g}  ({b / a if a else float('nan'):.3g} of the start)")
    names = reg.column_names(cm.model)
    dead = [names[c] for c in range(P) if np.linalg.norm(row[:, c]) < 1e-9]
    print(f"  columns no motion excites (all-zero in the row space): {', '.join(dead) or 'none'}")


if __name__ == "__main__":
    main()
