"""The ``afsmc`` command line's arguments: the user's help (``USAGE``, ``EXAMPLES``) and one
sub-parser per command, each pointing at its ``afsmc.cli.commands`` function."""

from __future__ import annotations

import argparse

from afsmc import __version__
from afsmc.cli.commands import (
    _cmd_animate,
    _cmd_bench,
    _cmd_check_model,
    _cmd_compare,
    _cmd_laws,
    _cmd_layout,
    _cmd_reproduce,
    _cmd_run,
    _cmd_scenarios,
    _cmd_study,
    _cmd_sweep,
    _cmd_validate,
)
from afsmc.errors import UserError
from afsmc.scenario.shipped import ARM_SCENARIOS

USAGE = """\
Run the paper's robust task-space controllers (SMC, fuzzy SMC, adaptive fuzzy SMC) on a simulated
two-link arm in MuJoCo, log every run to MCAP for Foxglove, and check each log against the
analytic model. Scenarios are YAML files; the shipped ones can be named from any folder
(afsmc scenarios lists them)."""

EXAMPLES = """\
examples:
  afsmc scenarios                              the shipped scenarios and sweeps
  afsmc run step3_2_afsmc80                    run a shipped scenario -> logs/step3_2_afsmc80.mcap
  afsmc run my.yaml --set duration=4           run your own file, overriding a field
  afsmc validate logs/step3_2_afsmc80.mcap     exit 0 = MuJoCo agrees with the analytic model
  afsmc reproduce                              the paper's section 7 -> reports/paper/report.md

exit codes: 0 ok, 1 the run or check failed, 2 bad input (nothing written), 130 interrupted,
141 the output pipe closed (afsmc laws | head).
afsmc COMMAND --help shows a command's options."""

STUDY_EPILOG = f"""\
A law that is not the paper's gets the paper's path, start and disturbance (or --scenario's)
and its own Spec's defaults; the report then has its table against each paper law studied.
The arm is the scenario's, the shipped two-link arm, unless --arm NAME: then every run drives
that arm from an MJCF, on its shipped scenario or an arm scenario file, each law with its arm
Spec's defaults, and the claims are judged on its runs; the battery skips the effects with no
meaning on such an arm. The shipped arms' scenarios:
  {"; ".join(f"{arm}: {file}" for arm, file in ARM_SCENARIOS.items())}
The paper's claims are judged on the paper's laws only."""


class _Parser(argparse.ArgumentParser):
    """argparse that reports bad options as one line and exit code 2 (its default too)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UserError(message)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="afsmc", description=USAGE, epilog=EXAMPLES,
                     formatter_class=lambda prog: argparse.RawDescriptionHelpFormatter(
                         prog, max_help_position=26))
    parser.add_argument("--version", action="version", version=f"afsmc {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser,
                                title="commands", metavar="COMMAND")

    p = sub.add_parser("run", help="run a scenario and log it to MCAP")
    p.add_argument("scenario", help="scenario YAML file, or a shipped scenario's name "
                   "(step1_smc, paper/step1_smc.yaml; see afsmc scenarios)")
    p.add_argument("--out", help="log file (default logs/<name>.mcap)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a scenario field (dotted path, YAML value); repeatable")
    p.add_argument("--backend", choices=["mujoco", "analytic"], help="override plant.backend")
    p.add_argument("--quiet", action="store_true", help="print nothing")
    p.add_argument("--live", action="store_true", help="also serve it to Foxglove (WebSocket)")
    p.add_argument("--port", type=int, default=8765, help="--live port (default 8765)")
    p.add_argument("--host", default="127.0.0.1", help="--live address (default 127.0.0.1)")
    p.add_argument("--speed", type=float, default=1.0, help="--live pace x real time")
    p.add_argument("--hold", action="store_true",
                   help="--live: keep serving after the run; a client that connects then "
                        "gets the whole run")
    p.add_argument("--wait-for-client", action="store_true",
                   help="--live: start publishing once a client has subscribed")
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("compare", help="metrics table (and plots) from logs")
    p.add_argument("logs", nargs="+", help="MCAP logs written by afsmc run")
    p.add_argument("--plots", metavar="DIR", help="write PNG overlays into DIR")
    p.set_defaults(func=_cmd_compare)

    p = sub.add_parser("validate", help="check a log against an independent model "
                       "(the analytic equations and Pinocchio; Pinocchio for any arm)")
    p.add_argument("logs", nargs="+", help="MCAP logs written by afsmc run")
    p.add_argument("--no-rerun", action="store_true",
                   help="skip the trajectory check (rerun on the analytic plant)")
    p.add_argument("--allow-import", action="append", metavar="MODULE",
                   help="import MODULE if the log's law is an import path in it (a custom "
                   "law: importing runs the module's code); repeatable")
    p.set_defaults(func=_cmd_validate)

    p = sub.add_parser("reproduce", help="rerun the paper's section 7 and write the report")
    p.add_argument("--out", default="reports/paper", help="output folder (default reports/paper)")
    p.add_argument("--duration", type=float, help="shorten every run (s), e.g. for a smoke test")
    p.add_argument("--no-validate", action="store_true", help="skip the log validation")
    p.add_argument("--docs", metavar="DIR", help="also copy the docs' figures into DIR")
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser("sweep", help="robustness sweep / Monte Carlo on Dask")
    p.add_argument("sweep", help="sweep YAML file, or a shipped sweep's name (robustness)")
    p.add_argument("--workers", type=int, help="local worker processes (default: cores; "
                   "0 = serial in this process)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="an existing Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--out", metavar="DIR", help="output folder (default reports/sweeps/<name>)")
    p.add_argument("--resume", metavar="OUT",
                   help="go on with the sweep in OUT: run only the samples with no row there")
    p.add_argument("--logs", action="store_true", help="keep each run's MCAP log")
    p.add_argument("--batch", type=int, metavar="N",
                   help="runs per task, stepped together in one MuJoCo model (default: about "
                   "ten tasks per worker, 16 to 256 runs each)")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser("bench", help="time the closed loop, the control laws and the log")
    p.add_argument("--json", metavar="FILE", help="also write the numbers as JSON")
    p.add_argument("--quick", action="store_true", help="short runs: a smoke test, not numbers")
    p.add_argument("--ivp-budget", type=float, default=60.0, metavar="S",
                   help="stop the solve_ivp comparison after S seconds (default 60)")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_bench)

    p = sub.add_parser("layout", help="a Foxglove layout made for a log (or the generic one)")
    p.add_argument("log", nargs="?", help="MCAP log (none: the layout for any log)")
    p.add_argument("--out", metavar="FILE", help="default LOG.layout.json, or layout.json")
    p.set_defaults(func=_cmd_layout)

    p = sub.add_parser("animate", help="draw the arm from a log as a GIF (or MP4)")
    p.add_argument("log", help="MCAP log written by afsmc run")
    p.add_argument("--out", metavar="FILE", help="FILE.gif or FILE.mp4 (default LOG.gif)")
    p.add_argument("--fps", type=float, default=30.0, help="frames per second (default 30)")
    p.add_argument("--speed", type=float, default=1.0, help="run seconds per video second")
    p.set_defaults(func=_cmd_animate)
    p = sub.add_parser("scenarios", help="list the shipped scenarios and sweeps")
    p.set_defaults(func=_cmd_scenarios)

    p = sub.add_parser("laws", help="the control laws and their parameters (unit, default, "
                       "tuning range)")
    p.add_argument("names", nargs="*", help="law names or package.module:Class (default: all "
                   "built-in laws)")
    p.add_argument("--arm", action="store_true", help="only the defaults on an arm from an "
                   "MJCF (plant.arm), not the paper arm's column")
    p.set_defaults(func=_cmd_laws)

    p = sub.add_parser("study", help="do the paper's claims hold? dt, tune, battery studies; "
                       "match: can any reading reproduce its table?", epilog=STUDY_EPILOG,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("which", choices=["dt", "tune", "battery", "all", "match"],
                   help="all = dt, tune and battery; match runs alone (about 15 minutes)")
    p.add_argument("--quick", action="store_true", help="a small version (seconds to a minute)")
    p.add_argument("--out", default="reports/study", help="output folder (default "
                   "reports/study)")
    p.add_argument("--workers", type=int, help="local worker processes (default: cores; "
                   "0 = serial in this process)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler")
    p.add_argument("--trials", type=int, help="tuning trials per law (default 200; quick 4), "
                   "or the readings match tries (default 300; quick 4)")
    p.add_argument("--laws", metavar="A,B,...", help="the laws dt, tune and battery study: "
                   "any controller.type (smc36, an entry point, my_pkg.laws:MyLaw); default "
                   "the paper's five")
    p.add_argument("--scenario", metavar="FILE", help="the base condition instead of the "
                   "paper's scenarios: a scenario file or a shipped scenario's name")
    p.add_argument("--arm", metavar="NAME", help="dt, tune and battery on an arm from an MJCF: "
                   f"{', '.join(ARM_SCENARIOS)} (its shipped scenario) or an arm scenario file")
    p.add_argument("--logs", action="store_true", help="keep the battery's MCAP logs")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_study)

    p = sub.add_parser("check-model",
                       help="compare a MuJoCo model with the analytic model (--arm: "
                       "with Pinocchio)")
    p.add_argument("model", nargs="?", help="MJCF file (default: the shipped arm)")
    for name in ("L1", "L2", "m1", "m2", "g"):
        p.add_argument(f"--{name}", type=float, help=f"analytic {name} (default: Table 1)")
    p.add_argument("--samples", type=int, default=200, help="random states (default 200)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--tolerance", type=float, default=1e-8)
    p.add_argument("--arm", help="instead: a shipped arm (three_link, puma560, ur5e, "
                   "two_link_elbow) or an MJCF file, checked against Pinocchio (--tool names "
                   "its tool site or body; tolerance 1e-9)")
    p.add_argument("--tool", default="tool", help="the tool of --arm FILE (default: tool)")
    p.set_defaults(func=_cmd_check_model)
    return parser
