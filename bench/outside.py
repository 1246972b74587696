"""The figures measured from outside (whole ``afsmc`` processes), with their spread.

    .venv/bin/python bench/outside.py [--repeats 5] [--short 2] [--long 82] [--json FILE]

Prints the cost of a logged control step as a user meets it (the difference of a 2 s and an
82 s ``afsmc run``, 160,000 steps apart, per step, and its ratio to a bare ``mj_step``) and the
wall time of ``afsmc sweep robustness --workers 2``, each as median (min-max, n) with the
target's verdict (afsmc/bench/figures.py). Exit 1 when a target is not met or within noise.
Takes about 1-2 minutes; run it on an idle machine.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from afsmc.bench.figures import MET, Target, judge
from afsmc.bench.outside import outside_logged, sweep_command

TARGETS = {"outside_logged_ratio": Target(3.0), "sweep_command_s": Target(15.0)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--short", type=float, default=2.0, help="simulated seconds")
    parser.add_argument("--long", type=float, default=82.0, help="simulated seconds")
    parser.add_argument("--sweep-repeats", type=int, default=3)
    parser.add_argument("--json", default="bench/results/outside.json")
    args = parser.parse_args()

    def say(msg: str) -> None:
        print(f"  measuring: {msg}", file=sys.stderr, flush=True)

    figures = outside_logged(short_s=args.short, long_s=args.long, repeats=args.repeats,
                             progress=say)
    figures["sweep_command_s"] = sweep_command(repeats=args.sweep_repeats, progress=say)
    verdicts = {key: judge(figures[key], target) for key, target in TARGETS.items()}
    steps = round((args.long - args.short) / 5e-4)
    print(f"logged step from outside ({args.long:g} s run - {args.short:g} s run, {steps:,} "
          f"steps): {figures['outside_logged_step_us'].text('.1f')} µs, ratio to a bare "
          f"mj_step {figures['outside_logged_ratio'].text()}")
    print(f"afsmc sweep robustness --workers 2, whole command: "
          f"{figures['sweep_command_s'].text('.1f')} s")
    for key, target in TARGETS.items():
        print(f"{verdicts[key]:<12}  {key} {target}")
    out = Path(args.json)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"figures": {k: f.as_dict() for k, f in figures.items()},
                               "verdicts": verdicts, "short_s": args.short,
                               "long_s": args.long}, indent=2) + "\n")
    print(f"wrote: {out}")
    return 0 if all(v == MET for v in verdicts.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
