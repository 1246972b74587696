"""The performance targets as a benchmark, not a test: exit 1 when one is not met.

    .venv/bin/python bench/check_targets.py [--json bench/results/latest.json]

Runs ``afsmc bench`` (afsmc/study/bench.py) and checks the targets of the performance issue on
AFSMC (80): loop_ratio <= 2, logged_ratio <= 4, solve_ivp_speedup >= 10. Timings depend on the
machine and its load; run it on an idle machine.
"""

from __future__ import annotations

import argparse
import sys

from afsmc.study.bench import LOGGED_CONTROLLER, TARGETS, format_table, run_bench, write_json


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", default="bench/results/latest.json")
    parser.add_argument("--ivp-budget", type=float, default=60.0)
    args = parser.parse_args()
    res = run_bench(ivp_budget_s=args.ivp_budget)
    print(format_table(res))
    write_json(res, args.json)
    checks = {
        f"loop_ratio[{LOGGED_CONTROLLER}] <= {TARGETS['loop_ratio']}":
            res["loop_ratio"][LOGGED_CONTROLLER] <= TARGETS["loop_ratio"],
        f"logged_ratio <= {TARGETS['logged_ratio']}":
            res["logged_ratio"] <= TARGETS["logged_ratio"],
        f"solve_ivp_speedup >= {TARGETS['solve_ivp_speedup']}":
            res["solve_ivp_speedup"] >= TARGETS["solve_ivp_speedup"],
    }
    for name, ok in checks.items():
        print(f"{'met    ' if ok else 'NOT met'}  {name}")
    return 0 if all(checks.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
