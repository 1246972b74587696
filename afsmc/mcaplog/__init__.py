"""MCAP logs of runs, with Foxglove schemas: ``write(path, result, ...)`` and ``read(path)``.

The topic names and schemas (the log contract) live in ``afsmc.mcaplog.schemas``.
"""

from afsmc.mcaplog.reader import LogData, read, read_summary
from afsmc.mcaplog.writer import write

__all__ = ["LogData", "read", "read_summary", "write"]
