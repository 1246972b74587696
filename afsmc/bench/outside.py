"""Figures measured from outside: the wall time of whole ``afsmc`` processes.

``afsmc bench`` times inside one process; a user meets the command as a whole. Two figures:

- ``outside_logged_step_us``: the cost of one logged control step as a user meets it, from the
  wall times of ``afsmc run paper/step3_2_afsmc80`` (every topic at full rate) at two durations.
  Start-up (imports, the numba cache, the model build) varies by tenths of a second from one
  process to the next, so the difference must be long enough that this cannot reach the
  figure: ``long_s - short_s`` simulated seconds (default 80 s = 160,000 steps, about 2.5 s of
  wall at 15 µs a step, against a start-up spread of 0.1-0.3 s). Each repeat runs the short and
  the long process back to back and gives one difference; the figure is the median and spread
  of those differences per step, and its ratio to a bare ``mj_step`` timed in this process just
  before each pair.
- ``sweep_command_s``: the wall time of ``afsmc sweep robustness --workers 2``, the whole
  command (Python start-up, Dask's start, the runs, the plots).
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from afsmc.bench.figures import Figure

__all__ = ["LOGGED_SCENARIO", "command_wall_s", "outside_logged", "sweep_command"]

LOGGED_SCENARIO = "paper/step3_2_afsmc80"


def command_wall_s(args: list[str]) -> float:
    """Wall seconds of ``python -m afsmc.cli ARGS``, the ``afsmc`` command (exit 0 required)."""
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "afsmc.cli", *args], capture_output=True,
                          text=True)
    wall = time.perf_counter() - t0
    if done.returncode != 0:
        raise RuntimeError(f"afsmc {' '.join(args)} exited {done.returncode}: "
                           f"{done.stderr.strip().splitlines()[-1:]}")
    return wall


def outside_logged(*, short_s: float = 2.0, long_s: float = 82.0, repeats: int = 5,
                   dt: float = 5e-4, progress: Callable[[str], None] | None = None
                   ) -> dict[str, Figure]:
    """``{"outside_logged_step_us", "outside_logged_ratio"}`` over ``repeats`` pairs of runs
    of ``long_s`` and ``short_s`` simulated seconds (see the module docstring)."""
    from afsmc.bench.suite import bare_mj_step_us

    say = progress or (lambda _msg: None)
    steps = round((long_s - short_s) / dt)
    per_step, ratio = [], []
    with tempfile.TemporaryDirectory() as tmp:
        out = str(Path(tmp) / "outside.mcap")
        for r in range(repeats):
            say(f"from outside: {short_s:g} s and {long_s:g} s runs, pair {r + 1} of {repeats}")
            bare = bare_mj_step_us(4000, 3)
            short = command_wall_s(["run", LOGGED_SCENARIO, "--set", f"duration={short_s}",
                                    "--out", out])
            long = command_wall_s(["run", LOGGED_SCENARIO, "--set", f"duration={long_s}",
                                   "--out", out])
            per_step.append((long - short) / steps * 1e6)
            ratio.append(per_step[-1] / bare)
    return {"outside_logged_step_us": Figure.of(per_step),
            "outside_logged_ratio": Figure.of(ratio)}


def sweep_command(*, repeats: int = 3, workers: int = 2,
                  progress: Callable[[str], None] | None = None) -> Figure:
    """Wall seconds of the whole ``afsmc sweep robustness --workers N`` command."""
    say = progress or (lambda _msg: None)
    walls = []
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(repeats):
            say(f"afsmc sweep robustness --workers {workers}, run {r + 1} of {repeats}")
            walls.append(command_wall_s(["sweep", "robustness", "--workers", str(workers),
                                         "--out", str(Path(tmp) / f"sweep{r}"), "--quiet"]))
    return Figure.of(walls)
