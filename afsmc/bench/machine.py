"""Where and when a benchmark ran: what the performance page states beside each figure."""

from __future__ import annotations

import platform
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from afsmc import __version__

__all__ = ["bench_machine"]


def bench_machine() -> dict[str, Any]:
    """Where and when a benchmark ran: the date (UTC), the CPU (model, cores), the load and
    the versions that set the speed (what the performance page states beside each figure)."""
    import datetime
    import os

    import numba

    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text(encoding="utf-8").splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC"),
            "cpu": model, "cores": os.cpu_count(), "python": platform.python_version(),
            "platform": platform.platform(), "processor": platform.processor()
            or platform.machine(), "mujoco": mujoco.__version__, "numba": numba.__version__,
            "numpy": np.__version__, "afsmc": __version__, "load_average": _load()}


def _load() -> float | None:
    try:
        import os

        return float(os.getloadavg()[0])
    except (AttributeError, OSError):
        return None


