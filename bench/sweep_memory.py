"""Sweeps at scale (issue 32): wall time and the peak memory of the largest process.

    .venv/bin/python bench/sweep_memory.py [--cases 5000x5x2,400x60x0 ...] [--json FILE]

Each case RUNSxSECONDSxWORKERS runs the shipped robustness sweep (5 laws, the same random
arms) grown by its ``samples`` to RUNS runs of SECONDS s, as ``afsmc sweep --workers
WORKERS`` under ``/usr/bin/time -v``: the wall time and "Maximum resident set size", the
largest RSS of the process or of any worker it waited for. Targets: at most 400 MB for
5,000 runs of 5 s and for 400 runs of 60 s, on 0 and on 2 workers; the per-run cost of the
largest sweep within 10 % of that of 500 runs (``--scale SMALL,LARGE``, both 5 s runs on 2
workers). Memory does not depend on the machine's load, timings do: run it on an idle
machine (the CPU seconds per run, of the process and its workers, depend on it less). The
default cases take about 15 minutes on 2 cores.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

from afsmc.scenario.shipped import scenario_path

DEFAULT_CASES = ("400x5x0", "400x20x0", "2000x5x0", "2000x5x2", "5000x5x2", "5000x5x0",
                 "400x60x0", "400x60x2")
MEMORY_TARGET_MB = 400.0
MEMORY_CASES = {"5000x5x0", "5000x5x2", "400x60x0", "400x60x2"}
SCALE_TOLERANCE = 0.10


def sweep_file(folder: Path, runs: int, seconds: float) -> Path:
    """The robustness sweep grown to ``runs`` runs (5 laws x runs / 5 arms) of ``seconds``."""
    spec = yaml.safe_load(scenario_path("sweeps/robustness.yaml").read_text())
    laws = len(spec["grid"]["controller.type"])
    spec["base"] = str((scenario_path("sweeps/robustness.yaml").parent / spec["base"]).resolve())
    spec["samples"] = max(1, runs // laws)
    spec["set"] = {**spec.get("set", {}), "duration": float(seconds)}
    spec["name"] = f"mem_{runs}x{seconds:g}"
    path = folder / f"{spec['name']}.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


def measure(runs: int, seconds: float, workers: int, folder: Path) -> dict[str, float]:
    """One ``afsmc sweep`` under /usr/bin/time -v: wall s, peak RSS MB, s per run."""
    path = sweep_file(folder, runs, seconds)
    out = folder / f"out_{runs}_{seconds:g}_{workers}"
    cmd = ["/usr/bin/time", "-v", sys.executable, "-m", "afsmc.cli", "sweep", str(path),
           "--workers", str(workers), "--out", str(out), "--quiet"]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{proc.stderr[-2000:]}")
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", proc.stderr)[1])
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): ([\d:.]+)",
                     proc.stderr)[1]
    parts = [float(p) for p in wall.split(":")]
    wall_s = sum(p * 60 ** i for i, p in enumerate(reversed(parts)))
    cpu_s = sum(float(re.search(rf"{kind} time \(seconds\): ([\d.]+)", proc.stderr)[1])
                for kind in ("User", "System"))  # of the process and the workers it reaped
    return {"runs": runs, "seconds": seconds, "workers": workers, "wall_s": wall_s,
            "cpu_s": cpu_s, "peak_rss_mb": rss / 1024.0, "s_per_run": wall_s / runs,
            "cpu_s_per_run": cpu_s / runs}


def _case(text: str) -> tuple[int, float, int]:
    runs, seconds, workers = text.split("x")
    return int(runs), float(seconds), int(workers)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", default=",".join(DEFAULT_CASES),
                        help="comma-separated RUNSxSECONDSxWORKERS")
    parser.add_argument("--scale", default="500,50000",
                        help="SMALL,LARGE: runs of 5 s on 2 workers whose per-run costs are "
                        "compared ('' to skip)")
    parser.add_argument("--json", help="also write the measurements as JSON")
    args = parser.parse_args()
    results, ok = [], True
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for text in filter(None, args.cases.split(",")):
            r = measure(*_case(text), folder)
            target = ""
            if text in MEMORY_CASES:
                met = r["peak_rss_mb"] <= MEMORY_TARGET_MB
                ok &= met
                target = f"<= {MEMORY_TARGET_MB:.0f} MB: {'met' if met else 'NOT met'}"
            results.append({**r, "case": text, "target": target})
            print(f"{r['runs']:>7} runs x {r['seconds']:g} s, {r['workers']} workers: "
                  f"{r['wall_s']:7.1f} s, {r['peak_rss_mb']:6.0f} MB peak, "
                  f"{1e3 * r['s_per_run']:6.1f} ms/run ({1e3 * r['cpu_s_per_run']:.1f} ms CPU) "
                  f" {target}", flush=True)
        if args.scale:
            small, large = (int(v) for v in args.scale.split(","))
            a, b = measure(small, 5.0, 2, folder), measure(large, 5.0, 2, folder)
            ratio = b["s_per_run"] / a["s_per_run"]
            met = ratio <= 1 + SCALE_TOLERANCE
            ok &= met
            results += [{**a, "case": "scale_small"}, {**b, "case": "scale_large"}]
            cpu = b["cpu_s_per_run"] / a["cpu_s_per_run"]
            print(f"per run: {1e3 * a['s_per_run']:.2f} ms at {small} runs, "
                  f"{1e3 * b['s_per_run']:.2f} ms at {large} ({b['peak_rss_mb']:.0f} MB "
                  f"peak): ratio {ratio:.3f} (<= {1 + SCALE_TOLERANCE:.2f}: "
                  f"{'met' if met else 'NOT met'}); CPU per run ratio {cpu:.3f}", flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1) + "\n")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
