"""A regression guard of the paper arm's arrays: digests of every shipped paper-arm run.

Each shipped scenario of the paper's two-link arm (what ``afsmc scenarios`` lists outside
``arms/``: the paper's steps, the baselines, the payload experiments) is run as ``afsmc run``
runs it, over its full shipped duration, and recorded as the sha256 of the raw bytes (float64,
C order, shape included) of ``q``, ``qd`` and ``tau`` and of the values of its metrics row
(``afsmc.metrics.summary``, keys included). ``tests/data/paper_fingerprints.json`` holds them as
computed from a named commit; ``tests/test_paper_fingerprints.py`` recomputes them and names
each scenario and array that differs. The guard is bit-level: it holds on x86-64 with the
pinned dependency versions recorded in the file (another CPU, BLAS or numpy/MuJoCo/numba may
move the last bit without any change of afsmc).

A change that is meant to move the paper arm's numbers (a fix of a law, of the plant) makes it
fail by design. Then regenerate the file deliberately, from the commit of that change, and say
so in its commit message::

    PYTHONPATH=. python -m afsmc.check.fingerprint --write tests/data/paper_fingerprints.json

``--check FILE`` compares without writing (exit 1 and one line per difference).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from afsmc.metrics import summary
from afsmc.scenario.build import run
from afsmc.scenario.files import read_yaml, scenario_from_dict
from afsmc.scenario.schema import Scenario
from afsmc.scenario.shipped import shipped_files

__all__ = ["ARRAYS", "COMMAND", "differences", "digest", "fingerprint", "fingerprints",
           "paper_arm_scenarios", "record", "versions"]

ARRAYS = ("q", "qd", "tau")
COMMAND = ("PYTHONPATH=. python -m afsmc.check.fingerprint "
           "--write tests/data/paper_fingerprints.json")
VERSIONS = ("numpy", "mujoco", "numba", "scipy")


def paper_arm_scenarios() -> dict[str, Path]:
    """The shipped scenarios of the paper's arm (every one not under arms/): relative path ->
    file."""
    return {f.relative: f.path for f in shipped_files("scenario")
            if not f.relative.startswith("arms/")}


def digest(values: np.ndarray, *, label: str = "") -> str:
    """sha256 of ``label``, the shape and the raw float64 bytes (C order) of ``values``."""
    arr = np.ascontiguousarray(values, dtype=np.float64)
    h = hashlib.sha256(f"{label}{arr.shape}".encode())
    h.update(arr.tobytes())
    return h.hexdigest()


def fingerprint(result: Any) -> dict[str, str]:
    """The digests of one run: its q, qd, tau and its metrics row."""
    row = summary(result.t, result.e, result.tau, result.dt)
    out = {key: digest(getattr(result, key)) for key in ARRAYS}
    out["metrics"] = digest(np.array(list(row.values()), dtype=np.float64),
                            label=",".join(row))
    return out


def fingerprints() -> dict[str, dict[str, str]]:
    """Every shipped paper-arm scenario run at its shipped duration, by relative path."""
    out = {}
    for name, path in paper_arm_scenarios().items():
        scn = scenario_from_dict(read_yaml(path), source=name)
        assert isinstance(scn, Scenario), f"{name}: not a scenario of the paper's arm"
        out[name] = fingerprint(run(scn))
    return out


def differences(expected: dict[str, dict[str, str]],
                actual: dict[str, dict[str, str]]) -> list[str]:
    """One line per scenario or array whose digest differs (or that one side lacks)."""
    lines = []
    for name in sorted(set(expected) | set(actual)):
        if name not in actual:
            lines.append(f"{name}: recorded, but not run (no longer shipped?)")
            continue
        if name not in expected:
            lines.append(f"{name}: run, but not recorded")
            continue
        for key in sorted(set(expected[name]) | set(actual[name])):
            if expected[name].get(key) != actual[name].get(key):
                lines.append(f"{name}: {key} differs")
    return lines


def versions() -> dict[str, str]:
    return {name: metadata.version(name) for name in VERSIONS}


def _commit() -> str:
    root = Path(__file__).resolve().parents[2]
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True,
                             text=True, check=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return out.stdout.strip()


def record() -> dict[str, Any]:
    """The file's content: the digests and what they were made from."""
    return {"what": "sha256 of q, qd, tau and the metrics row of each shipped paper-arm "
                    "scenario at its shipped duration (afsmc.check.fingerprint)",
            "commit": _commit(), "command": COMMAND, "machine": platform.machine(),
            "python": platform.python_version(), "versions": versions(),
            "scenarios": fingerprints()}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m afsmc.check.fingerprint",
                                description=__doc__.splitlines()[0])
    group = p.add_mutually_exclusive_group(required=True)
    group.add_argument("--write", metavar="FILE", help="record the digests in FILE")
    group.add_argument("--check", metavar="FILE", help="compare with the digests in FILE")
    args = p.parse_args(argv)
    if args.write:
        Path(args.write).write_text(json.dumps(record(), indent=1) + "\n")
        print(f"wrote {args.write}")
        return 0
    lines = differences(json.loads(Path(args.check).read_text())["scenarios"], fingerprints())
    for line in lines:
        print(line)
    print("identical" if not lines else f"{len(lines)} differences")
    return 1 if lines else 0


if __name__ == "__main__":
    sys.exit(main())
