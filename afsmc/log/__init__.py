"""MCAP logs of runs, with Foxglove schemas: ``write(path, result, ...)`` and ``read(path)``.

The topic names and schemas (the log contract) live in ``afsmc.log.contract``.
"""

from afsmc.log.reader import LogData, read, read_summary
from afsmc.log.writer import write

__all__ = ["LogData", "read", "read_summary", "write"]
