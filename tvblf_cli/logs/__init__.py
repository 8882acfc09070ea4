"""Run logs in HDF5: streamed while a run goes, atomically renamed when it ends, read back with checks.

Layout (docs/log-format.md): root attributes with the schema version and provenance; one dataset per logged
quantity, time-major, shape (T,) for ``time`` and (T, n) for the rest, each with a ``units`` attribute.

``format.py`` what a log must hold, ``targets.py`` output-file checks, ``writer.py`` the streaming atomic writer (its
compiled row scatter in ``stream.py``, its chunk-writing thread in ``background.py``), ``reader.py`` the checked
reader. The public names are re-exported here.
"""

from tvblf_cli.logs.format import REQUIRED_ATTRS, REQUIRED_DATASETS, STATUSES
from tvblf_cli.logs.reader import RunLog, read_log
from tvblf_cli.logs.targets import check_disk_space, check_output_target, check_writable, temporary_path
from tvblf_cli.logs.writer import LogWriter

__all__ = [
    "REQUIRED_ATTRS", "REQUIRED_DATASETS", "STATUSES", "LogWriter", "RunLog", "check_disk_space", "check_output_target",
    "check_writable", "read_log", "temporary_path",
]
