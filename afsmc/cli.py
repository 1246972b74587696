"""The ``afsmc`` command line: one ``_cmd_<name>`` per command; each parses, calls the layers
below and prints. The user's help is ``USAGE`` (``afsmc --help``)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from afsmc import __version__
from afsmc.errors import UserError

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

exit codes: 0 ok, 1 the run or check failed, 2 bad input (nothing written), 130 interrupted.
afsmc COMMAND --help shows a command's options."""

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130


class _Parser(argparse.ArgumentParser):
    """argparse that reports bad options as one line and exit code 2 (its default too)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UserError(message)


def _cmd_check_model(args: argparse.Namespace) -> int:
    import mujoco

    from afsmc.arm.mjcf import model_path
    from afsmc.arm.params import TABLE1_TRUE, InvalidParameter
    from afsmc.check.model_check import compare_model, sample_states

    path = Path(args.model) if args.model else model_path()
    if not path.is_file():
        raise UserError(f"{path}: no such model file")
    try:
        model = mujoco.MjModel.from_xml_path(str(path))
    except ValueError as exc:
        raise UserError(f"{path}: {str(exc).splitlines()[0]}") from None
    try:
        params = TABLE1_TRUE.replace(
            **{k: v for k in ("L1", "L2", "m1", "m2", "g") if (v := getattr(args, k)) is not None}
        )
    except InvalidParameter as exc:
        raise UserError(f"--{exc.field}: {exc.reason}") from None
    dev = compare_model(model, params, sample_states(args.samples, seed=args.seed))
    print(f"{path.name}: {dev.states} seeded states, analytic model {params}")
    for name, value in dev.rows():
        print(f"  {name:<18} max relative deviation {value:.3e}")
    verdict = "ok" if dev.ok(args.tolerance) else "FAIL"
    print(f"  worst {dev.worst:.3e} (tolerance {args.tolerance:.0e}): {verdict}")
    return EXIT_OK if dev.ok(args.tolerance) else EXIT_FAILED


class _Progress:
    """A one-line progress bar on stderr, shown only on a terminal and for long runs."""

    def __init__(self, enabled: bool, label: str) -> None:
        import time

        self.enabled = enabled and sys.stderr.isatty()
        self.label = label
        self.start = time.monotonic()
        self.shown = False

    def __call__(self, k: int, n: int) -> None:
        import time

        if not self.enabled or (time.monotonic() - self.start < 0.5 and k < n):
            return
        width = 30
        done = int(width * k / max(n, 1))
        sys.stderr.write(f"\r{self.label} [{'#' * done}{'.' * (width - done)}] {100 * k // n:3d}%")
        sys.stderr.flush()
        self.shown = True
        if k >= n:
            sys.stderr.write("\n")


def _install_sigterm() -> None:
    import signal

    def handler(signum, frame):  # SIGTERM ends a run like Ctrl-C: finalize the log, exit 130
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, handler)


def _cmd_run(args: argparse.Namespace) -> int:
    from afsmc.scenario.build import load_checked
    from afsmc.scenario.files import parse_overrides
    from afsmc.scenario.shipped import resolve
    from afsmc.study.logged_run import default_log_path, run_and_log

    overrides = parse_overrides(args.set or [])
    scn = load_checked(resolve(args.scenario, kind="scenario"), overrides)
    out = Path(args.out) if args.out else default_log_path(scn)
    _install_sigterm()
    logged = run_and_log(scn, out, progress=_Progress(not args.quiet, scn.name),
                         backend=args.backend)
    r, m = logged.result, logged.metrics
    if not args.quiet:
        from afsmc.tables import text_table

        print(f"{scn.name}: {r.controller} on {r.info.get('backend')}, {r.steps} steps of "
              f"{r.dt * 1e3:g} ms, status {r.status}" + (f" ({r.message})" if r.message else ""))
        if m:
            print(text_table(["metric", "x / joint 1", "y / joint 2"], [
                [f"max |e| after t = {m['t_transient']:g} s (m)", m["max_abs_e_x"],
                 m["max_abs_e_y"]],
                ["rms e after the transient (m)", m["rms_e_x"], m["rms_e_y"]],
                ["max |tau| (N m)", m["max_abs_tau_1"], m["max_abs_tau_2"]],
                ["chattering C_j, mean |dtau_j| per step (N m)", m["chattering_1"],
                 m["chattering_2"]],
            ]))
        size = logged.path.stat().st_size / 1e6 if logged.path else 0.0
        print(f"log: {logged.path} ({size:.1f} MB, written in {logged.write_seconds:.2f} s)")
    if r.status == "interrupted":
        return EXIT_INTERRUPTED
    return EXIT_OK if r.ok else EXIT_FAILED


def _cmd_compare(args: argparse.Namespace) -> int:
    from afsmc.study.compare import compare_logs, format_comparison

    pairs = compare_logs([Path(p) for p in args.logs])
    print(format_comparison([row for row, _ in pairs]))
    if args.plots:
        from afsmc.study import plots

        results = [d.result for _, d in pairs]
        names = [str(row["log"]) for row, _ in pairs]
        out = Path(args.plots)
        written = [
            plots.tip_path(results, out / "tip_path.png", labels=names),
            plots.tracking_errors(results, out / "errors.png", labels=names,
                                  zoom_after=0.5 * float(results[0].t[-1])),
            plots.joint_torques(results, out / "torques.png", labels=names),
        ]
        if any("rho" in r.terms for r in results):
            written.append(plots.adaptive_gains(results, out / "adaptive_gains.png", labels=names))
        print("plots: " + ", ".join(str(p) for p in written))
    return EXIT_OK


def _cmd_validate(args: argparse.Namespace) -> int:
    from afsmc.check.validate import validate_log

    code = EXIT_OK
    for log in args.logs:
        report = validate_log(log, trajectory=not args.no_rerun)
        print(report.table())
        code = max(code, EXIT_OK if report.ok else EXIT_FAILED)
    return code


def _cmd_reproduce(args: argparse.Namespace) -> int:
    import shutil

    from afsmc.study.reproduce import reproduce

    out = Path(args.out)
    print(f"afsmc reproduce: the paper's five steps, 4 baselines, 2 payload experiments -> {out}")
    rep = reproduce(out, duration=args.duration, validate=not args.no_validate)
    if args.docs:
        docs = Path(args.docs)
        docs.mkdir(parents=True, exist_ok=True)
        for key in ("fig12_errors_step3-2.png", "fig05_torques_step1.png",
                    "fig07_torques_step2.png", "payload_errors.png"):
            shutil.copy(rep.out / "figures" / key, docs / key)
    failed = [n for n, v in rep.validations.items() if not v.ok]
    print(f"report: {rep.out / 'report.md'} ({len(rep.figures)} figures, {rep.seconds:.0f} s)")
    if failed:
        print(f"validation FAILED for: {', '.join(failed)}")
    return EXIT_FAILED if failed else EXIT_OK


def _cmd_sweep(args: argparse.Namespace) -> int:
    import os
    import time

    from afsmc.scenario.shipped import resolve
    from afsmc.study.sweep import expand, load_sweep, run_sweep
    from afsmc.study.sweep_output import CsvRows, columns_for, summarize, write_outputs

    spec, bases = load_sweep(resolve(args.sweep, kind="sweep"))
    samples = list(expand(spec, bases))
    workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
    if workers < 0:
        raise UserError("--workers: must be >= 0")
    out = Path(args.out or f"reports/sweeps/{spec.name}")
    columns = columns_for(spec.varied)
    live = CsvRows(out / "results.csv", columns)
    log_dir = str(out / "logs") if args.logs else None
    engine = (args.scheduler or (f"a LocalCluster of {workers} worker processes" if workers
                                 else "this process (serial)"))
    print(f"sweep {spec.name}: {len(samples)} runs on {engine} -> {out}")
    _install_sigterm()
    t0 = time.perf_counter()

    def on_row(row, done, total):
        live.add(row)
        if not args.quiet and sys.stderr.isatty():
            sys.stderr.write(f"\r  {done}/{total} runs ({row['status']})")
            sys.stderr.flush()

    try:
        rows, interrupted = run_sweep(samples, workers=workers, scheduler=args.scheduler,
                                      log_dir=log_dir, on_row=on_row)
    finally:
        live.close()
    if not args.quiet and sys.stderr.isatty():
        sys.stderr.write("\n")
    minutes = (time.perf_counter() - t0) / 60.0
    rate = len(rows) / minutes if minutes > 0 else float("nan")
    summary = summarize(rows, title=spec.name, interrupted=interrupted, total=len(samples),
                        throughput=rate, workers=engine)
    written = write_outputs(out, rows, columns, spec.varied, summary)
    print(summary.split("\n", 2)[2].strip())
    print("wrote: " + ", ".join(str(p) for p in written))
    return EXIT_INTERRUPTED if interrupted else EXIT_OK


def _cmd_bench(args: argparse.Namespace) -> int:
    from afsmc.study.bench import format_table, run_bench, write_json

    def say(msg: str) -> None:
        if not args.quiet:
            print(f"  measuring: {msg}", file=sys.stderr, flush=True)

    res = run_bench(quick=args.quick, ivp_budget_s=args.ivp_budget, progress=say)
    print(format_table(res))
    if args.json:
        print(f"wrote: {write_json(res, args.json)}")
    return EXIT_OK


def _cmd_scenarios(args: argparse.Namespace) -> int:
    from afsmc.scenario.shipped import scenarios_dir, shipped_files

    for kind, title, what in (("scenario", "scenarios (afsmc run NAME)", "controller"),
                              ("sweep", "sweeps (afsmc sweep NAME)", "controllers")):
        rows = [["name", "path", what, "description"]]
        rows += [[f.name, f.relative, f.controller, f.description]
                 for f in shipped_files(kind)]  # type: ignore[arg-type]
        widths = [max(len(r[i]) for r in rows) for i in range(3)]
        print(f"shipped {title}:")
        for row in rows:
            print("  " + "  ".join(c.ljust(w) for c, w in zip(row, widths, strict=False))
                  + "  " + row[3])
        print()
    print(f"in {scenarios_dir()}; a file of the same path in the current folder wins")
    return EXIT_OK


def _cmd_study(args: argparse.Namespace) -> int:
    import os

    from afsmc.study.study_all import run_studies
    from afsmc.study.study_report import count_table
    from afsmc.study.study_runner import StudyInterrupted

    workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
    if workers < 0:
        raise UserError("--workers: must be >= 0")
    if args.trials is not None and args.trials < 1:
        raise UserError("--trials: must be >= 1")
    out = Path(args.out)
    _install_sigterm()
    try:
        res, report = run_studies(args.which, out, quick=args.quick, workers=workers,
                                  scheduler=args.scheduler, trials=args.trials,
                                  logs=args.logs, quiet=args.quiet)
    except StudyInterrupted:
        print(f"interrupted: finished results and {out / 'report.md'} kept", file=sys.stderr)
        return EXIT_INTERRUPTED
    print(count_table(res.conditions))
    print(f"report: {report} ({res.seconds:.0f} s)")
    return EXIT_OK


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
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("compare", help="metrics table (and plots) from logs")
    p.add_argument("logs", nargs="+", help="MCAP logs written by afsmc run")
    p.add_argument("--plots", metavar="DIR", help="write PNG overlays into DIR")
    p.set_defaults(func=_cmd_compare)

    p = sub.add_parser("validate", help="check a log against the analytic model")
    p.add_argument("logs", nargs="+", help="MCAP logs written by afsmc run")
    p.add_argument("--no-rerun", action="store_true",
                   help="skip the trajectory check (rerun on the analytic plant)")
    p.set_defaults(func=_cmd_validate)

    p = sub.add_parser("reproduce", help="rerun the paper's section 7 and write the report")
    p.add_argument("--out", default="reports/paper", help="output folder (default reports/paper)")
    p.add_argument("--duration", type=float, help="shorten every run (s), e.g. for a smoke test")
    p.add_argument("--no-validate", action="store_true", help="skip the log validation")
    p.add_argument("--docs", metavar="DIR", help="also copy the README figures into DIR")
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser("sweep", help="robustness sweep / Monte Carlo on Dask")
    p.add_argument("sweep", help="sweep YAML file, or a shipped sweep's name (robustness)")
    p.add_argument("--workers", type=int, help="local worker processes (default: cores; "
                   "0 = serial in this process)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="an existing Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--out", metavar="DIR", help="output folder (default reports/sweeps/<name>)")
    p.add_argument("--logs", action="store_true", help="keep each run's MCAP log")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser("bench", help="time the closed loop, the control laws and the log")
    p.add_argument("--json", metavar="FILE", help="also write the numbers as JSON")
    p.add_argument("--quick", action="store_true", help="short runs: a smoke test, not numbers")
    p.add_argument("--ivp-budget", type=float, default=60.0, metavar="S",
                   help="stop the solve_ivp comparison after S seconds (default 60)")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_bench)

    p = sub.add_parser("scenarios", help="list the shipped scenarios and sweeps")
    p.set_defaults(func=_cmd_scenarios)

    p = sub.add_parser("study", help="do the paper's claims hold? dt, tune, battery studies")
    p.add_argument("which", choices=["dt", "tune", "battery", "all"])
    p.add_argument("--quick", action="store_true", help="a small version (a few minutes)")
    p.add_argument("--out", default="reports/study", help="output folder (default "
                   "reports/study)")
    p.add_argument("--workers", type=int, help="local worker processes (default: cores; "
                   "0 = serial in this process)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler")
    p.add_argument("--trials", type=int, help="tuning trials per law (default 200; quick 4)")
    p.add_argument("--logs", action="store_true", help="keep the battery's MCAP logs")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_study)

    p = sub.add_parser("check-model",
                       help="compare a MuJoCo model with the analytic model")
    p.add_argument("model", nargs="?", help="MJCF file (default: the shipped arm)")
    for name in ("L1", "L2", "m1", "m2", "g"):
        p.add_argument(f"--{name}", type=float, help=f"analytic {name} (default: Table 1)")
    p.add_argument("--samples", type=int, default=200, help="random states (default 200)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--tolerance", type=float, default=1e-8)
    p.set_defaults(func=_cmd_check_model)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        return int(args.func(args))
    except UserError as exc:
        print(f"afsmc: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("afsmc: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
