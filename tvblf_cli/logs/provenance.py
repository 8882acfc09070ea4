"""Provenance: the root attributes of a run log that say what ran and where (the resolved scenario, the versions
of every library in the loop, the platform and the checkout's commit; docs/log-format.md)."""

from __future__ import annotations

import datetime as _dt
import platform
import subprocess
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from tvblf_cli import SCHEMA_VERSION, __version__
from tvblf_cli.scenario import dump_yaml

if TYPE_CHECKING:  # pragma: no cover
    from tvblf_cli.robots import Arm
    from tvblf_cli.scenario import LoadedScenario


@lru_cache(maxsize=1)
def _git_sha() -> str:
    """The checkout's commit, asked once per process: a child process per run cost time in sweeps and, started
    from a worker thread, briefly inherited other threads' HDF5 file locks."""
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=Path(__file__).parent, capture_output=True,
                             text=True, timeout=2)
        return out.stdout.strip() if out.returncode == 0 else ""
    except (OSError, subprocess.SubprocessError):
        return ""


ARM_TEXT_IN_LOG_BYTES = 1 << 20
"""An arm file up to this size (1 MiB) is stored whole in every log (``robot_model_text``); a larger one (up to the
reader's 20 MB, robots/arm.py MAX_ARM_BYTES) by hash and size only: copied into every log of a sweep it would cost
more than the runs' data. The built-in arm files are 3-7 kB."""


def arm_attrs(arm: "Arm") -> dict[str, Any]:
    """What makes a log self-contained about its arm: the file's text (up to ARM_TEXT_IN_LOG_BYTES), size and hash,
    the built-in's name, the joints and what tvblf read or changed (docs/log-format.md)."""
    size = len(arm.text.encode("utf-8"))
    return {
        "joint_names": list(arm.joints),
        "robot_model": arm.ref,
        "robot_model_builtin": arm.builtin or "",
        "robot_model_path": str(arm.path),
        "robot_model_format": arm.fmt,
        "robot_model_sha256": arm.sha256,
        "robot_model_size": size,
        "robot_model_text": arm.text if size <= ARM_TEXT_IN_LOG_BYTES else "",
        "robot_locked_joints": list(arm.locked),
        "robot_bodies": list(arm.bodies),
        "robot_flange_body": arm.flange_body,
        "robot_notes": list(arm.notes),
    }


_LOG_ARM_DIR: list[Path] = []


def arm_of_log(attrs: Any, joints: Any = None, where: str = "log") -> "Arm":
    """The arm a log ran, from its provenance alone: the built-in or the recorded file when its content is still
    the same (same SHA-256), else the file text the log holds, written to a private temporary folder (files it
    refers to, such as meshes, must then be reachable from there). Logs older than arm files ran the iiwa14."""
    import hashlib
    import tempfile

    from tvblf_cli.robots.arm import builtin_arms, read_arm

    sha = str(attrs.get("robot_model_sha256", "") or "")
    builtin = str(attrs.get("robot_model_builtin", "") or "")
    if not sha:
        return read_arm("iiwa14", joints)
    candidates = []
    if builtin and builtin in builtin_arms():
        candidates.append(builtin_arms()[builtin])
    if attrs.get("robot_model_path"):
        candidates.append(Path(str(attrs["robot_model_path"])))
    for path in candidates:
        try:
            if path.is_file() and hashlib.sha256(path.read_bytes()).hexdigest() == sha:
                return read_arm(str(path), joints, field_path=f"{where} (robot_model_path)")
        except OSError:
            continue
    text = str(attrs.get("robot_model_text", "") or "")
    if not text:
        size = attrs.get("robot_model_size")
        if size is not None and int(size) > ARM_TEXT_IN_LOG_BYTES:
            raise ValueError(f"{where}: its arm file {attrs.get('robot_model_path', '')} ({int(size)} bytes) is "
                             f"stored by hash only (files over {ARM_TEXT_IN_LOG_BYTES} bytes are) and is no longer "
                             f"there with that content (sha256 {sha[:12]}): put the file back to use this log")
        raise ValueError(f"{where}: the log names its arm file but holds no robot_model_text")
    if not _LOG_ARM_DIR:
        _LOG_ARM_DIR.append(Path(tempfile.mkdtemp(prefix="tvblf-log-arms-")))
    suffix = ".urdf" if attrs.get("robot_model_format") == "urdf" else ".xml"
    path = _LOG_ARM_DIR[0] / sha / (Path(str(attrs.get("robot_model_path", "arm"))).stem + suffix)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return read_arm(str(path), joints, field_path=f"{where} (robot_model_text)")


def provenance(loaded: "LoadedScenario", arm: "Arm | None" = None) -> dict[str, Any]:
    import h5py
    import mujoco
    import numba

    # The installed version from package metadata: importing pinocchio itself costs ~0.1 s of start-up per run.
    try:
        from importlib.metadata import PackageNotFoundError, version

        pin_version = version("pin")
    except PackageNotFoundError:  # pragma: no cover - pin is a dependency
        pin_version = ""
    s = loaded.scenario
    return {
        "schema_version": SCHEMA_VERSION,
        "tvblf_version": __version__,
        "scenario_name": s.name,
        "scenario_yaml": dump_yaml(s),
        "scenario_source": loaded.source_text,
        "scenario_path": str(loaded.path),
        "overrides": list(loaded.overrides),
        "extends": list(loaded.extends_chain),
        "controller": s.controller.kind,
        "seed": s.seed,
        "timestep": s.simulation.timestep,
        "control_period": s.simulation.timestep * s.simulation.control_every,
        "log_every": s.simulation.log_every,
        **arm_attrs(arm if arm is not None else loaded.arm),  # type: ignore[arg-type]
        "mujoco_version": mujoco.__version__,
        "pinocchio_version": pin_version,
        "numpy_version": np.__version__,
        "numba_version": numba.__version__,
        "h5py_version": h5py.__version__,
        "python_version": platform.python_version(),
        "platform": platform.platform(),
        "git_sha": _git_sha(),
        "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        **trajectory_attrs(s.trajectory, arm if arm is not None else loaded.arm),
    }


def trajectory_attrs(trajectory: Any, arm: "Arm | None") -> dict[str, Any]:
    """What a reference read from a file adds (its text or hash and size, the fit residual; tasks/recorded.py).
    Other kinds add nothing, so a sinusoid log's attributes are what they were."""
    own = getattr(trajectory, "provenance", None)
    if not callable(own) or arm is None:
        return {}
    return dict(own(arm.n))
