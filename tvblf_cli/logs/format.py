"""What every tvblf log holds (docs/log-format.md): the datasets and attributes a reader requires, the run statuses."""

from __future__ import annotations


REQUIRED_DATASETS = (
    "time", "state/q", "state/dq", "state/ddq", "reference/q", "reference/dq", "reference/ddq",
    "envelope/lower", "envelope/upper", "control/tau", "control/tau_cmd", "estimate/n_hat", "estimate/n_true",
    "disturbance/tau_ext",
)


UNITS = {
    "time": "s", "state/q": "rad", "state/dq": "rad/s", "state/ddq": "rad/s^2", "reference/q": "rad",
    "reference/dq": "rad/s", "reference/ddq": "rad/s^2", "envelope/lower": "rad", "envelope/upper": "rad",
    "control/tau": "N m", "control/tau_cmd": "N m", "estimate/n_hat": "N m", "estimate/n_true": "N m",
    "disturbance/tau_ext": "N m", "measured/q": "rad", "measured/dq": "rad/s", "measured/ddq": "rad/s^2",
    "task/flange_pos": "m", "task/flange_pos_d": "m", "task/flange_quat": "1", "task/flange_quat_d": "1",
    "task/position_error": "m", "task/orientation_error": "rad", "task/margin": "m",
}
"""The ``units`` attribute of every dataset whose meaning the schema fixes (the required ones and the optional
measured state); a reader refuses a log whose units differ (a plot or metric would silently mix rad and deg).
The controller's own signals carry the units their law declares."""


REQUIRED_ATTRS = ("schema_version", "scenario_name", "scenario_yaml", "status", "controller")


STATUSES = ("completed", "diverged", "failed", "interrupted", "stopped")


_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


def float32_datasets(choice: str | list[str], names: list[str]) -> set[str]:
    """The datasets among ``names`` (one run's) that ``simulation.log_float32`` stores as float32: ``"all"`` (every
    one but ``time``), or each listed dataset and every dataset of each listed group.

    A group absent from this run (``measured`` without a measurement disturbance) chooses nothing; a dataset name
    that is not in its present group is a typo.

    Raises:
        ValueError: the one-line reason (the caller names the file and the field).
    """
    if choice == "all":
        return {name for name in names if name != "time"}
    chosen: set[str] = set()
    for entry in choice:
        hits = [name for name in names if name == entry or name.startswith(entry + "/")]
        group = entry.split("/")[0]
        present = sorted(name for name in names if name.startswith(group + "/"))
        if not hits and present:
            raise ValueError(f"{entry!r} is not a dataset of this run; its {group} datasets: {', '.join(present)}")
        chosen.update(hits)
    return chosen
