"""The performance targets as a benchmark, not a test: exit 1 when one is not met.

    .venv/bin/python bench/check_targets.py [--json bench/results/latest.json]

Runs ``afsmc bench`` (afsmc/bench/suite.py) and checks the targets of the performance issue
(and, per spatial arm, afsmc/bench/arms.py: loop_ratio <= 1.5, batch_ratio <= 0.5, logged_ratio
<= 3 to that arm's bare mj_step):
loop_ratio <= 1.5 for AFSMC (80) and <= 2 for every other law, logged_ratio <= 3, batch_ratio
<= 0.5 (batch of 256), the robustness sweep (200 runs of 5 s, 2 workers) <= 15 s,
solve_ivp_speedup >= 10. Each is judged on its median and its spread over the repeats
(afsmc/bench/figures.py): ``met``, ``NOT met``, or ``within noise`` when the spread is larger than
the median's distance to the target, which exits 1 as a miss does. Timings depend on the machine
and its load; run it on an idle machine. The figures measured from outside (whole processes) are
``bench/outside.py``'s.
"""

from __future__ import annotations

import argparse
import sys

from afsmc.bench.figures import MET
from afsmc.bench.suite import format_table, run_bench, target_checks, write_json


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", default="bench/results/latest.json")
    parser.add_argument("--ivp-budget", type=float, default=60.0)
    args = parser.parse_args()
    res = run_bench(ivp_budget_s=args.ivp_budget)
    print(format_table(res).rsplit("\n\n", 1)[0])
    write_json(res, args.json)
    checks = target_checks(res)
    for name, verdict in checks.items():
        print(f"{verdict:<12}  {name}")
    return 0 if all(v == MET for v in checks.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
